"""The IK's dense QP solver: the optimum of random strictly convex QPs (checked against SLSQP and the KKT
conditions), linearly dependent rows, infeasibility reported."""

import numpy as np
import pytest
from scipy.optimize import minimize

from vpa_drake.retarget.qp import solve_qp


def _problem(rng, n=12, m=30):
    a = rng.normal(size=(2 * n, n))
    hessian, gradient = a.T @ a + 0.1 * np.eye(n), rng.normal(size=n) * 5
    normals, feasible = rng.normal(size=(m, n)), rng.normal(size=n)
    bounds = normals @ feasible - np.abs(rng.normal(size=m))
    normals[-1], bounds[-1] = normals[0] + normals[1] - normals[2], bounds[0] + bounds[1] - bounds[2]  # dependent
    return hessian, gradient, normals, bounds, feasible


@pytest.mark.parametrize("seed", range(5))
def test_qp_optimum_matches_slsqp_and_kkt(seed):
    hessian, gradient, normals, bounds, feasible = _problem(np.random.default_rng(seed))
    x, y = solve_qp(hessian, gradient, normals, bounds)
    objective = lambda v: 0.5 * v @ hessian @ v + gradient @ v  # noqa: E731
    rows = {"type": "ineq", "fun": lambda v: normals @ v - bounds, "jac": lambda v: normals}
    reference = minimize(
        objective,
        feasible,
        jac=lambda v: hessian @ v + gradient,
        method="SLSQP",
        constraints=[rows],
        options={"ftol": 1e-14, "maxiter": 1000},
    )
    slack = normals @ x - bounds
    assert slack.min() > -1e-9 and (y >= 0).all() and (y > 0).any()
    assert np.abs(hessian @ x + gradient - normals.T @ y).max() < 1e-8  # stationarity
    assert np.abs(y * slack).max() < 1e-8  # complementarity
    assert objective(x) <= objective(reference.x) + 1e-7


def test_unconstrained_minimum_when_no_row_binds():
    hessian, gradient = np.diag([1.0, 2.0]), np.array([-1.0, -2.0])
    x, y = solve_qp(hessian, gradient, np.array([[1.0, 0.0]]), np.array([-5.0]))
    assert np.allclose(x, [1.0, 1.0]) and not y.any()


def test_no_rows_is_the_unconstrained_minimum():
    x, y = solve_qp(2.0 * np.eye(3), np.array([2.0, -4.0, 0.0]), np.zeros((0, 3)), np.zeros(0))
    assert np.allclose(x, [-1.0, 2.0, 0.0]) and y.shape == (0,)


def test_infeasible_rows_are_reported():
    rows = np.array([[1.0, 0.0], [-1.0, 0.0]])  # x0 >= 1 and x0 <= -1
    assert solve_qp(np.eye(2), np.zeros(2), rows, np.array([1.0, 1.0])) is None
