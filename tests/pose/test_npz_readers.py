"""HumanMotion resampling; npz readers: HumanMotion files, named joint arrays (OMOMO, climb), bad arrays; the input
kind from the extension."""

import numpy as np
import pytest

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HUMAN_JOINTS, HumanMotion
from vpa_drake.pose.readers import read_motion

from .test_bvh import assert_mocap_quality, write_tiny_bvh

CLIMB = ("mocap_climb_seq_0_f900-3700.npz", "mocap_climb_seq_1_f0-2422.npz", "mocap_climb_seq_2_f100-3110.npz")


def test_omomo_converts(shared_data):
    motion = read_motion(shared_data / "mocap" / "omomo" / "sub3_largebox_003.npz")
    assert "skeleton=smpl_omomo" in motion.source and motion.fps == 30.0 and motion.num_frames == 196
    assert_mocap_quality(motion)
    # The subject is 1.94 m tall: the head joint (skull base) sits well above 1.6 m when upright.
    assert np.percentile(motion.joint("head")[:, 2], 90) > 1.6


@pytest.mark.parametrize("name", CLIMB)
def test_climb_converts(shared_data, name):
    """Climbing onto boxes: the feet are often on a box, so "on the ground" holds on fewer frames."""
    path = shared_data / "mocap" / "climb" / name
    motion = read_motion(path)
    assert "skeleton=motive" in motion.source and motion.fps == 120.0
    assert_mocap_quality(motion, min_ground_fraction=0.15)
    assert read_motion(path, fps=30.0).fps == 30.0


def _named(tmp_path, positions, names, **extra):
    path = tmp_path / "named.npz"
    np.savez(path, joint_positions=positions, joint_names=np.array(names), **extra)
    return path


def test_named_human_joints_round_trip(tmp_path):
    """A named array of the 21 human joints (in cm, shuffled order) maps back exactly."""
    reference = read_motion(write_tiny_bvh(tmp_path / "tiny.bvh"))
    order = np.random.default_rng(0).permutation(len(HUMAN_JOINTS))
    path = _named(tmp_path, reference.joints[:, order] * 100.0, [HUMAN_JOINTS[i] for i in order])
    motion = read_motion(path, units="cm", fps=30.0)
    assert "skeleton=human" in motion.source
    np.testing.assert_allclose(motion.joints, reference.joints, atol=1e-5)


def bent_over_clip() -> np.ndarray:
    """(25, 21, 3) z-up: 20 frames bent down to the floor (trunk 130 deg forward about the hips, head below
    hip height and further forward than it is above the feet) and 5 upright frames."""
    from .test_lifting import STANDING

    upright = np.array([STANDING[n] for n in HUMAN_JOINTS], dtype=float)
    hips = upright[HUMAN_JOINTS.index("hips")]
    upper = [
        i
        for i, n in enumerate(HUMAN_JOINTS)
        if not n.endswith(("up_leg", "_leg", "_foot", "_toe_base")) and n != "hips"
    ]
    c, s = np.cos(np.radians(130.0)), np.sin(np.radians(130.0))
    bent = upright.copy()
    bent[upper] = hips + (upright[upper] - hips) @ np.array([[1, 0, 0], [0, c, s], [0, -s, c]])
    return np.stack([bent] * 20 + [upright] * 5)


def test_up_axis_of_a_body_bent_to_the_floor(tmp_path):
    """Most frames bent down (feet-to-head nearer horizontal than vertical): the thighs still say which way is up,
    for a z-up and a y-up source alike."""
    z_up = bent_over_clip()
    head, feet = z_up[:, HUMAN_JOINTS.index("head")], z_up[:, HUMAN_JOINTS.index("left_foot")]
    assert np.all(np.abs(head - feet)[:20, 1] > np.abs(head - feet)[:20, 2])  # the old feet-to-head test: -y
    y_up = z_up[..., [0, 2, 1]] * np.array([1.0, 1.0, -1.0])  # source y = world z
    for source, axis in ((z_up, "up=z"), (y_up, "up=y")):
        motion = read_motion(_named(tmp_path, source, list(HUMAN_JOINTS)), fps=30.0)
        assert axis in motion.source
        np.testing.assert_allclose(
            motion.joints[-1, :, 2] - motion.joints[-1, :, 2].min(), z_up[-1, :, 2] - z_up[-1, :, 2].min(), atol=1e-6
        )


