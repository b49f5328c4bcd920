"""The IK retargeter's tracking terms as one weighted residual vector with its exact Jacobian (MuJoCo FK).

Why: SNOPT's quasi-Newton Hessian restarts from the identity every frame, so ~30 separate Drake costs take
~80 function evaluations a frame. Written as r(q) - s = 0 with cost 1/2 |s|^2 (slack variables s), SNOPT's
QP step sees the exact Jacobian of r and converges like Gauss-Newton (~10 evaluations), to the same optimum:
  position    w |p - t|^2          -> sqrt(2 w) (p - t)
  direction   c (1 - cos angle)    -> sqrt(c) (R v - d)            (|R v - d|^2 = 2 (1 - cos))
  orientation c (1 - cos angle)    -> sqrt(c / 2) (R e_i - T e_i)  (sum_i |.|^2 = 4 (1 - cos))
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np

from vpa_drake import robot
from vpa_drake.paths import models_dir


@lru_cache(maxsize=1)
def _model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(models_dir() / robot.MODEL_FILE))


def body_id(name: str) -> int:
    """MuJoCo body id of a G1 body."""
    return mujoco.mj_name2id(_model(), mujoco.mjtObj.mjOBJ_BODY, name)


@dataclass(frozen=True)
class Term:
    """One vector residual sqrt_weight * (R_body @ axis - target) (rotation terms, axis set) or
    sqrt_weight * (p_body - target) (position terms, axis None)."""

    body: int
    axis: np.ndarray | None
    target: np.ndarray
    sqrt_weight: float


def _cross(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class Residuals:
    """Evaluates stacked Terms and their Jacobian with respect to qpos (robot.QPOS_NAMES order, 30)."""

    def __init__(self) -> None:
        self.model = _model()
        self.data = mujoco.MjData(self.model)
        self._jacp = np.zeros((3, self.model.nv))
        self._jacr = np.zeros((3, self.model.nv))

    def evaluate(self, qpos: np.ndarray, terms: list[Term]) -> tuple[np.ndarray, np.ndarray]:
        """(values (3 * len(terms),), Jacobian (3 * len(terms), 30)) at `qpos`."""
        d = self.data
        d.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        w, v = qpos[3], qpos[4:7]
        # body-frame angular velocity = E @ d(quat)/dt for a unit quaternion (w, v)
        quat_map = 2.0 * np.column_stack([-v, w * np.eye(3) - _cross(v)])
        values = np.empty(3 * len(terms))
        jac_vel = np.empty((3 * len(terms), self.model.nv))
        for i, term in enumerate(terms):
            mujoco.mj_jacBody(self.model, d, self._jacp, self._jacr, term.body)
            rows = slice(3 * i, 3 * i + 3)
            if term.axis is None:
                values[rows] = term.sqrt_weight * (d.xpos[term.body] - term.target)
                jac_vel[rows] = term.sqrt_weight * self._jacp
            else:
                u = d.xmat[term.body].reshape(3, 3) @ term.axis
                values[rows] = term.sqrt_weight * (u - term.target)
                jac_vel[rows] = -term.sqrt_weight * (_cross(u) @ self._jacr)
        jac = np.empty((len(values), len(robot.QPOS_NAMES)))
        jac[:, 0:3] = jac_vel[:, 0:3]
        jac[:, 3:7] = jac_vel[:, 3:6] @ quat_map
        jac[:, 7:] = jac_vel[:, 6:]
        return values, jac
