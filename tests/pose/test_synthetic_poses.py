"""Procedurally composed poses: forward kinematics geometry, bone lengths, windows, use in training batches."""

from __future__ import annotations

import numpy as np

from tests.pose.test_lifting import synthetic_clip
from vpa_drake.pose.lifter_clips import TrainingPoses
from vpa_drake.pose.lifter_views import KeypointNoiseConfig, VirtualCameraConfig, sample_batch
from vpa_drake.pose.motion import HUMAN_JOINTS, JOINT_INDEX
from vpa_drake.pose.synthetic_poses import BODY_POSES, LIMB_LENGTHS, SIDES, compose, make_donors, synthetic_windows


def _donors():
    return make_donors([synthetic_clip(40)], 10, np.random.default_rng(0))


def _angles(count: int, **degrees: float) -> dict[str, np.ndarray]:
    """All angles zero (standing straight, arms hanging) except the given 'group.key' ones."""
    keys = ["trunk.pitch", "trunk.side", "trunk.twist"] + [
        f"{side}_{limb}.{k}"
        for side, _ in SIDES
        for limb, names in (
            ("leg", ("hip", "abduct", "rot", "knee", "ankle")),
            ("arm", ("elev", "azim", "rot", "elbow")),
        )
        for k in names
    ]
    return {k: np.full(count, np.radians(degrees.get(k.replace(".", "__"), 0.0))) for k in keys}


def test_donors_are_upright_canonical_torsos() -> None:
    donors = _donors()
    assert donors.torsos.shape == (10, len(HUMAN_JOINTS), 3) and donors.limbs.shape == (10, len(LIMB_LENGTHS))
    np.testing.assert_allclose(donors.torsos[:, JOINT_INDEX["hips"]], 0.0, atol=1e-9)
    left_hip = donors.torsos[:, JOINT_INDEX["left_up_leg"]]
    assert np.all(left_hip[:, 1] > 0.05) and np.all(np.abs(left_hip[:, 0]) < 1e-6)  # y is the body's left
    np.testing.assert_allclose(donors.limbs[0, :2], [0.42, 0.42], atol=0.01)  # the clip's thigh and shank


def test_sitting_pose_geometry() -> None:
    donors = _donors()
    sit = _angles(
        1,
        left_leg__hip=90,
        left_leg__knee=90,
        right_leg__hip=90,
        right_leg__knee=90,
        left_arm__elev=90,
        left_arm__azim=90,
    )
    pose = compose(donors.torsos[:1], donors.limbs[:1], sit)[0]
    hip, knee, ankle = (pose[JOINT_INDEX[f"left_{j}"]] for j in ("up_leg", "leg", "foot"))
    thigh, shank = donors.limbs[0, :2]
    np.testing.assert_allclose(knee - hip, [thigh, 0, 0], atol=1e-9)  # thigh straight forward
    np.testing.assert_allclose(ankle - knee, [0, 0, -shank], atol=1e-9)  # shin straight down
    arm = pose[JOINT_INDEX["left_forearm"]] - pose[JOINT_INDEX["left_arm"]]
    np.testing.assert_allclose(arm / np.linalg.norm(arm), [1, 0, 0], atol=1e-9)  # arm reaching forward
    bent = compose(donors.torsos[:1], donors.limbs[:1], _angles(1, trunk__pitch=90))[0]
    neck = bent[JOINT_INDEX["neck"]] - bent[JOINT_INDEX["hips"]]
    assert neck[0] > 0.3 and abs(neck[2]) < 0.05  # bent forward at the hips: the neck is in front


def test_windows_keep_bone_lengths_and_hold_still_poses() -> None:
    donors = _donors()
    rng = np.random.default_rng(3)
    moving = synthetic_windows(donors, 64, 9, 1.0, rng)
    assert moving.shape == (64, 9, len(HUMAN_JOINTS), 3) and np.isfinite(moving).all()
    for parent, child in LIMB_LENGTHS:
        length = np.linalg.norm(
            moving[:, :, JOINT_INDEX[f"left_{child}"]] - moving[:, :, JOINT_INDEX[f"left_{parent}"]], axis=-1
        )
        assert length.std(axis=1).max() < 1e-9
    assert np.abs(np.diff(moving, axis=1)).max() > 0.01
    still = synthetic_windows(donors, 16, 9, 0.0, rng)
    np.testing.assert_allclose(np.diff(still, axis=1), 0.0, atol=1e-12)
    knees = moving[:, 0, JOINT_INDEX["left_leg"], 2] - moving[:, 0, JOINT_INDEX["left_up_leg"], 2]
    assert (knees > -0.15).mean() > 0.2  # many thighs far from hanging: sitting, squatting, kneeling poses


def test_batches_mix_in_composed_poses() -> None:
    assert abs(sum(b.weight for b in BODY_POSES.values()) - 1.0) < 1e-9
    rng = np.random.default_rng(0)
    poses = TrainingPoses([synthetic_clip()], np.ones(1), _donors(), synthetic_fraction=1.0)
    inputs, targets = sample_batch(poses, 32, 27, VirtualCameraConfig(), KeypointNoiseConfig(), rng)
    assert inputs.shape == (32, 27, 14, 2) and np.isfinite(inputs).all()
    np.testing.assert_allclose(targets[:, JOINT_INDEX["hips"]], 0.0, atol=1e-6)
