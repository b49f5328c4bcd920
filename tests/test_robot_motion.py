"""RobotMotion: npz round trip, validation, FK keypoints."""

import numpy as np
import pytest

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.retarget import RobotMotion


def walking_qpos(frames: int = 10) -> np.ndarray:
    qpos = np.tile(robot.default_qpos(), (frames, 1))
    qpos[:, 0] = np.linspace(0.0, 0.2, frames)
    return qpos


def test_npz_round_trip_is_exact(tmp_path):
    motion = RobotMotion.from_qpos(walking_qpos(), fps=50.0, source="test")
    motion.save(tmp_path / "m.npz")
    loaded = RobotMotion.load(tmp_path / "m.npz")
    for name in ("qpos", "qvel", "keypoints"):
        assert np.array_equal(getattr(loaded, name), getattr(motion, name))
    assert loaded.fps == 50.0 and loaded.source == "test"


def test_velocities_and_keypoints_follow_the_root():
    motion = RobotMotion.from_qpos(walking_qpos(), fps=50.0)
    assert np.allclose(motion.qvel[:, 0], 0.2 / 9 * 50.0)
    assert np.allclose(motion.keypoints[:, 0, 2], robot.DEFAULT_BASE_HEIGHT)  # pelvis keypoint = root


@pytest.mark.parametrize(
    "qpos, message",
    [
        (np.zeros((0, 30)), "no frames"),
        (np.zeros((4, 29)), "shape"),
        (np.full((4, 30), np.nan), "NaN"),
    ],
)
def test_bad_motion_is_a_clear_error(qpos, message):
    with pytest.raises(InputError, match=message):
        RobotMotion.from_qpos(qpos, fps=50.0)


def test_wrong_joint_names_are_refused(tmp_path):
    motion = RobotMotion.from_qpos(walking_qpos(), fps=50.0)
    motion.save(tmp_path / "m.npz")
    with np.load(tmp_path / "m.npz") as data:
        arrays = dict(data)
    arrays["joint_names"] = arrays["joint_names"][::-1]
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(InputError, match="joint_names"):
        RobotMotion.load(tmp_path / "bad.npz")


def test_a_motion_of_another_robot_is_refused_naming_it(tmp_path):
    from vpa_drake.robots import H1

    qpos = np.tile(H1.default_qpos(), (3, 1))
    RobotMotion.from_qpos(qpos, 50.0, robot=H1).save(tmp_path / "h1.npz")
    assert RobotMotion.load(tmp_path / "h1.npz", H1).robot is H1
    with pytest.raises(InputError, match="a motion of the h1_19dof, not the g1_23dof"):
        RobotMotion.load(tmp_path / "h1.npz")
    with pytest.raises(InputError, match="shape"):
        RobotMotion.from_qpos(qpos, 50.0)  # H1 configurations are not G1 ones
