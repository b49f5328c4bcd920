"""The G1's sole points (the foot contact spheres of the MJCF) and foot metrics: ground clearance, stance slide."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np

from vpa_drake import robot
from vpa_drake.paths import models_dir

SIDES = ("left", "right")


@dataclass(frozen=True)
class SoleSpheres:
    """Foot contact spheres per side: centres in the foot body frame (4, 3) and radius (m)."""

    centres: dict[str, np.ndarray]
    radius: float


@lru_cache(maxsize=1)
def _model() -> tuple[mujoco.MjModel, dict[str, np.ndarray], dict[str, int]]:
    model = mujoco.MjModel.from_xml_path(str(models_dir() / robot.MODEL_FILE))
    geoms, bodies = {}, {}
    for side in SIDES:
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, i) or "" for i in range(model.ngeom)]
        geoms[side] = np.array([i for i, n in enumerate(names) if n.startswith(f"{side}_foot_contact")])
        bodies[side] = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.FOOT_BODIES[side])
    return model, geoms, bodies


def sole_spheres() -> SoleSpheres:
    """The foot contact spheres as the MJCF defines them."""
    model, geoms, _ = _model()
    radius = float(model.geom_size[geoms["left"][0], 0])
    return SoleSpheres({s: model.geom_pos[g].copy() for s, g in geoms.items()}, radius)


def sole_heights(qpos: np.ndarray) -> np.ndarray:
    """Lowest point of every sole sphere above z = 0. qpos (T, 30) -> (T, 2, 4) (m), sides left, right."""
    model, geoms, _ = _model()
    data = mujoco.MjData(model)
    qpos = np.atleast_2d(qpos)
    out = np.empty((len(qpos), 2, len(geoms["left"])))
    for t, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for k, side in enumerate(SIDES):
            out[t, k] = data.geom_xpos[geoms[side], 2] - model.geom_size[geoms[side], 0]
    return out


def sole_centres(qpos: np.ndarray) -> np.ndarray:
    """World position of each sole's centre (mean of its spheres). qpos (T, 30) -> (T, 2, 3)."""
    model, geoms, _ = _model()
    data = mujoco.MjData(model)
    qpos = np.atleast_2d(qpos)
    out = np.empty((len(qpos), 2, 3))
    for t, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for k, side in enumerate(SIDES):
            out[t, k] = data.geom_xpos[geoms[side]].mean(axis=0)
    return out


@dataclass(frozen=True)
class FootMetrics:
    """Ground clearance and stance sliding of a robot motion.

    Attributes:
        lowest_m: Lowest sole point over the motion (m; negative = below the ground).
        frames_below_1cm: Frames with a sole point below -1 cm.
        slide_mm_per_frame_mean: Mean horizontal sole-centre motion per frame while in stance (mm).
        slide_mm_per_frame_max: Its maximum (mm).
    """

    lowest_m: float
    frames_below_1cm: int
    slide_mm_per_frame_mean: float
    slide_mm_per_frame_max: float


def foot_metrics(qpos: np.ndarray, stance: np.ndarray) -> FootMetrics:
    """Clearance and stance slide of `qpos` (T, 30) given stance flags (T, 2); a step counts if both of its
    frames are stance."""
    heights = sole_heights(qpos).min(axis=2)
    centres = sole_centres(qpos)
    step = np.linalg.norm(np.diff(centres[..., :2], axis=0), axis=-1)
    both = stance[1:] & stance[:-1]
    slides = step[both] * 1e3
    return FootMetrics(
        lowest_m=float(heights.min()),
        frames_below_1cm=int((heights.min(axis=1) < -0.01).sum()),
        slide_mm_per_frame_mean=float(slides.mean()) if slides.size else 0.0,
        slide_mm_per_frame_max=float(slides.max()) if slides.size else 0.0,
    )