def test_humanmotion_npz_loads(tmp_path):
    reference = read_motion(write_tiny_bvh(tmp_path / "tiny.bvh"))
    reference.save(tmp_path / "motion.npz")
    loaded = read_motion(tmp_path / "motion.npz")
    np.testing.assert_array_equal(loaded.joints, reference.joints)
    assert loaded.source == reference.source


def test_resample_is_linear_in_joints_and_confidence():
    t = np.arange(11) / 100.0  # 0.1 s at 100 fps
    joints = np.ones((11, len(HUMAN_JOINTS), 3), np.float32) * (1.0 + t)[:, None, None]
    motion = HumanMotion(joints, 100.0, np.tile(np.linspace(0, 1, 11)[:, None], (1, len(HUMAN_JOINTS))), "ramp")
    half = motion.resample(50.0)
    assert half.fps == 50.0 and half.num_frames == 6 and half.source == "ramp"
    np.testing.assert_allclose(half.joints[:, 0, 0], 1.0 + np.arange(6) / 50.0, atol=1e-6)
    np.testing.assert_allclose(half.confidence[:, 0], np.linspace(0, 1, 6), atol=1e-6)
    assert motion.resample(100.0) is motion
    assert (
        motion.resample(99.9999).num_frames == 10
    )  # a nearly equal rate is resampled (the lifter's recipe relies on it)
    held = motion.at_times(np.array([-1.0, 0.05, 1.0]), 30.0, "cropped")
    np.testing.assert_allclose(held.joints[:, 3, 2], [1.0, 1.05, 1.1], atol=1e-6)
    assert held.source == "cropped"


def test_bad_named_arrays(tmp_path):
    joints = np.zeros((5, len(HUMAN_JOINTS), 3))
    with pytest.raises(InputError, match="wrong joint count: joint_positions has 21 joints but joint_names has 20"):
        read_motion(_named(tmp_path, joints, HUMAN_JOINTS[:20]))
    nan = joints.copy()
    nan[3, 7] = np.nan
    with pytest.raises(InputError, match="frame 3, joint 'left_forearm'"):
        read_motion(_named(tmp_path, nan, HUMAN_JOINTS))
    with pytest.raises(InputError, match="shape \\(T, N, 3\\)"):
        read_motion(_named(tmp_path, joints[..., :2], HUMAN_JOINTS))
    with pytest.raises(InputError, match="skeleton not recognised"):
        read_motion(_named(tmp_path, joints, [f"j{i}" for i in range(21)]))
    np.savez(tmp_path / "other.npz", foo=np.zeros(3))
    with pytest.raises(InputError, match="expected joint positions"):
        read_motion(tmp_path / "other.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(InputError, match="cannot read"):
        read_motion(tmp_path / "junk.npz")


def test_bad_humanmotion_npz(tmp_path):
    good = read_motion(write_tiny_bvh(tmp_path / "tiny.bvh"))
    path = tmp_path / "bad.npz"
    np.savez(
        path,
        joints=good.joints[:, :20],
        joint_names=np.array(HUMAN_JOINTS),
        fps=np.array(30.0),
        confidence=good.confidence,
    )
    with pytest.raises(InputError, match="joints must have shape"):
        read_motion(path)


def test_input_kind_from_the_extension(tmp_path):
    from vpa_drake.pose.readers import IMAGE_SUFFIXES, VIDEO_SUFFIXES, motion_kind

    for suffix in VIDEO_SUFFIXES + IMAGE_SUFFIXES:  # every suffix the video pipeline takes, .webp included
        assert motion_kind(f"clip{suffix.upper()}") == "video"
    assert motion_kind("walk.bvh") == "bvh" and motion_kind("walk.BVH", kind="npz") == "npz"
    assert motion_kind(tmp_path) == "video"  # a folder is an image folder
    with pytest.raises(InputError, match="cannot tell the input type from '.xyz'"):
        motion_kind("clip.xyz")
    with pytest.raises(InputError, match="unknown input kind 'gif'"):
        motion_kind("clip.gif", kind="gif")
