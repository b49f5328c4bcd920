"""The IK's vectorised residual Jacobian matches finite differences (positions, offset points, directions)."""

import numpy as np

from vpa_drake import robot
from vpa_drake.retarget.residuals import Residuals, TermLayout, body_id


def random_problem(seed: int, names: list[str]):
    """Residuals over four point and four direction terms on `names`, random targets and weights, and a
    random configuration near the default pose."""
    rng = np.random.default_rng(seed)
    layout = TermLayout(
        np.array([body_id(n) for n in names * 2]),
        np.vstack([rng.normal(size=(4, 3)) * 0.1, np.eye(3), [[0.0, 0.6, 0.8]]]),
        np.array([False] * 4 + [True] * 4),
    )
    targets, weights = rng.normal(size=(8, 3)), rng.uniform(0.5, 2.0, 8)
    qpos = robot.default_qpos()
    qpos[robot.QPOS_ROOT_QUAT] = rng.normal(size=4)
    qpos[robot.QPOS_ROOT_QUAT] /= np.linalg.norm(qpos[robot.QPOS_ROOT_QUAT])
    qpos[robot.QPOS_JOINTS] += rng.uniform(-0.3, 0.3, len(robot.JOINT_NAMES))
    return Residuals(layout), targets, weights, qpos


def test_residual_jacobian_matches_finite_differences():
    res, targets, weights, qpos = random_problem(
        0, ["pelvis", "left_ankle_roll_link", "right_elbow_link", "torso_link"]
    )
    values, jac = res.evaluate(qpos, targets, weights)
    eps = 1e-6
    numeric = np.empty_like(jac)
    for j in range(len(qpos)):
        step = np.zeros(len(qpos))
        step[j] = eps
        numeric[:, j] = (
            res.evaluate(qpos + step, targets, weights)[0] - res.evaluate(qpos - step, targets, weights)[0]
        ) / (2 * eps)
    assert values.shape == (24,) and np.abs(values).max() > 0.1
    assert np.abs(jac - numeric).max() < 1e-5
    assert not jac[~res.pattern()].any()  # rows depend only on the root and their body's chain


def test_targets_of_a_very_short_clip():
    """Five frames at 120 fps (shorter than the stance smoothing window) still give stance targets."""
    from vpa_drake.actions import make_action
    from vpa_drake.pose.motion import HumanMotion
    from vpa_drake.retarget.targets import make_targets

    motion = make_action("pipe_carry", real=False)
    short = HumanMotion(motion.joints[:5], 120.0, motion.confidence[:5], "short")
    assert make_targets(short).stance.shape == (5, 2)


def test_curvature_gives_newtons_hessian():
    """J'J + curvature(J, r) is the Hessian of 1/2 |r|^2 along mj_integratePos steps (finite differences)."""
    import mujoco

    res, targets, weights, qpos = random_problem(
        1, ["pelvis", "left_ankle_roll_link", "right_wrist_roll_link", "torso_link"]
    )

    def gradient(q):
        values, jac = res.evaluate(q, targets, weights, velocity=True)
        return jac.T @ values

    values, jac = res.evaluate(qpos, targets, weights, velocity=True)
    curvature = res.curvature(jac, values)
    hessian = jac.T @ jac + curvature
    eps, nv = 1e-6, res.model.nv
    numeric = np.empty((nv, nv))
    for k in range(nv):
        ends = []
        for sign in (1.0, -1.0):
            q = qpos.copy()
            mujoco.mj_integratePos(res.model, q, sign * eps * np.eye(nv)[k], 1.0)
            ends.append(gradient(q))
        numeric[:, k] = (ends[0] - ends[1]) / (2 * eps)
    numeric = 0.5 * (numeric + numeric.T)  # the symmetric part: the Hessian on the tangent space
    assert np.abs(curvature).max() > 0.1  # the second-order term matters here
    assert np.abs(hessian - numeric).max() < 1e-6
