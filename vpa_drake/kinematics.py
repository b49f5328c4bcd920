"""Forward kinematics of the G1's 14 keypoints and root velocities from qpos (MuJoCo, fast, batched)."""

from __future__ import annotations

from functools import lru_cache

import mujoco
import numpy as np

from vpa_drake import robot
from vpa_drake.paths import models_dir


@lru_cache(maxsize=1)
def _kinematics_model() -> tuple[mujoco.MjModel, np.ndarray]:
    model = mujoco.MjModel.from_xml_path(str(models_dir() / robot.MODEL_FILE))
    ids = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in robot.KEYPOINT_BODIES.values()])
    return model, ids


def keypoints_from_qpos(qpos: np.ndarray) -> np.ndarray:
    """World positions of robot.KEYPOINT_NAMES. qpos: (T, 30) in robot.QPOS_NAMES order -> (T, 14, 3)."""
    model, ids = _kinematics_model()
    data = mujoco.MjData(model)
    qpos = np.atleast_2d(qpos)
    out = np.empty((len(qpos), len(ids), 3))
    for t, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out[t] = data.xpos[ids]
    return out


def qvel_from_qpos(qpos: np.ndarray, fps: float) -> np.ndarray:
    """Finite-difference velocities in MuJoCo's convention. qpos (T, 30) -> qvel (T, 29).

    qvel = root linear velocity (world frame), root angular velocity (body frame), joint velocities.
    """
    model, _ = _kinematics_model()
    qpos = np.atleast_2d(qpos)
    qvel = np.zeros((len(qpos), model.nv))
    for t in range(len(qpos) - 1):
        mujoco.mj_differentiatePos(model, qvel[t], 1.0 / fps, qpos[t], qpos[t + 1])
    if len(qpos) > 1:
        qvel[-1] = qvel[-2]
    return qvel
