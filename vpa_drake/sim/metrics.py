"""Simulator-independent figures of a run, computed the same way for Drake and MuJoCo."""

from __future__ import annotations

import numpy as np

# A fall: the pelvis drops below this height (m) or tilts more than this from upright (rad).
FALL_PELVIS_HEIGHT_M = 0.5
FALL_TILT_RAD = 1.0


def pelvis_tilt(quat_wxyz: np.ndarray) -> np.ndarray:
    """Angle between the pelvis z axis and the world z axis. quat_wxyz: (T, 4) -> (T,)."""
    w, x, y, z = np.moveaxis(np.asarray(quat_wxyz), -1, 0)
    cos_tilt = 1.0 - 2.0 * (x * x + y * y)
    return np.arccos(np.clip(cos_tilt, -1.0, 1.0))


def fall_index(pelvis_z: np.ndarray, quat_wxyz: np.ndarray) -> int | None:
    """First sample where the robot counts as fallen, or None."""
    fallen = (pelvis_z < FALL_PELVIS_HEIGHT_M) | (pelvis_tilt(quat_wxyz) > FALL_TILT_RAD)
    return int(np.argmax(fallen)) if fallen.any() else None


def stand_metrics(
    times: np.ndarray, pelvis_z: np.ndarray, quat_wxyz: np.ndarray, *, wall_s: float, simulator: str
) -> dict:
    """metrics.json of a stand run. times, pelvis_z: (T,); quat_wxyz: (T, 4)."""
    fall = fall_index(pelvis_z, quat_wxyz)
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
