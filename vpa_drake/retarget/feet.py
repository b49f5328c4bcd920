"""A robot's sole points (the foot contact spheres of its MJCF; the G1's by default) and foot metrics: ground
clearance, stance slide."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import mujoco
import numpy as np

from vpa_drake.contact import ROBOT_SOLE, SIDES, kinematic_stance, lowest_point_motion, stance_phases
from vpa_drake.paths import models_dir
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.robots.spec import QPOS_ROOT_QUAT


@dataclass(frozen=True)
class SoleSpheres:
    """Foot contact spheres per side: centres in the foot body frame (4, 3) and radius (m)."""

    centres: dict[str, np.ndarray]
    radius: float


@cache
def _model(spec: RobotSpec) -> tuple[mujoco.MjModel, dict[str, np.ndarray], dict[str, int]]:
    model = mujoco.MjModel.from_xml_path(str(models_dir() / spec.model_file))
    geoms, bodies = {}, {}
    for side in SIDES:
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, i) or "" for i in range(model.ngeom)]
        geoms[side] = np.array([i for i, n in enumerate(names) if n.startswith(f"{side}_foot_contact")])
        bodies[side] = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, spec.foot_bodies[side])
    return model, geoms, bodies


def sole_spheres(spec: RobotSpec = G1) -> SoleSpheres:
    """The foot contact spheres as the MJCF defines them."""
    model, geoms, _ = _model(spec)
    radius = float(model.geom_size[geoms["left"][0], 0])
    return SoleSpheres({s: model.geom_pos[g].copy() for s, g in geoms.items()}, radius)


def sole_sphere_centres(qpos: np.ndarray, spec: RobotSpec = G1) -> np.ndarray:
    """World centres of every sole sphere. qpos (T, 7 + J) -> (T, 2, 4, 3), sides left, right."""
    model, geoms, _ = _model(spec)
    data = mujoco.MjData(model)
    qpos = np.atleast_2d(qpos)
    out = np.empty((len(qpos), 2, len(geoms["left"]), 3))
    for t, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for k, side in enumerate(SIDES):
            out[t, k] = data.geom_xpos[geoms[side]]
    return out


def sole_heights(qpos: np.ndarray, spec: RobotSpec = G1) -> np.ndarray:
    """Lowest point of every sole sphere above z = 0. qpos (T, 7 + J) -> (T, 2, 4) (m), sides left, right."""
    return sole_sphere_centres(qpos, spec)[..., 2] - sole_spheres(spec).radius


def sole_centres(qpos: np.ndarray, spec: RobotSpec = G1) -> np.ndarray:
    """World position of each sole's centre (mean of its spheres). qpos (T, 7 + J) -> (T, 2, 3)."""
    return sole_sphere_centres(qpos, spec).mean(axis=2)


def reference_stance(qpos: np.ndarray, fps: float, spec: RobotSpec = G1) -> np.ndarray:
    """(T, 2) bool stance of a robot motion's feet (left, right) by `contact.ROBOT_SOLE`: the lowest sole point
    near the ground (z = 0) and slow."""
    height, moves = lowest_point_motion(sole_sphere_centres(qpos, spec))
    return kinematic_stance(height, np.linalg.norm(moves, axis=-1) * fps, fps, ROBOT_SOLE)


