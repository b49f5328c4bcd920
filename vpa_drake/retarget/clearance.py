"""Arm clearance: a reference that a policy will track keeps each arm off the trunk.

A person carrying a load on the shoulder holds the upper arm against the chest. The G1's arm and trunk collision
geometry is bulkier than a person's, so the IK puts its upper arm 11 mm inside the torso through every frame of
over_shoulder_carry, beyond the gate's 10 mm self-collision depth (systems/verify.yaml): a policy that tracks that
reference to within its accuracy fails the gate for the reference's sake (the committed student: 1.5 s in the
trunk). This stage abducts the shoulder (its roll joint, outward) by the least angle that puts every arm geometry
`clearance_m` from the trunk, head and legs (the spec's self_collision_*, Drake signed distances), then spreads the
added roll over time (a running maximum, then a moving average of the same width: never less than any frame
needs), so the arm does not jerk.

It is the last step of both retargeters (`IKRetargeter.retarget`, `NetRetargeter.retarget`), so every reference
(vpa run / demo / learn, vpa retarget, retarget-all, the motion library) and the network's IK ground truth have it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.robots.spec import SIDES

# Shoulder roll's outward direction per side (SIDES order): Unitree's convention on the G1 and the H1 (the spec's
# mirror_negated names shoulder_roll: the right side's is the left's negated).
ABDUCTION_SIGN = (1.0, -1.0)


@dataclass(frozen=True)
class ArmClearanceConfig:
    """How far the arms are kept off the body.

    Attributes:
        clearance_m: Least signed distance of each arm to the trunk, head and legs. 10 mm: on over_shoulder_carry the
            committed student's arm goes 1.5 s deeper than the gate's 10 mm into the trunk on the IK's reference
            (-11 mm), none on this stage's (deepest 4.7 mm; the network's reference: 2.8 mm), BENCHMARKS.md.
        max_roll_rad: The most roll the stage adds (a pose that needs more keeps this much, and the gate judges it).
        tolerance_rad: Bisection stops when the roll is known to this.
        smoothing_s: Width of the running maximum and the moving average of the added roll.
    """

    clearance_m: float = 0.01
    max_roll_rad: float = 0.6
    tolerance_rad: float = 0.002
    smoothing_s: float = 0.1


ARM_CLEARANCE = ArmClearanceConfig()


def keep_arms_clear(motion: RobotMotion, config: ArmClearanceConfig = ARM_CLEARANCE) -> RobotMotion:
    """`motion` with each shoulder abducted where its arm is nearer the body than `config.clearance_m` (the same
    object where no frame is)."""
    from vpa_drake.sim.self_collision import checker

    spec, check = motion.robot, checker(motion.robot)
    distance = check.clearance(motion.qpos, 2 * config.clearance_m)
    if (distance >= config.clearance_m).all():
        return motion
    qpos = motion.qpos.copy()
    joints = [spec.joint_index[f"{side}_shoulder_roll_joint"] for side in SIDES]
    columns = [spec.qpos_joints.start + j for j in joints]
    added = np.zeros((len(qpos), len(SIDES)))
    for t, k in zip(*np.nonzero(distance < config.clearance_m), strict=True):
        added[t, k] = _least_roll(check, qpos[t], k, columns[k], config)
    width = max(1, int(round(config.smoothing_s * motion.fps)))
    for k, (joint, column) in enumerate(zip(joints, columns, strict=True)):
        roll = _moving_average(_running_max(added[:, k], width), width)
        lo, hi = spec.position_lower[joint], spec.position_upper[joint]
        qpos[:, column] = np.clip(qpos[:, column] + ABDUCTION_SIGN[k] * roll, lo, hi)
    return RobotMotion.from_qpos(qpos, motion.fps, motion.source, spec)


def _least_roll(check, q: np.ndarray, side: int, column: int, config: ArmClearanceConfig) -> float:
    """Least added roll (rad, bisection) that clears the arm of `side` in configuration `q`, or max_roll_rad."""

    def clear(roll: float) -> bool:
        moved = q.copy()
        moved[column] += ABDUCTION_SIGN[side] * roll
        return check.clearance(moved, 2 * config.clearance_m)[0, side] >= config.clearance_m

    lo, hi = 0.0, config.max_roll_rad
    if not clear(hi):
        return hi
    while hi - lo > config.tolerance_rad:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if clear(mid) else (mid, hi)
    return hi


def _running_max(x: np.ndarray, width: int) -> np.ndarray:
    padded = np.pad(x, width)
    return np.lib.stride_tricks.sliding_window_view(padded, 2 * width + 1).max(axis=1)


def _moving_average(x: np.ndarray, width: int) -> np.ndarray:
    padded = np.pad(x, width, mode="edge")
    return np.lib.stride_tricks.sliding_window_view(padded, 2 * width + 1).mean(axis=1)
