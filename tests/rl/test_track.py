"""MuJoCo tracking runs: the run log records each control period's own contact forces."""

import numpy as np

from vpa_drake.paths import models_dir
from vpa_drake.retarget import RobotMotion
from vpa_drake.rl.export import load_policy
from vpa_drake.rl.track import rollout_policy


def test_each_sample_keeps_its_own_period_mean_foot_force():
    motion = RobotMotion.load(models_dir() / "motions/eight/pipe_carry.npz")
    short = RobotMotion.from_qpos(motion.qpos[:60], motion.fps, "first 1.2 s of pipe_carry")
    _, extra = rollout_policy(load_policy(models_dir() / "policy/student.onnx"), short)
    mean, instant = np.asarray(extra["log"].foot_force_mean_n), np.asarray(extra["log"].foot_force_n)
    assert len(np.unique(mean[:, 0])) > len(mean) // 2  # not one buffer recorded again and again
    # a period's mean force and the force at its end sample the same stepping: loaded and unloaded together
    assert np.corrcoef(mean[1:, 0], instant[1:, 0])[0, 1] > 0.5
