"""vpa_drake.analysis on constructed series with known answers, and on real Drake and MuJoCo run logs."""

import numpy as np
import pytest

from vpa_drake import analysis, robot
from vpa_drake.errors import InputError
from vpa_drake.evaluation import RunLog
from vpa_drake.paths import models_dir
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.rl.config import RewardScales

T = np.arange(200) * 0.01


def test_zmp_of_a_swaying_com_leads_it_by_the_cart_table_factor():
    omega, z = 2.0, 0.7
    com = np.stack([0.05 * np.sin(omega * T), np.zeros_like(T), np.full_like(T, z)], axis=1)
    zmp = analysis.zmp_xy(T, com)
    expected = 0.05 * np.sin(omega * T) * (1 + z * omega**2 / robot.GRAVITY)  # x'' = -omega^2 x
    assert np.allclose(zmp[2:-2, 0], expected[2:-2], atol=1e-5)
    still = analysis.zmp_xy(T, com * [0, 0, 1] + [0.1, 0.2, 0])
    assert np.allclose(still, [0.1, 0.2])  # a static CoM has its ZMP below it


def test_steps_and_air_time():
    times = np.arange(10) * 0.1
    contact = np.ones((10, 2), bool)
    contact[3:6, 0] = False  # left swings 0.3 s and lands; right stays down
    contact[8:, 1] = False  # right lifts at the end: an open swing, not a step
    assert analysis.runs(contact[:, 0]) == [(0, 3), (6, 10)]
    air = analysis.air_times(contact, times)
    assert np.allclose(air["left"], [0.3]) and len(air["right"]) == 0
    assert analysis.stance_phases(contact, times)["right"] == [(0.0, pytest.approx(0.8))]


def test_first_exceedance_resample_and_groups():
    assert analysis.first_exceedance(T, np.where(T > 0.5, 1.0, np.nan), 0.5) == pytest.approx(0.51)
    assert analysis.first_exceedance(T, np.zeros_like(T), 0.5) is None
    out = analysis.resample(np.array([0.0, 0.5, 2.0]), np.array([0.0, 1.0]), np.array([[0.0, 2.0], [1.0, 4.0]]))
    assert np.allclose(out[1], [0.5, 3.0]) and np.isnan(out[2]).all()
    errors = np.zeros((3, 14))
    errors[:, robot.KEYPOINT_NAMES.index("left_wrist")] = 0.1
    groups = analysis.group_errors(errors)
    assert groups["hand"] == pytest.approx([0.05] * 3) and groups["foot"].max() == 0.0


def test_polygon_margins_skip_padding_and_missing_polygons():
    square = np.full((2, 16, 2), np.nan)
    square[0, :4] = [[0, 0], [1, 0], [1, 1], [0, 1]]
    margins = analysis.polygon_margins(np.array([[0.5, 0.9], [0.5, 0.5]]), square)
    assert margins[0] == pytest.approx(0.1) and np.isnan(margins[1])


def test_reward_terms_on_a_log_that_tracks_perfectly():
    kp = np.tile(robot_rest_keypoints(), (5, 1, 1))
    force = np.full((5, 2), 150.0)
    force[:, 1] = 5.0  # the right foot carries under 5 % of body weight: not in contact
    log = RunLog(
        times=T[:5],
        keypoints=kp,
        reference_keypoints=kp,
        pelvis_z=kp[:, 0, 2],
        pelvis_quat_wxyz=np.tile([1.0, 0, 0, 0], (5, 1)),
        foot_force_n=force,
        support_margin_m=np.full(5, 0.05),
        foot_velocity=np.zeros((5, 2, 3)),
        wall_time_s=0.1,
        reference_stance=np.tile([True, False], (5, 1)),
    )
    scales = RewardScales()
    terms = analysis.logged_reward_terms(log, scales)
    assert np.allclose(terms["keypoint_tracking"], 1.0) and np.allclose(terms["upper_body_coherence"], 1.0)
    assert np.allclose(terms["feet_air_time"], 0.0) and np.allclose(terms["feet_slip"], 0.0)
    moving = RunLog(**{**log.__dict__, "foot_velocity": np.full((5, 2, 3), 0.5)})
    assert np.allclose(analysis.logged_reward_terms(moving, scales)["feet_slip"], 0.5)  # the loaded foot only
    shifted = RunLog(**{**log.__dict__, "keypoints": kp + [0.1, 0.0, 0.0]})  # 10 cm off: the kernel width decides
    narrow = analysis.logged_reward_terms(shifted, RewardScales(keypoint_sigma_m=0.10))["keypoint_tracking"]
    assert (
        np.allclose(narrow, np.exp(-1.0))
        and (analysis.logged_reward_terms(shifted, scales)["keypoint_tracking"] > narrow).all()
    )


