"""The committed G1 motions of the eight actions: loadable, 50 fps, in sync with vpa_drake.actions, within
limits and above ground."""

import pytest

from vpa_drake.actions import catalogue, make_action
from vpa_drake.paths import models_dir
from vpa_drake.retarget import RobotMotion
from vpa_drake.retarget.evaluate import joint_limit_violations
from vpa_drake.retarget.feet import sole_heights


@pytest.mark.parametrize("action", catalogue().suite("eight"))
def test_committed_motion(action):
    motion = RobotMotion.load(models_dir() / "motions" / "eight" / f"{action}.npz")
    assert motion.fps == 50.0
    assert motion.num_frames == make_action(action, 0).resample(50.0).num_frames
    assert joint_limit_violations(motion.qpos) == 0
    assert sole_heights(motion.qpos).min() > -0.01
