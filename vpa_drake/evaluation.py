"""Evaluation shared by every simulator and report: MPJPE (global, root-relative, per group), the feasibility
figures (contact, impacts, limits, self-collision, balance: feasibility.py), the gate's checks (gate.py), success
and the failure modes. Keypoints are robot.KEYPOINT_NAMES (14).
"""

from __future__ import annotations

from dataclasses import MISSING, dataclass, fields

import numpy as np

from vpa_drake import robot
from vpa_drake.contact import loaded
from vpa_drake.errors import InputError
from vpa_drake.falls import fall_index
from vpa_drake.feasibility import feasibility_figures, sample_dt
from vpa_drake.fileio import save_npz_atomic
from vpa_drake.gate import Gate, gate_checks, gate_failures, load_gate

# Success requires the mean keypoint deviation to stay below this (m) throughout (the paper's criterion).
MAX_MEAN_KEYPOINT_DEVIATION_M = 0.5
_PELVIS = robot.KEYPOINT_NAMES.index("pelvis")
_GROUP_INDICES = {g: [robot.KEYPOINT_NAMES.index(k) for k in ks] for g, ks in robot.KEYPOINT_GROUPS.items()}


def keypoint_errors(actual: np.ndarray, reference: np.ndarray, *, root_relative: bool = False) -> np.ndarray:
    """Per-frame, per-keypoint Euclidean error (m). actual, reference: (T, 14, 3) -> (T, 14)."""
    actual, reference = np.asarray(actual, float), np.asarray(reference, float)
    if actual.shape != reference.shape or actual.shape[1:] != (len(robot.KEYPOINT_NAMES), 3):
        raise ValueError(f"keypoints must both be (T, 14, 3), got {actual.shape} and {reference.shape}")
    if root_relative:
        actual = actual - actual[:, _PELVIS : _PELVIS + 1]
        reference = reference - reference[:, _PELVIS : _PELVIS + 1]
    return np.linalg.norm(actual - reference, axis=-1)


