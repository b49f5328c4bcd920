"""The IK retargeter's default solver: Newton SQP on one frame's problem, each step a small QP (qp.py).

The problem (built by vpa_drake/retarget/ik.py): min 1/2 |r(q)|^2 + w |q - guess|^2 over the robot's qpos, r the
weighted tracking rows of a `Residuals`, subject to the joint limits and the foot rows (sole sphere heights, stance
sole centres' xy) within their bounds. SNOPT solves the same problem in ik.py (`IKConfig.solver`), as the reference.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np

from vpa_drake.retarget.qp import solve_qp
from vpa_drake.retarget.residuals import Residuals, quat_velocity_map
from vpa_drake.robots.spec import QPOS_ROOT_POS, QPOS_ROOT_QUAT, QVEL_ROOT_ANGULAR_BODY, QVEL_ROOT_LINEAR

if TYPE_CHECKING:
    from vpa_drake.retarget.ik import IKConfig


def solve_newton(
    residuals: Residuals,
    *,
    targets: np.ndarray,
    sqrt_weights: np.ndarray,
    rows: np.ndarray,
    tracking: int,
    temporal_weights: np.ndarray,
    guess: np.ndarray,
    start: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    config: IKConfig,
) -> tuple[np.ndarray, bool]:
    """The frame's solution (qpos) from `start` and whether it converged feasibly.

    SQP on 1/2 |r(q)|^2 + w |q - guess|^2 with the foot rows linearised as inequalities and the joint
    limits as bounds: each step is the exact solution of that QP in the tangent space, with the exact
    Hessian of the Lagrangian (the Gauss-Newton J'J plus the residuals' and active foot rows' curvature)
    where it is positive definite (near a solution: quadratic convergence), else for the first
    gauss_newton_iterations J'J (far from a solution, as from a cold start, Gauss-Newton's choice of
    minimum is SNOPT's), then Newton's shifted to definite (where Gauss-Newton crawls), and q moves along it
    (mj_integratePos keeps the quaternion unit). A step must lower the L1 merit (cost plus a penalty times
    the foot rows' violation), else it is retried with Levenberg-Marquardt damping. Converged when a
    lightly damped step is below step_tolerance with the foot rows held to feasibility_tolerance (m).

    Args:
        residuals: The residual of every term (tracking terms first, then the foot points).
        targets: (n, 3) this frame's per-term targets (the foot points' are 0).
        sqrt_weights: (n,) this frame's per-term square-root weights.
        rows: The residual rows used: the `tracking` tracking rows, then the foot rows.
        tracking: How many of `rows` are tracking rows (the rest: foot rows, bounded by `lower` and `upper`).
        temporal_weights: (7 + J,) w, per qpos coordinate.
        guess: The temporal cost's centre (qpos).
        start: Where the iteration starts (qpos; its quaternion is normalised, its joints clipped to the limits).
        lower: Lower bounds of the foot rows (-inf: none).
        upper: Upper bounds of the foot rows (inf: none).
        config: The IK settings (step_tolerance, max_iterations, gauss_newton_iterations, feasibility_tolerance).
    """
    c, spec = config, residuals.spec
    model, m, w = residuals.model, tracking, temporal_weights
    finite_lo, finite_hi = np.isfinite(lower), np.isfinite(upper)
    tangent = np.eye(len(start), model.nv, -1)  # d qpos / d qvel: identity but for the quaternion block
    tangent[QPOS_ROOT_POS, QVEL_ROOT_LINEAR] = np.eye(3)
    joints, joint_rates = spec.qpos_joints, spec.qvel_joints
    joint_normals = np.vstack([np.eye(model.nv)[joint_rates], -np.eye(model.nv)[joint_rates]])
    weights = np.zeros(3 * len(targets))  # per residual row: its value (tracking), -multiplier (feet)

    def evaluate(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
        values, jac = residuals.evaluate(q, targets, sqrt_weights, velocity=True)
        feet = values[rows[m:]]
        violation = np.maximum(lower - feet, 0.0).sum() + np.maximum(feet - upper, 0.0).sum()
        cost = 0.5 * values[:m] @ values[:m] + (q - guess) @ (w * (q - guess))
        return values, jac, feet, cost, violation

    q = start.copy()  # a unit quaternion within the limits (a constant-velocity start may leave them)
    q[QPOS_ROOT_QUAT] /= np.linalg.norm(q[QPOS_ROOT_QUAT])
    lo, hi = spec.position_lower, spec.position_upper
    q[joints] = np.clip(q[joints], lo, hi)
    values, jac, feet, cost, violation = evaluate(q)
    damping, penalty = 0.0, 0.0
    foot_multipliers = np.zeros(len(lower))
    for iteration in range(c.max_iterations):
        tangent[QPOS_ROOT_QUAT, QVEL_ROOT_ANGULAR_BODY] = quat_velocity_map(q[QPOS_ROOT_QUAT]).T / 4
        jr, jf = jac[:m], jac[rows[m:]]
        weights[:m], weights[rows[m:]] = values[:m], foot_multipliers
        hessian = jr.T @ jr + 2 * tangent.T @ (w[:, None] * tangent)  # Gauss-Newton: positive definite
        newton = hessian + residuals.curvature(jac, weights)
        if _positive_definite(newton):
            hessian = newton
        elif iteration >= c.gauss_newton_iterations:  # Gauss-Newton crawls here: Newton, shifted
            hessian = newton + (1e-6 - np.linalg.eigvalsh(newton)[0]) * np.eye(model.nv)
        gradient = jr.T @ values[:m] + 2 * tangent.T @ (w * (q - guess))
        normals = np.vstack([joint_normals, jf[finite_lo], -jf[finite_hi]])
        bounds = np.concatenate([lo - q[joints], q[joints] - hi, (lower - feet)[finite_lo], (feet - upper)[finite_hi]])
        solution = solve_qp(hessian + damping * np.diag(np.diag(hessian)), gradient, normals, bounds)
        if solution is None:
            return q, False
        step, multipliers = solution
        trial = q.copy()
        mujoco.mj_integratePos(model, trial, step, 1.0)
        trial[joints] = np.clip(trial[joints], lo, hi)
        trial_values, trial_jac, trial_feet, trial_cost, trial_violation = evaluate(trial)
        # L1 merit: a penalty above the multipliers makes the QP step a descent direction (Powell)
        penalty = max(penalty, 2.0 * multipliers.max(initial=0.0))
        better = trial_cost + penalty * trial_violation <= cost + penalty * violation
        converged = np.abs(step).max() < c.step_tolerance and damping <= 1.0
        if better or converged:
            q, values, jac, feet = trial, trial_values, trial_jac, trial_feet
            cost, violation = trial_cost, trial_violation
            # Lagrangian weights of the foot rows: -y on lower-bound rows, +y on upper-bound rows
            y = multipliers[len(joint_normals) :]
            foot_multipliers[:] = 0.0
            foot_multipliers[finite_lo] -= y[: finite_lo.sum()]
            foot_multipliers[finite_hi] += y[finite_lo.sum() :]
        if converged:
            return q, violation <= c.feasibility_tolerance
        damping = (damping / 10.0 if damping > 1e-6 else 0.0) if better else max(10.0 * damping, 1e-3)
    return q, False


def _positive_definite(matrix: np.ndarray) -> bool:
    """Whether a symmetric matrix is positive definite (has a Cholesky factor)."""
    try:
        np.linalg.cholesky(matrix)
        return True
    except np.linalg.LinAlgError:
        return False