def pin_stance_feet(qpos: np.ndarray, stance: np.ndarray, spec: RobotSpec = G1) -> np.ndarray:
    """qpos (T, 7 + J) with the whole robot moved on the ground plane so that the ground-contact points of the feet
    in `stance` (T, 2) stay put, frame by frame (holosoma's anti-skate): of the feet that are also on the ground
    (lowest point within `contact.ROBOT_SOLE`'s height; the G1's shorter foot leaves the ground before a human's toe
    does), one is held by a translation, two by the turn about the vertical and the translation that hold both best
    (least squares; with a translation alone the two feet of a double support slid 13-63 mm apart on the shared
    mocap). The body then moves as far as its stance feet carry it; poses and heights are unchanged."""
    centres = sole_sphere_centres(qpos, spec)  # (T, 2, S, 3)
    height, _ = lowest_point_motion(centres)
    lowest = centres[..., 2].argmin(axis=2)[1:, :, None, None]  # (T - 1, 2, 1, 1): the sphere on the ground now
    planted = stance & (height < ROBOT_SOLE.height_m)
    held = (planted[1:] & planted[:-1]).astype(float)[..., None]  # (T - 1, 2, 1): planted in both frames of a step
    count = held.sum(axis=1)  # (T - 1, 1)
    now = np.take_along_axis(centres[1:, ..., :2], lowest, axis=2)[:, :, 0]  # (T - 1, 2, 2)
    before = np.take_along_axis(centres[:-1, ..., :2], lowest, axis=2)[:, :, 0]  # the same spheres, the last frame
    now_mean = (now * held).sum(axis=1) / np.maximum(count, 1)
    before_mean = (before * held).sum(axis=1) / np.maximum(count, 1)
    # The correction x -> R(turn) x + shift: a step's turn is the least-squares turn from `now` to `before` (two held
    # feet; none for one), whatever the correction so far, so the turns add up; then each step's shift keeps the held
    # points' mean where the last frame's correction put it.
    a, b = (now - now_mean[:, None]) * held, (before - before_mean[:, None]) * held
    cross, dot = (a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]).sum(axis=1), (a * b).sum(axis=(1, 2))
    step_turn = np.where(count[:, 0] == 2, np.arctan2(cross, dot), 0.0)
    turn = np.concatenate([[0.0], np.cumsum(step_turn)])  # (T,)
    step_shift = _rotate(before_mean, turn[:-1]) - _rotate(now_mean, turn[1:])
    shift = np.concatenate([np.zeros((1, 2)), np.cumsum(step_shift * (count > 0), axis=0)])
    out = np.array(qpos, dtype=np.float64, copy=True)
    out[:, :2] = _rotate(out[:, :2], turn) + shift
    out[:, QPOS_ROOT_QUAT] = _yawed(out[:, QPOS_ROOT_QUAT], turn)
    return out


def _rotate(xy: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Points (N, 2) turned by `angle` (N,) about the origin."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * xy[:, 0] - s * xy[:, 1], s * xy[:, 0] + c * xy[:, 1]], axis=1)


def _yawed(quat_wxyz: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rz(angle) * q (wxyz), per row (N, 4), (N,)."""
    w, z = np.cos(angle / 2), np.sin(angle / 2)
    q0, q1, q2, q3 = quat_wxyz.T
    return np.stack([w * q0 - z * q3, w * q1 - z * q2, w * q2 + z * q1, w * q3 + z * q0], axis=1)


def stance_drift_mm(qpos: np.ndarray, fps: float, spec: RobotSpec = G1) -> np.ndarray:
    """Per stance phase of a robot motion (`reference_stance`), how far its ground-contact point drifted (mm): the
    largest horizontal distance from where the stance began (`contact.stance_phases`)."""
    height, moves = lowest_point_motion(sole_sphere_centres(qpos, spec))
    stance = kinematic_stance(height, np.linalg.norm(moves, axis=-1) * fps, fps, ROBOT_SOLE)
    return np.array([phase.slip_m * 1000 for phase in stance_phases(stance, moves)])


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


def foot_metrics(qpos: np.ndarray, stance: np.ndarray, spec: RobotSpec = G1) -> FootMetrics:
    """Clearance and stance slide of `qpos` (T, 7 + J) given stance flags (T, 2); a step counts if both of its
    frames are stance."""
    heights = sole_heights(qpos, spec).min(axis=2)
    centres = sole_centres(qpos, spec)
    step = np.linalg.norm(np.diff(centres[..., :2], axis=0), axis=-1)
    both = stance[1:] & stance[:-1]
    slides = step[both] * 1e3
    return FootMetrics(
        lowest_m=float(heights.min()),
        frames_below_1cm=int((heights.min(axis=1) < -0.01).sum()),
        slide_mm_per_frame_mean=float(slides.mean()) if slides.size else 0.0,
        slide_mm_per_frame_max=float(slides.max()) if slides.size else 0.0,
    )
