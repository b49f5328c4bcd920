"""Plausibility checks of a retargeted library clip: could a G1 do this, and is the reference itself clean?

Bounds and why:
- joint limits: none exceeded (the IK holds them as hard bounds; a violation means a broken clip);
- ground: no sole point more than 1 cm below the floor, and no stretch longer than 0.5 s with both feet more than
  3 cm above it (a jump's flight lasts 0.2-0.4 s; longer is a mocap artefact or a motion off the ground);
- speed: every joint under its velocity limit (robot.VELOCITY_LIMIT: 20 rad/s at the knees, 32-37 elsewhere), the
  root under 3 m/s (a jog) and its acceleration, averaged over 0.1 s, under 30 m/s^2 (3 g: a jump's landing; video
  poses, noisier, reach 2-3 g walking);
- self-collision: an arm deeper than 1 cm in the trunk for no more than 0.2 s (the verification gate's depth);
- the IK solved at least 95 % of the frames.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from vpa_drake import robot
from vpa_drake.contact import runs
from vpa_drake.retarget.feet import sole_heights, stance_drift_mm
from vpa_drake.retarget.motion import RobotMotion

# Bumped whenever a bound or figure changes: a library build re-checks clips checked by another version.
CHECKS_VERSION = 3
MAX_BELOW_GROUND_M = 0.01
FLOATING_HEIGHT_M = 0.03
MAX_FLOATING_S = 0.5
MAX_ROOT_SPEED_MPS = 3.0
MAX_ROOT_ACCEL_MPS2 = 30.0
ACCEL_WINDOW_S = 0.1
SELF_COLLISION_DEPTH_M = 0.01
MAX_SELF_COLLISION_S = 0.2
MIN_SOLVED_FRACTION = 0.95


@dataclass(frozen=True)
class ClipChecks:
    """The checked figures of one clip and the reasons it fails (empty: it passes)."""

    joint_limit_violations: int
    lowest_sole_mm: float
    max_floating_s: float
    max_joint_speed_fraction: float
    max_root_speed_mps: float
    max_root_accel_mps2: float
    self_collision_s: float
    solved_fraction: float
    stance_drift_mm_p95: float | None
    stance_drift_mm_max: float | None
    reasons: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """Whether every check passed."""
        return not self.reasons

    def to_dict(self) -> dict:
        """JSON-ready form."""
        return {**asdict(self), "reasons": list(self.reasons), "ok": self.ok}


def check_clip(
    motion: RobotMotion, *, failed_frames: int = 0, self_collision_m: np.ndarray | None = None
) -> ClipChecks:
    """Check a retargeted clip; `self_collision_m` (T,) is its arm-into-body depth (sim/self_collision.py)."""
    qpos, dt = motion.qpos, 1.0 / motion.fps
    joints = qpos[:, robot.QPOS_JOINTS]
    violations = int(((joints < robot.POSITION_LOWER - 1e-6) | (joints > robot.POSITION_UPPER + 1e-6)).sum())
    soles = sole_heights(qpos).min(axis=2)  # (T, 2)
    floating = soles.min(axis=1) > FLOATING_HEIGHT_M
    max_floating = max((b - a for a, b in runs(floating)), default=0) * dt
    joint_speed = float((np.abs(motion.qvel[:, robot.QVEL_JOINTS]) / robot.as_vector(robot.VELOCITY_LIMIT)).max())
    root_v = motion.qvel[:, robot.QVEL_ROOT_LINEAR]
    window = max(1, int(round(ACCEL_WINDOW_S * motion.fps)))
    accel = np.abs(root_v[window:] - root_v[:-window]) / (window * dt) if len(root_v) > window else np.zeros((1, 3))
    depth = np.zeros(len(qpos)) if self_collision_m is None else np.asarray(self_collision_m)
    drift = stance_drift_mm(qpos, motion.fps)
    figures = dict(
        joint_limit_violations=violations,
        lowest_sole_mm=float(soles.min() * 1000),
        max_floating_s=float(max_floating),
        max_joint_speed_fraction=joint_speed,
        max_root_speed_mps=float(np.linalg.norm(root_v, axis=1).max()),
        max_root_accel_mps2=float(np.linalg.norm(accel, axis=1).max()),
        self_collision_s=float((depth > SELF_COLLISION_DEPTH_M).sum() * dt),
        solved_fraction=float(1.0 - failed_frames / max(len(qpos), 1)),
        stance_drift_mm_p95=float(np.percentile(drift, 95)) if len(drift) else None,
        stance_drift_mm_max=float(drift.max()) if len(drift) else None,
    )
    bounds = (
        ("joint_limit_violations", figures["joint_limit_violations"] > 0, "joints beyond their limits"),
        ("lowest_sole_mm", figures["lowest_sole_mm"] < -1000 * MAX_BELOW_GROUND_M, "a sole under the floor"),
        ("max_floating_s", figures["max_floating_s"] > MAX_FLOATING_S, "both feet off the ground too long"),
        ("max_joint_speed_fraction", joint_speed > 1.0, "a joint faster than its velocity limit"),
        ("max_root_speed_mps", figures["max_root_speed_mps"] > MAX_ROOT_SPEED_MPS, "the body faster than a jog"),
        ("max_root_accel_mps2", figures["max_root_accel_mps2"] > MAX_ROOT_ACCEL_MPS2, "the body accelerates over 3 g"),
        ("self_collision_s", figures["self_collision_s"] > MAX_SELF_COLLISION_S, "an arm through the body"),
        ("solved_fraction", figures["solved_fraction"] < MIN_SOLVED_FRACTION, "the IK failed on many frames"),
    )
    reasons = tuple(f"{why} ({name} {figures[name]:.3g})" for name, failed, why in bounds if failed)
    return ClipChecks(**figures, reasons=reasons)
