"""Arm clearance: a reference's arm driven into the trunk comes out by the least shoulder roll; a clear one is kept."""

import numpy as np
import pytest

from vpa_drake import robot
from vpa_drake.paths import models_dir
from vpa_drake.retarget.clearance import ARM_CLEARANCE, keep_arms_clear
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.sim.self_collision import checker

ROLL = {side: robot.QPOS_JOINTS.start + robot.JOINT_INDEX[f"{side}_shoulder_roll_joint"] for side in ("left", "right")}


def hugging() -> RobotMotion:
    """The default pose, its left arm held beside the body (roll 0.2) for 0.6 s, swung into the trunk (roll -0.6) and
    back over 0.8 s, then held again."""
    roll = np.concatenate([np.zeros(30), np.sin(np.linspace(0.0, np.pi, 40)), np.zeros(30)])
    qpos = np.tile(robot.default_qpos(), (len(roll), 1))
    qpos[:, ROLL["left"]] = 0.2 - 0.8 * roll
    return RobotMotion.from_qpos(qpos, 50.0, "hugging")


def test_an_arm_in_the_trunk_is_abducted_just_clear_of_it():
    motion = hugging()
    before = checker().clearance(motion.qpos, 0.1)
    assert before[:, 0].min() < -0.01  # deep in the torso at the middle frame
    cleared = keep_arms_clear(motion)
    after = checker().clearance(cleared.qpos, 0.1)
    assert after.min() >= ARM_CLEARANCE.clearance_m - 1e-3
    changed = np.flatnonzero(np.abs(cleared.qpos - motion.qpos).max(axis=0) > 1e-12)
    assert changed.tolist() == [ROLL["left"]]  # the left shoulder roll alone, and outward
    added = cleared.qpos[:, ROLL["left"]] - motion.qpos[:, ROLL["left"]]
    assert (added >= 0).all() and added.max() > 0.3
    # least: well clear frames keep their pose, and the added roll is no more than the smoothing needs
    width = 2 * round(ARM_CLEARANCE.smoothing_s * motion.fps)  # the running maximum's, then the average's
    far = np.convolve(before[:, 0] >= ARM_CLEARANCE.clearance_m, np.ones(2 * width + 1), "same") == 2 * width + 1
    assert far.any() and np.allclose(added[far], 0.0)
    assert np.abs(np.diff(added)).max() < 0.1  # spread over time: no jump between frames
    np.testing.assert_allclose(cleared.keypoints[:, 0], motion.keypoints[:, 0])  # the pelvis stays


def test_a_clear_reference_is_returned_as_it_is():
    motion = RobotMotion.load(models_dir() / "motions/eight/pipe_carry.npz")
    assert keep_arms_clear(motion) is motion


@pytest.mark.parametrize("folder", ["eight", "eight_net"])
def test_the_committed_references_keep_their_arms_out_of_the_trunk(folder):
    motion = RobotMotion.load(models_dir() / f"motions/{folder}/over_shoulder_carry.npz")
    assert checker().clearance(motion.qpos, 0.1).min() >= ARM_CLEARANCE.clearance_m - 1e-3