def test_training_rewards_come_from_the_policy_or_else_the_committed_recipe(tmp_path):
    import json

    from vpa_drake.rl.config import EnvConfig, to_dict

    (tmp_path / "report.json").write_text(json.dumps({"actions": {}, "policy_training": {"samples": 1}}))
    scales, weights, source = analysis.training_rewards(tmp_path)
    assert scales.keypoint_sigma_m == 0.10 and weights.feet_slip == -10.0 and "teacher.yaml" in source
    env = to_dict(EnvConfig())
    env["reward_scales"]["keypoint_sigma_m"] = 0.2
    (tmp_path / "report.json").write_text(json.dumps({"actions": {}, "policy_training": {"env": env}}))
    scales, weights, source = analysis.training_rewards(tmp_path)
    assert scales.keypoint_sigma_m == 0.2 and weights == EnvConfig().reward_weights and "metadata" in source


def robot_rest_keypoints() -> np.ndarray:
    return RobotMotion.load(models_dir() / "motions/eight/pipe_carry.npz").keypoints[0]


def test_verify_outputs_names_a_folder_without_a_report(tmp_path):
    with pytest.raises(InputError, match="report.json"):
        analysis.verify_outputs(tmp_path)


@pytest.fixture(scope="module")
def zero_policy_logs(tmp_path_factory):
    """Real Drake and MuJoCo logs of the zero policy (falls within ~1 s) on one clip."""
    from sim.test_policy_system import ZeroPolicy, write_policy  # tests/ is on sys.path (rootdir import)

    from vpa_drake.sim.scenario import Scenario
    from vpa_drake.sim.verify import run_drake, run_mujoco

    policy = write_policy(tmp_path_factory.mktemp("policy") / "zero.onnx", module=ZeroPolicy())
    motion = RobotMotion.load(models_dir() / "motions/eight/flagger_signaling.npz")
    _, drake = run_drake(policy, motion, Scenario(record_meshcat=False), None)
    _, mujoco = run_mujoco(policy, motion)
    return {"drake": drake, "mujoco": mujoco}


@pytest.mark.parametrize("sim", ["drake", "mujoco"])
def test_logged_support_polygon_reproduces_the_logged_margin(zero_policy_logs, sim, tmp_path):
    log = zero_policy_logs[sim]
    if log is None:
        pytest.skip("the MuJoCo rollout returns no RunLog here")
    log.save(tmp_path / "log.npz")
    log = RunLog.load(tmp_path / "log.npz")
    margins = analysis.polygon_margins(log.cop_xy, log.support_polygon_xy)
    assert np.isfinite(margins).sum() > 10
    assert np.allclose(margins, log.support_margin_m, equal_nan=True, atol=1e-9)
    assert 0.6 < log.com[0, 2] < 0.8  # the standing robot's centre of mass


def test_old_logs_without_the_optional_arrays_load(zero_policy_logs, tmp_path):
    log = zero_policy_logs["drake"]
    np.savez(
        tmp_path / "old.npz",
        **{k: v for k, v in log.__dict__.items() if k not in ("com", "cop_xy", "support_polygon_xy")},
    )
    old = RunLog.load(tmp_path / "old.npz")
    assert old.com is None and old.support_polygon_xy is None and np.array_equal(old.times, log.times)
