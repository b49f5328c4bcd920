"""A small dense strictly convex QP solver: min 1/2 x'Hx + g'x subject to C x >= b (H positive definite).

Why: the IK's Gauss-Newton steps are QPs of ~30 variables and ~60 inequality rows, of which a handful are
active. A general solver's per-call setup costs more than the whole solve; the Goldfarb-Idnani dual
active-set method needs no feasible start (it begins at the unconstrained minimum and adds violated rows one
at a time, dropping rows whose multipliers would turn negative), so a few numpy calls solve one exactly.
The small active-set systems are re-solved from scratch each step (no factor updates): simpler, and at
these sizes as fast.
"""

from __future__ import annotations

import numpy as np


def solve_qp(
    hessian: np.ndarray,
    gradient: np.ndarray,
    normals: np.ndarray,
    bounds: np.ndarray,
    tolerance: float = 1e-10,
    max_steps: int = 200,
) -> tuple[np.ndarray, np.ndarray] | None:
    """(x (n,), multipliers (m,)) of min 1/2 x'Hx + g'x s.t. normals @ x >= bounds (Hx + g = normals' y,
    y >= 0, zero on inactive rows), or None if infeasible (or the step limit is reached). hessian (n, n)
    positive definite, normals (m, n), bounds (m,); rows may be linearly dependent (a dependent row only
    enters if its violation cannot be removed otherwise)."""
    h_inv = np.linalg.inv(hessian)
    x = -h_inv @ gradient
    active: list[int] = []
    duals = np.zeros(0)
    for _ in range(max_steps):
        slack = normals @ x - bounds
        p = int(np.argmin(slack)) if len(slack) else -1
        if p < 0 or slack[p] >= -tolerance:
            multipliers = np.zeros(len(bounds))
            multipliers[active] = duals
            return x, multipliers
        n_p, dual_p = normals[p], 0.0
        while True:  # move x (and the duals) until row p is active, dropping rows whose dual reaches 0
            if active:
                n_a = normals[active].T
                hn = h_inv @ n_a
                try:
                    r = np.linalg.solve(n_a.T @ hn, hn.T @ n_p)  # the active duals' rate of change
                except np.linalg.LinAlgError:
                    return None  # the active rows became dependent: no step from here (the caller retries)
                z = h_inv @ n_p - hn @ r  # the primal direction, keeping the active rows' values
            else:
                r, z = np.zeros(0), h_inv @ n_p
            positive = r > tolerance
            ratio = np.where(positive, duals / np.where(positive, r, 1.0), np.inf)
            k = int(np.argmin(ratio)) if len(ratio) else -1
            partial = ratio[k] if k >= 0 else np.inf
            curvature = z @ n_p
            full = -(n_p @ x - bounds[p]) / curvature if curvature > tolerance * (n_p @ n_p) else np.inf
            step = min(partial, full)
            if not np.isfinite(step):
                return None  # row p cannot be met with the active rows held: infeasible
            if np.isfinite(full):
                x = x + step * z
            duals, dual_p = duals - step * r, dual_p + step
            if full <= partial:
                active.append(p)
                duals = np.append(duals, dual_p)
                break
            del active[k]
            duals = np.delete(duals, k)
    return None
