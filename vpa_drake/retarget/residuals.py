"""The IK retargeter's tracking terms as one weighted residual vector with its exact Jacobian (MuJoCo FK).

Why: SNOPT's quasi-Newton Hessian restarts from the identity every frame, so ~30 separate Drake costs take
~80 function evaluations a frame. Written as r(q) - s = 0 with cost 1/2 |s|^2 (slack variables s), SNOPT's
QP step sees the exact Jacobian of r and converges like Gauss-Newton (~10 evaluations), to the same optimum:
  position    w |p - t|^2          -> sqrt(2 w) (p - t)
  direction   c (1 - cos angle)    -> sqrt(c) (R v - d)            (|R v - d|^2 = 2 (1 - cos))
  orientation c (1 - cos angle)    -> sqrt(c / 2) (R e_i - T e_i)  (sum_i |.|^2 = 4 (1 - cos))
All terms are evaluated at once with numpy from MuJoCo's motion subspaces (no per-term Python loop), since
the residual is called several times per frame.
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
class TermLayout:
    """The fixed structure of the residual: term i is sqrt_weight_i * (R_body_i @ axis_i - target_i) where
    rotational_i (a direction), else sqrt_weight_i * (p_body_i + R_body_i @ axis_i - target_i) (a point fixed
    in the body at offset axis_i).

    Attributes:
        bodies: (n,) MuJoCo body ids.
        axes: (n, 3) body-frame unit vectors (direction terms) or point offsets (position terms).
        rotational: (n,) bool, True for direction terms.
    """

    bodies: np.ndarray
    axes: np.ndarray
    rotational: np.ndarray


def _chain_mask(model: mujoco.MjModel) -> np.ndarray:
    """(nbody, nv) bool: dof j moves body b (its joint is on b or one of b's ancestors)."""
    mask = np.zeros((model.nbody, model.nv), dtype=bool)
    for b in range(1, model.nbody):
        mask[b] = mask[model.body_parentid[b]]
        mask[b, model.dof_bodyid == b] = True
    return mask


class Residuals:
    """Evaluates a TermLayout's residuals and their Jacobian with respect to qpos (robot.QPOS_NAMES order, 30)."""

    def __init__(self, layout: TermLayout) -> None:
        self.model = _model()
        self.data = mujoco.MjData(self.model)
        self.layout = layout
        self._mask = _chain_mask(self.model)[layout.bodies][:, :, None]  # (n, nv, 1)

    def pattern(self) -> np.ndarray:
        """(3n, 30) bool: the qpos entries each residual row can depend on (the root and its body's chain)."""
        chain = self._mask[:, :, 0]
        out = np.ones((len(chain), len(robot.QPOS_NAMES)), dtype=bool)
        out[:, 7:] = chain[:, 6:]
        return np.repeat(out, 3, axis=0)

    def evaluate(self, qpos: np.ndarray, targets: np.ndarray, sqrt_weights: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """(values (3n,), Jacobian (3n, 30)) at `qpos` for per-term targets (n, 3) and weights (n,)."""
        m, d, lay = self.model, self.data, self.layout
        d.qpos[:] = qpos
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        rot = d.xmat[lay.bodies].reshape(-1, 3, 3)
        axes_world = np.einsum("nij,nj->ni", rot, lay.axes)
        points = d.xpos[lay.bodies] + axes_world
        current = np.where(lay.rotational[:, None], axes_world, points)
        values = (sqrt_weights[:, None] * (current - targets)).ravel()
        ang, lin = d.cdof[None, :, :3], d.cdof[None, :, 3:]  # (1, nv, 3): MuJoCo's mj_jac, all terms at once
        offset = (points - d.subtree_com[m.body_rootid[lay.bodies]])[:, None, :]
        jac_point = lin + _cross_last(ang, offset)  # d(position)/d(velocity), (n, nv, 3)
        jac_axis = _cross_last(ang, axes_world[:, None, :])  # d(R axis)/d(velocity)
        jac_vel = np.where(lay.rotational[:, None, None], jac_axis, jac_point) * self._mask
        jac_vel = (sqrt_weights[:, None, None] * jac_vel).transpose(0, 2, 1).reshape(len(values), m.nv)
        w, v = qpos[3], qpos[4:7]
        # body-frame angular velocity = E @ d(quat)/dt for a unit quaternion (w, v)
        quat_map = 2.0 * np.column_stack([-v, w * np.eye(3) - _cross(v)])
        jac = np.empty((len(values), len(robot.QPOS_NAMES)))
        jac[:, 0:3] = jac_vel[:, 0:3]
        jac[:, 3:7] = jac_vel[:, 3:6] @ quat_map
        jac[:, 7:] = jac_vel[:, 6:]
        return values, jac


def _cross(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _cross_last(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis, broadcast (np.cross is several times slower on these small arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)
