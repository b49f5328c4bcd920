"""The IK retargeter's tracking terms as one weighted residual vector with its exact Jacobian (MuJoCo FK).

Why: SNOPT's quasi-Newton Hessian restarts from the identity every frame, so ~30 separate Drake costs take
~80 function evaluations a frame. Written as r(q) - s = 0 with cost 1/2 |s|^2 (slack variables s), SNOPT's
QP step sees the exact Jacobian of r and converges like Gauss-Newton (~10 evaluations), to the same optimum:
  position    w |p - t|^2          -> sqrt(2 w) (p - t)
  direction   c (1 - cos angle)    -> sqrt(c) (R v - d)            (|R v - d|^2 = 2 (1 - cos))
  orientation c (1 - cos angle)    -> sqrt(c / 2) (R e_i - T e_i)  (sum_i |.|^2 = 4 (1 - cos))
All terms are evaluated at once with numpy from MuJoCo's motion subspaces (no per-term Python loop), since
the residual is called several times per frame. The default Newton solver (newton.py) takes the same rows with
their Jacobian in MuJoCo's velocity coordinates and their exact second-order term (`Residuals.curvature`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import mujoco
import numpy as np

from vpa_drake.paths import models_dir
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.robots.spec import QPOS_ROOT_POS, QPOS_ROOT_QUAT, QVEL_ROOT_ANGULAR_BODY, QVEL_ROOT_LINEAR


@cache
def _model(spec: RobotSpec) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(models_dir() / spec.model_file))


def body_id(name: str, spec: RobotSpec = G1) -> int:
    """MuJoCo body id of a body of the robot."""
    return mujoco.mj_name2id(_model(spec), mujoco.mjtObj.mjOBJ_BODY, name)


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
    """Evaluates a TermLayout's residuals and their Jacobian with respect to qpos (spec.qpos_names order, 7 + J)."""

    def __init__(self, layout: TermLayout, spec: RobotSpec = G1) -> None:
        self.model = _model(spec)
        self.spec = spec
        self.data = mujoco.MjData(self.model)
        self.layout = layout
        chain = _chain_mask(self.model)
        self._mask = chain[layout.bodies]  # (n, nv)
        self._row_mask = np.repeat(self._mask, 3, axis=0).astype(float)  # (3n, nv)
        self._point_rows = np.kron(~layout.rotational[:, None], np.eye(3))  # (3n, 3): picks lin for point terms
        body = self.model.dof_bodyid
        self._ancestor = chain[body].T & (body[:, None] != body[None, :])  # [j, k]: dof j moves dof k's body
        free = self.model.jnt_type[self.model.dof_jntid] == mujoco.mjtJoint.mjJNT_FREE
        turns = ~free | (np.arange(self.model.nv) - self.model.jnt_dofadr[self.model.dof_jntid] >= 3)
        self._same_body = (body[:, None] == body[None, :]) & turns[:, None] & turns[None, :]  # turning dofs

    def pattern(self) -> np.ndarray:
        """(3n, 7 + J) bool: the qpos entries each residual row can depend on (the root and its body's chain)."""
        chain = self._mask
        out = np.ones((len(chain), self.model.nq), dtype=bool)
        out[:, self.spec.qpos_joints] = chain[:, self.spec.qvel_joints]
        return np.repeat(out, 3, axis=0)

    def evaluate(
        self, qpos: np.ndarray, targets: np.ndarray, sqrt_weights: np.ndarray, *, velocity: bool = False
    ) -> tuple[np.ndarray, np.ndarray]:
        """(values (3n,), Jacobian) at `qpos` for per-term targets (n, 3) and weights (n,). The Jacobian is with
        respect to qpos (3n, 7 + J), or with `velocity` to MuJoCo's qvel (3n, 6 + J: world-frame root velocity,
        body-frame angular velocity, joints; the tangent that mj_integratePos steps along)."""
        m, d, lay = self.model, self.data, self.layout
        d.qpos[:] = qpos
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        rot = d.xmat[lay.bodies].reshape(-1, 3, 3)
        axes_world = np.einsum("nij,nj->ni", rot, lay.axes)
        points = d.xpos[lay.bodies] + axes_world
        current = np.where(lay.rotational[:, None], axes_world, points)
        values = (sqrt_weights[:, None] * (current - targets)).ravel()
        # MuJoCo's mj_jac for all terms at once from the motion subspaces cdof = (ang, lin) (nv, 6):
        # d(point)/dv = lin - [offset]x ang, d(R axis)/dv = -[axis]x ang
        offset = points - d.subtree_com[m.body_rootid[lay.bodies]]
        lever = np.where(lay.rotational[:, None], axes_world, offset)
        jac_vel = np.hstack([_skew_stack(lever), self._point_rows]) @ d.cdof.T  # (3n, nv), term-major rows
        jac_vel *= self._row_mask * np.repeat(sqrt_weights, 3)[:, None]
        if velocity:
            return values, jac_vel
        jac = np.empty((len(values), m.nq))
        jac[:, QPOS_ROOT_POS] = jac_vel[:, QVEL_ROOT_LINEAR]
        jac[:, QPOS_ROOT_QUAT] = jac_vel[:, QVEL_ROOT_ANGULAR_BODY] @ quat_velocity_map(qpos[QPOS_ROOT_QUAT])
        jac[:, self.spec.qpos_joints] = jac_vel[:, self.spec.qvel_joints]
        return values, jac

    def curvature(self, jac_vel: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """sum_i weights_i * d^2 x_i / dv^2 (nv, nv) for the residual rows x_i of the last `evaluate` (its
        velocity Jacobian (3n, nv), weights (3n,)); the second-order term of Newton's Hessian (weights = the
        residual values) or of a Lagrangian (weights = -multipliers). Uses d^2 x / dv_j dv_k = a_j x dx/dv_k
        where dof j moves dof k's body (a_j: j's angular motion axis), symmetrised within a body."""
        n = len(weights) // 3
        blocks = _skew_stack(weights.reshape(n, 3)).reshape(n, 3, 3).transpose(1, 0, 2).reshape(3, 3 * n)
        g = self.data.cdof[:, :3] @ (blocks @ jac_vel)  # [j, k] = a_j . sum_i dx_i/dv_k x w_i
        upper = g * self._ancestor
        return upper + upper.T + 0.5 * (g + g.T) * self._same_body


def quat_velocity_map(quat: np.ndarray) -> np.ndarray:
    """E (3, 4) of a unit quaternion wxyz: body-frame angular velocity = E @ d(quat)/dt, and
    d(quat)/dt = E.T @ angular velocity / 4."""
    w, v = quat[0], quat[1:]
    return 2.0 * np.column_stack([-v, w * np.eye(3) - _cross(v)])


def _cross(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _skew_stack(v: np.ndarray) -> np.ndarray:
    """(n, 3) -> (3n, 3): the rows of -[v_i]x stacked, so that (-[v_i]x) @ a is rows 3i..3i+2 of the product."""
    out = np.zeros((len(v), 3, 3))
    out[:, 0, 1], out[:, 0, 2] = v[:, 2], -v[:, 1]
    out[:, 1, 0], out[:, 1, 2] = -v[:, 2], v[:, 0]
    out[:, 2, 0], out[:, 2, 1] = v[:, 1], -v[:, 0]
    return out.reshape(-1, 3)
