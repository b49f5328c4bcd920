"""IK retargeter on a short real clip: limits, ground, stance pins, failures reported; bad input refused."""

import numpy as np
import pytest

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.retarget import RobotMotion
from vpa_drake.retarget.evaluate import joint_limit_violations
from vpa_drake.retarget.feet import sole_heights
from vpa_drake.retarget.ik import IKConfig, IKRetargeter
from vpa_drake.retarget.targets import make_targets
from vpa_drake.robots import H1


@pytest.fixture(scope="module")
def solved(walk):
    short = HumanMotion(walk.joints[:12], walk.fps, walk.confidence[:12], "short walk")
    motion, report = IKRetargeter(IKConfig(fps=None)).retarget(short)
    return short, motion, report


def test_ik_respects_joint_limits_and_the_ground(solved):
    _, motion, report = solved
    assert report.failed_frames == ()
    assert joint_limit_violations(motion.qpos) == 0
    assert sole_heights(motion.qpos).min() > -0.01
    assert report.feet.lowest_m > -0.01


def test_ik_follows_the_scaled_targets_and_pins_stance_feet(solved):
    short, motion, report = solved
    targets = make_targets(short)
    err = np.linalg.norm(motion.keypoints - targets.keypoints, axis=-1)
    assert err.mean() < 0.03  # within 3 cm on average
    assert targets.stance.any()
    assert report.feet.slide_mm_per_frame_max < 1.0  # stance pins hold (50 fps)


def test_newton_solver_matches_snopt(solved):
    """The default solver and the SNOPT reference reach the same poses (the same problem, same frames)."""
    short, motion, report = solved
    assert IKConfig().solver == "newton"
    reference, snopt_report = IKRetargeter(IKConfig(fps=None, solver="snopt")).retarget(short)
    assert snopt_report.failed_frames == ()
    gap = np.linalg.norm(motion.keypoints - reference.keypoints, axis=-1)
    assert gap.mean() < 1e-3 and gap.max() < 5e-3  # within 1 mm on average
    assert report.feet.lowest_m >= snopt_report.feet.lowest_m - 1e-4


def test_an_unknown_solver_is_a_clear_error():
    with pytest.raises(InputError, match="unknown IK solver"):
        IKRetargeter(IKConfig(solver="ipopt"))


def test_ik_output_round_trips_through_npz(solved, tmp_path):
    _, motion, _ = solved
    motion.save(tmp_path / "ik.npz")
    loaded = RobotMotion.load(tmp_path / "ik.npz")
    assert all(np.array_equal(getattr(loaded, k), getattr(motion, k)) for k in ("qpos", "qvel", "keypoints"))
    assert loaded.source == motion.source and loaded.fps == motion.fps


def test_a_one_frame_motion_is_a_clear_error(walk):
    one = HumanMotion(walk.joints[:1], walk.fps, walk.confidence[:1], "one frame")
    with pytest.raises(InputError, match="at least 2 frames"):
        IKRetargeter().retarget(one)


def test_a_body_without_legs_is_a_clear_error(walk):
    flat = np.zeros_like(walk.joints)
    with pytest.raises(InputError, match="legs have no length"):
        make_targets(HumanMotion(flat, walk.fps, walk.confidence, "collapsed"))


def test_limits_table_is_the_robot_table():
    assert joint_limit_violations(robot.default_qpos()[None]) == 0


def test_h1_ik_respects_its_limits_and_the_ground_and_follows_its_targets(walk):
    short = HumanMotion(walk.joints[:12], walk.fps, walk.confidence[:12], "short walk")
    motion, report = IKRetargeter(IKConfig(fps=None), H1).retarget(short)
    assert motion.robot is H1 and motion.qpos.shape == (12, 26)
    assert report.failed_frames == ()
    assert joint_limit_violations(motion.qpos, spec=H1) == 0
    assert sole_heights(motion.qpos, H1).min() > -0.01
    err = np.linalg.norm(motion.keypoints - make_targets(short, spec=H1).keypoints, axis=-1)
    assert err.mean() < 0.04  # fewer joints than the G1 (no wrist, ankle roll or waist roll / pitch)
    assert report.feet.slide_mm_per_frame_max < 1.0


def test_a_cached_ground_truth_from_another_ik_version_is_solved_again(solved, tmp_path):
    """The retargeting network trains on cached IK solutions: one written by an older IK (or by hand) is not
    reused, one written by this IK is."""
    from dataclasses import replace

    from vpa_drake.retarget.dataset import ground_truth
    from vpa_drake.retarget.ik import IK_SOURCE, is_current_ik

    short, motion, _ = solved
    assert is_current_ik(motion) and motion.source.startswith(IK_SOURCE)
    stale = replace(motion, qpos=motion.qpos.copy(), source="ik retarget of an older solver")
    stale.qpos[:, 7:] = 0.0
    stale.save(tmp_path / "clip.npz")
    again = ground_truth("clip", short, tmp_path, motion.fps)
    assert is_current_ik(again) and np.allclose(again.qpos, motion.qpos, atol=1e-6)
    current = replace(stale, source=motion.source)  # this IK's stamp: kept as it is, not solved again
    current.save(tmp_path / "clip.npz")
    assert np.array_equal(ground_truth("clip", short, tmp_path, motion.fps).qpos, stale.qpos)


def test_the_h1_shoulder_yaw_stays_where_the_keypoints_leave_it_free(shared_data):
    """CMU 131_01: with a near-straight elbow the H1's hand and elbow keypoints do not fix its shoulder yaw, which
    swept 248 deg (0.54 rad in one frame) before the spec's posture weight drew it toward the default pose."""
    from vpa_drake.pose.bvh import read_bvh

    motion, report = IKRetargeter(IKConfig(), H1).retarget(read_bvh(shared_data / "mocap/bvh/131_01.bvh"))
    yaw = motion.qpos[:, H1.qpos_joints][:, [H1.joint_index[f"{s}_shoulder_yaw_joint"] for s in ("left", "right")]]
    assert not report.failed_frames
    assert np.degrees(np.ptp(yaw, axis=0)).max() < 90.0
    assert np.abs(np.diff(yaw, axis=0)).max() < 0.25
