"""Forward kinematics of a robot's 14 keypoints and root velocities from qpos (MuJoCo, fast, batched)."""

from __future__ import annotations

from functools import cache

import mujoco
import numpy as np

from vpa_drake.paths import models_dir
from vpa_drake.robots import G1, RobotSpec


@cache
def _kinematics_model(spec: RobotSpec) -> tuple[mujoco.MjModel, np.ndarray]:
    model = mujoco.MjModel.from_xml_path(str(models_dir() / spec.model_file))
    ids = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in spec.keypoint_bodies.values()])
    return model, ids


def keypoints_from_qpos(qpos: np.ndarray, spec: RobotSpec = G1) -> np.ndarray:
    """World positions of the 14 keypoints (spec.keypoint_bodies order). qpos: (T, 7 + joints) in spec.qpos_names
    order -> (T, 14, 3)."""
    model, ids = _kinematics_model(spec)
    data = mujoco.MjData(model)
    qpos = np.atleast_2d(qpos)
    out = np.empty((len(qpos), len(ids), 3))
    for t, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out[t] = data.xpos[ids]
    return out


def qvel_from_qpos(qpos: np.ndarray, fps: float, spec: RobotSpec = G1) -> np.ndarray:
    """Finite-difference velocities in MuJoCo's convention. qpos (T, 7 + joints) -> qvel (T, 6 + joints).

    qvel = root linear velocity (world frame), root angular velocity (body frame), joint velocities.
    """
    model, _ = _kinematics_model(spec)
    qpos = np.atleast_2d(qpos)
    qvel = np.zeros((len(qpos), model.nv))
    for t in range(len(qpos) - 1):
        mujoco.mj_differentiatePos(model, qvel[t], 1.0 / fps, qpos[t], qpos[t + 1])
    if len(qpos) > 1:
        qvel[-1] = qvel[-2]
    return qvel