def mean_keypoint_deviation(actual: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Mean over keypoints of the global error, per frame (m). Shape (T,)."""
    return keypoint_errors(actual, reference).mean(axis=1)


def tracking_metrics(actual: np.ndarray, reference: np.ndarray) -> dict:
    """MPJPE in mm: global and root-relative over the 14 keypoints, and per group (paper's Table 4 columns)."""
    errors = keypoint_errors(actual, reference)
    relative = keypoint_errors(actual, reference, root_relative=True)
    return {
        "mpjpe_mm": float(errors.mean() * 1000),
        "mpjpe_root_relative_mm": float(relative.mean() * 1000),
        "mpjpe_by_group_mm": {g: float(errors[:, idx].mean() * 1000) for g, idx in _GROUP_INDICES.items()},
        "max_mean_keypoint_deviation_m": float(errors.mean(axis=1).max()),
    }


# The robot is disturbed when its mean keypoint deviation exceeds the first (m), and has recovered when it
# comes back under the second.
DISTURBED_DEVIATION_M = 0.25
RECOVERED_DEVIATION_M = 0.15
# A tracking breakdown followed by a fall within this time (s) is the fall's doing, not a breakdown.
FALL_GRACE_S = 0.5
# Failure modes named in the verdict (the paper's three; the gate's in vpa_drake/gate.py).
LOSS_OF_BALANCE = "loss of balance"
UNSTABLE_RECOVERY = "unstable recovery"
TRACKING_BREAKDOWN = "tracking breakdown"


@dataclass(frozen=True)
class RunLog:
    """What one tracking run recorded, sampled at common times, from either simulator.

    Shapes: times (T,); keypoints, reference_keypoints (T, 14, 3); pelvis_z (T,); pelvis_quat_wxyz (T, 4);
    foot_force_n (T, 2) normal force left/right; support_margin_m (T,) CoP to support edge
    (`contact.support_margin`), NaN without contact; foot_velocity (T, 2, 3) world velocity of each foot.
    Optional (None in older logs): com (T, 3) centre of mass; cop_xy (T, 2) centre of pressure, NaN without
    contact; support_polygon_xy (T, V, 2) the polygon of the loaded contact points (counter-clockwise),
    NaN-padded; joint_pos, reference_joint_pos (T, 23) joint angles of the robot and of the reference
    (robot.JOINT_NAMES); foot_pos (T, 2, 3), foot_quat_wxyz (T, 2, 4) foot body poses; foot_force_mean_n
    (T, 2) the normal force per foot averaged over the physics steps since the previous sample (the impulse
    over the control period, as a force plate low-passed at the control rate reads it); torque (T, 23)
    applied actuator torques; self_collision_m (T,) deepest arm-into-body penetration; reference_stance (T, 2)
    the reference's feet in stance (`contact.ROBOT_SOLE`); body_weight_n the weight the feet carry (robot and
    payload); reference_pelvis_quat_wxyz (T, 4) the reference's pelvis orientation (None: upright), which with
    the reference's pelvis keypoint height judges a fall (`falls`).
    """

    times: np.ndarray
    keypoints: np.ndarray
    reference_keypoints: np.ndarray
    pelvis_z: np.ndarray
    pelvis_quat_wxyz: np.ndarray
    foot_force_n: np.ndarray
    support_margin_m: np.ndarray
    foot_velocity: np.ndarray
    wall_time_s: float
    com: np.ndarray | None = None
    cop_xy: np.ndarray | None = None
    support_polygon_xy: np.ndarray | None = None
    joint_pos: np.ndarray | None = None
    reference_joint_pos: np.ndarray | None = None
    foot_pos: np.ndarray | None = None
    foot_quat_wxyz: np.ndarray | None = None
    foot_force_mean_n: np.ndarray | None = None
    torque: np.ndarray | None = None
    self_collision_m: np.ndarray | None = None
    reference_stance: np.ndarray | None = None
    body_weight_n: float | None = None
    reference_pelvis_quat_wxyz: np.ndarray | None = None

    def qpos(self) -> np.ndarray | None:
        """(T, 30) configurations (robot.QPOS_NAMES order) from the logged pelvis pose and joints; None without
        joints. The pelvis keypoint is the floating base's origin."""
        if self.joint_pos is None:
            return None
        pelvis = self.keypoints[:, robot.KEYPOINT_NAMES.index("pelvis")]
        return np.concatenate([pelvis, self.pelvis_quat_wxyz, self.joint_pos], axis=1)

    def save(self, path) -> None:
        """Write the arrays to `.npz` atomically (notebooks and reports read them back with `load`)."""
        save_npz_atomic(
            path,
            **{f.name: np.asarray(getattr(self, f.name)) for f in fields(self) if getattr(self, f.name) is not None},
        )

    @classmethod
    def load(cls, path) -> RunLog:
        """Read a RunLog `.npz` (no pickles); optional arrays absent from the file are None."""
        with np.load(path, allow_pickle=False) as data:
            missing = {f.name for f in fields(cls) if f.default is MISSING} - set(data.files)
            if missing:
                raise InputError(f"{path}: not a run log, missing arrays {sorted(missing)}")
            values = {f.name: data[f.name] for f in fields(cls) if f.name in data.files}
        for name in ("wall_time_s", "body_weight_n"):
            if name in values:
                values[name] = float(values[name])
        return cls(**values)


def recoveries(deviation: np.ndarray) -> int:
    """How often the mean keypoint deviation (T,) rose past DISTURBED and came back under RECOVERED."""
    count, disturbed = 0, False
    for d in deviation:
        if not disturbed and d > DISTURBED_DEVIATION_M:
            disturbed = True
        elif disturbed and d < RECOVERED_DEVIATION_M:
            disturbed, count = False, count + 1
    return count


def failure_mode(times: np.ndarray, fell_index: int | None, breakdown_index: int | None, deviation: np.ndarray):
    """Name the failure, or None for a success.

    Tracking breakdown: the mean keypoint deviation passed 0.5 m with no fall within FALL_GRACE_S after.
    Unstable recovery: a fall after the robot had been disturbed (deviation over 0.25 m) and recovered
    (back under 0.15 m) at least once. Loss of balance: any other fall.
    """
    if fell_index is None and breakdown_index is None:
        return None
    if breakdown_index is not None and (
        fell_index is None or times[fell_index] > times[breakdown_index] + FALL_GRACE_S
    ):
        return TRACKING_BREAKDOWN
    return UNSTABLE_RECOVERY if recoveries(deviation[: fell_index + 1]) >= 1 else LOSS_OF_BALANCE


def evaluate_run(log: RunLog, gate: Gate | None = None) -> dict:
    """Tracking, contact, limit and balance figures of a run, its gate checks, success and failure mode.

    The run succeeds when it neither falls nor breaks down (the paper's criterion) and passes every check of
    `gate` (default: systems/verify.yaml). Figures cover the run up to its fall or breakdown.
    `gate_failures` lists every failure mode; `failure_mode` is the first (the paper's, else the gate's).
    """
    gate = gate or load_gate()
    pelvis = robot.KEYPOINT_NAMES.index("pelvis")
    fell = fall_index(
        log.pelvis_z, log.pelvis_quat_wxyz, log.reference_keypoints[:, pelvis, 2], log.reference_pelvis_quat_wxyz
    )
    deviation = mean_keypoint_deviation(log.keypoints, log.reference_keypoints)
    broke = np.flatnonzero(deviation > MAX_MEAN_KEYPOINT_DEVIATION_M)
    breakdown = int(broke[0]) if len(broke) else None
    stop = min(i for i in (fell, breakdown, len(log.times) - 1) if i is not None)
    mode = failure_mode(log.times, fell, breakdown, deviation)
    figures = {
        **tracking_metrics(log.keypoints[: stop + 1], log.reference_keypoints[: stop + 1]),
        **feasibility_figures(log, stop, self_collision_depth_m=gate.self_collision_depth_m),
        "foot_slip_m": foot_slip_m(log, stop),
        "peak_contact_force_n": float(log.foot_force_n[: stop + 1].sum(axis=1).max()),
    }
    checks = gate_checks(figures, gate)
    failures = ([mode] if mode else []) + gate_failures(checks)
    return {
        **figures,
        "completed": mode is None,
        "success": not failures,
        "failure_mode": failures[0] if failures else None,
        "gate_failures": failures,
        "gate_checks": checks,
        "fell": fell is not None,
        "fell_at_s": None if fell is None else float(log.times[fell]),
        "tracking_breakdown_at_s": None if breakdown is None else float(log.times[breakdown]),
        "duration_s": float(log.times[-1]),
        "wall_time_s": float(log.wall_time_s),
        "realtime_factor": float(log.times[-1] / log.wall_time_s) if log.wall_time_s > 0 else None,
    }


def foot_slip_m(log: RunLog, stop: int) -> float:
    """Horizontal distance the loaded feet travelled over the run, both feet summed (m): the run total."""
    dt = sample_dt(log.times)
    weight = log.body_weight_n if log.body_weight_n is not None else robot.BODY_WEIGHT_N
    stance = loaded(log.foot_force_n, weight, float(np.median(dt)))
    speed = np.linalg.norm(log.foot_velocity[..., :2], axis=-1)
    return float((speed * stance * dt[:, None])[: stop + 1].sum())
