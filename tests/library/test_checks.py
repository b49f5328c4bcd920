"""The library's plausibility checks fail a clip for the right reason: a G1 standing in its default pose passes,
and each alteration of it (a joint past its limit, a sole under the floor, feet off the ground, a joint too fast,
the root too fast or accelerating too hard, an arm in the trunk, an IK that failed) fails the named check alone."""

import numpy as np
import pytest

from vpa_drake import robot
from vpa_drake.library.checks import check_clip
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.sim.self_collision import SelfCollisionChecker

FPS, FRAMES = 50.0, 50  # 1 s
JOINTS = list(robot.SPEC.joint_names)


def standing() -> np.ndarray:
    """qpos (FRAMES, 30) of the default pose held still, feet on the floor."""
    return np.tile(robot.default_qpos(), (FRAMES, 1))


def beyond_a_joint_limit(qpos):
    j = JOINTS.index("left_elbow_joint")
    qpos[:, 7 + j] = robot.POSITION_UPPER[j] + 0.05  # held there: no speed added
    return qpos


def sunk(qpos):
    qpos[:, 2] -= 0.03
    return qpos


def floating(qpos):
    qpos[:, 2] += 0.10  # 1 s with both feet 10 cm up, twice the longest flight allowed
    return qpos


def joint_too_fast(qpos):
    j = JOINTS.index("left_shoulder_yaw_joint")
    qpos[:, 7 + j] += np.clip(0.8 * np.arange(-20, FRAMES - 20), 0.0, 2.4)  # 40 rad/s for 3 frames (limit 37)
    return qpos


def root_too_fast(qpos):
    qpos[:, 0] += 4.0 * np.arange(FRAMES) / FPS  # 4 m/s, steady: no acceleration
    return qpos


def root_accelerating(qpos):
    t = np.arange(FRAMES) / FPS
    qpos[:, 0] += 0.12 * np.sin(20.0 * t)  # at most 2.4 m/s, but 48 m/s^2 (over 40 averaged over 0.1 s)
    return qpos


def arm_in_trunk(qpos):
    qpos[:, 7 + JOINTS.index("left_shoulder_roll_joint")] = -1.0  # inside its limit (-1.59), inside the torso
    return qpos


@pytest.fixture(scope="module")
def checker() -> SelfCollisionChecker:
    return SelfCollisionChecker()


def checks_of(qpos, checker, failed_frames=0):
    motion = RobotMotion.from_qpos(qpos, FPS)
    return check_clip(motion, failed_frames=failed_frames, self_collision_m=checker.depth(motion.qpos))


def test_standing_still_passes_every_check(checker):
    checks = checks_of(standing(), checker)
    assert checks.ok and checks.reasons == () and checks.to_dict()["ok"]
    assert checks.joint_limit_violations == 0 and checks.max_root_speed_mps == 0 and checks.self_collision_s == 0


@pytest.mark.parametrize(
    "alter, figure, reason",
    [
        (beyond_a_joint_limit, "joint_limit_violations", "joints beyond their limits"),
        (sunk, "lowest_sole_mm", "a sole under the floor"),
        (floating, "max_floating_s", "both feet off the ground too long"),
        (joint_too_fast, "max_joint_speed_fraction", "a joint faster than its velocity limit"),
        (root_too_fast, "max_root_speed_mps", "the body faster than a jog"),
        (root_accelerating, "max_root_accel_mps2", "the body accelerates over 3 g"),
        (arm_in_trunk, "self_collision_s", "an arm through the body"),
    ],
)
def test_an_implausible_clip_fails_the_named_check_alone(alter, figure, reason, checker):
    checks = checks_of(alter(standing()), checker)
    assert not checks.ok
    assert len(checks.reasons) == 1 and checks.reasons[0].startswith(f"{reason} ({figure} "), checks.reasons


def test_a_clip_the_ik_failed_on_fails_even_if_it_looks_plausible(checker):
    checks = checks_of(standing(), checker, failed_frames=5)  # 90 % solved
    assert checks.reasons == ("the IK failed on many frames (solved_fraction 0.9)",)
    assert checks_of(standing(), checker, failed_frames=2).ok  # 96 %: enough
