"""What a fall is, for the verdict of either simulator and for `vpa stand` (numpy only, no simulator).

A fall is judged against the reference, not against fixed heights: a motion that bends over a box or crouches
takes the pelvis below any fixed height and tilts it past any fixed angle on its own. The robot has fallen when
its pelvis is `FALL_DROP_M` below the reference's pelvis, or its pelvis up axis is `FALL_TILT_RAD` from the
reference's. Without a reference (standing), the reference is where the run started, upright.

Training ends an episode earlier (`rl.config.Terminations`: 0.25 m either way, 0.8 rad, a 0.5 m mean keypoint
deviation), so the policy never learns to ride a tilt the verdict would still accept; the verdict's tracking
breakdown (`evaluation.MAX_MEAN_KEYPOINT_DEVIATION_M`) is the keypoint rule.
"""

from __future__ import annotations

import numpy as np

from vpa_drake import robot
from vpa_drake.rotations import quat_to_matrix

FALL_DROP_M = 0.25
FALL_TILT_RAD = 1.0
# After a fall a run goes on this much longer (s), so its recording shows the fall, then stops (both simulators).
AFTER_FALL_S = 0.5
UPRIGHT_WXYZ = np.array([1.0, 0.0, 0.0, 0.0])


def tilt_between(quat_wxyz: np.ndarray, reference_wxyz: np.ndarray) -> np.ndarray:
    """Angle (rad) between the body z axes of two orientations (roll/pitch difference, heading ignored)."""
    up, reference_up = (quat_to_matrix(np.asarray(q, float))[..., :, 2] for q in (quat_wxyz, reference_wxyz))
    cos = (up * reference_up).sum(-1)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def pelvis_tilt(quat_wxyz: np.ndarray) -> np.ndarray:
    """Angle between the pelvis z axis and the world z axis. quat_wxyz: (T, 4) -> (T,)."""
    return tilt_between(quat_wxyz, UPRIGHT_WXYZ)


def fallen(
    pelvis_z: np.ndarray, quat_wxyz: np.ndarray, reference_z: np.ndarray, reference_wxyz: np.ndarray | None = None
) -> np.ndarray:
    """(T,) bool: the pelvis `FALL_DROP_M` below the reference's or tilted `FALL_TILT_RAD` from it.

    pelvis_z, reference_z: (T,) or scalars; quat_wxyz, reference_wxyz: (T, 4) or (4,) (default upright).
    """
    reference_wxyz = UPRIGHT_WXYZ if reference_wxyz is None else reference_wxyz
    drop = np.asarray(reference_z, float) - np.asarray(pelvis_z, float)
    return (drop > FALL_DROP_M) | (tilt_between(quat_wxyz, reference_wxyz) > FALL_TILT_RAD)


def fall_index(
    pelvis_z: np.ndarray, quat_wxyz: np.ndarray, reference_z: np.ndarray, reference_wxyz: np.ndarray | None = None
) -> int | None:
    """First sample where the robot counts as fallen (`fallen`), or None."""
    down = fallen(pelvis_z, quat_wxyz, reference_z, reference_wxyz)
    return int(np.argmax(down)) if down.any() else None


def stand_metrics(
    times: np.ndarray,
    pelvis_z: np.ndarray,
    quat_wxyz: np.ndarray,
    *,
    wall_s: float,
    simulator: str,
    standing_height_m: float = robot.DEFAULT_BASE_HEIGHT,
) -> dict:
    """metrics.json of a stand run, judged against the default pose upright (its pelvis at `standing_height_m`, the
    robot's default base height: the G1's unless given). times, pelvis_z: (T,); quat_wxyz: (T, 4)."""
    fall = fall_index(pelvis_z, quat_wxyz, standing_height_m)
    return {
        "simulator": simulator,
        "fell": fall is not None,
        "fell_at_s": None if fall is None else float(times[fall]),
        "pelvis_height_start_m": float(pelvis_z[0]),
        "pelvis_height_min_m": float(pelvis_z.min()),
        "pelvis_height_final_m": float(pelvis_z[-1]),
        "max_tilt_rad": float(pelvis_tilt(quat_wxyz).max()),
        "duration_s": float(times[-1]),
        "wall_time_s": float(wall_s),
        "realtime_factor": float(times[-1] / wall_s) if wall_s > 0 else float("inf"),
    }
