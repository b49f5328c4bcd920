"""Bone proportions: measured, imposed on mocap (directions kept), used by the lifter's training, and the committed
MediaPipe table re-measured on the shared videos."""

from dataclasses import asdict, replace

import numpy as np
import pytest

from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX
from vpa_drake.pose.proportions import MEDIAPIPE_PROPORTIONS, conform, landmark_proportions, measure

from tests.pose.test_lifting import synthetic_clip


def bone_vectors(joints: np.ndarray) -> np.ndarray:
    return np.stack([joints[:, JOINT_INDEX[c]] - joints[:, JOINT_INDEX[p]] for p, c in HUMAN_BONES], axis=1)


def assert_conformed(before: np.ndarray, after: np.ndarray) -> None:
    """`after` has the MediaPipe proportions, `before`'s thigh length and every bone's direction."""
    for name, value in asdict(measure(after)).items():
        assert value == pytest.approx(getattr(MEDIAPIPE_PROPORTIONS, name), abs=2e-3), name
    thigh = [np.linalg.norm(j[:, JOINT_INDEX["left_leg"]] - j[:, JOINT_INDEX["left_up_leg"]], axis=-1).mean() for j in (before, after)]
    assert thigh[1] == pytest.approx(thigh[0], rel=0.03)
    units = [v / np.linalg.norm(v, axis=-1, keepdims=True) for v in (bone_vectors(before), bone_vectors(after))]
    np.testing.assert_allclose(units[1], units[0], atol=1e-5)
    np.testing.assert_allclose(after[:, JOINT_INDEX["hips"]], before[:, JOINT_INDEX["hips"]])


def test_measure_reads_a_hand_made_skeleton() -> None:
    clip = synthetic_clip(30)
    doubled = clip.copy()  # the forearms twice as long: only the forearm proportion changes
    for side in ("left", "right"):
        elbow, wrist = JOINT_INDEX[f"{side}_forearm"], JOINT_INDEX[f"{side}_hand"]
        doubled[:, wrist] = clip[:, elbow] + 2.0 * (clip[:, wrist] - clip[:, elbow])
    base, long = measure(clip), measure(doubled)
    assert long.forearm == pytest.approx(2.0 * base.forearm, rel=1e-4)
    assert asdict(replace(long, forearm=0.0)) == pytest.approx(asdict(replace(base, forearm=0.0)))


def test_conform_sets_proportions_and_keeps_directions() -> None:
    clip = synthetic_clip(40)
    assert abs(measure(clip).hip_width - MEDIAPIPE_PROPORTIONS.hip_width) > 0.05  # there is something to change
    assert_conformed(clip, conform(clip, MEDIAPIPE_PROPORTIONS))


def test_every_shared_mocap_clip_conforms(shared_data) -> None:
    from vpa_drake.pose.lifter_training import load_clips

    clips, used, _ = load_clips((shared_data / "mocap",), 30.0, 27)
    assert len(clips) >= 15
    for clip in clips:
        assert_conformed(clip, conform(clip, MEDIAPIPE_PROPORTIONS))


def test_lifter_training_clips_are_conformed(tmp_path) -> None:
    from vpa_drake.pose.lifter_training import PoseMixConfig, TrainLifterConfig, training_poses
    from vpa_drake.pose.motion import HUMAN_JOINTS, HumanMotion

    HumanMotion(synthetic_clip(90), 30.0, np.ones((90, len(HUMAN_JOINTS)))).save(tmp_path / "walk.npz")
    config = TrainLifterConfig(mocap_dirs=(tmp_path,), mix=PoseMixConfig(synthetic_fraction=0.0, action_fraction=0.0))
    raw, _, _, _ = training_poses(config, np.random.default_rng(0))
    poses, held, _, _ = training_poses(replace(config, proportions=MEDIAPIPE_PROPORTIONS), np.random.default_rng(0))
    for clip in (poses.clips[0], held["mocap"][0]):
        assert measure(clip).forearm == pytest.approx(MEDIAPIPE_PROPORTIONS.forearm, abs=2e-3)
    assert measure(raw.clips[0]).hip_width == pytest.approx(measure(synthetic_clip(90)).hip_width, abs=0.01)  # as captured


def test_mediapipe_table_is_what_the_shared_videos_measure(shared_data) -> None:
    videos = [shared_data / "video" / name for name in ("sports2d_walk_jump.mp4", "walk_side_whitebg.mp4")]
    measured = landmark_proportions(videos)
    for name, value in asdict(MEDIAPIPE_PROPORTIONS).items():
        assert getattr(measured, name) == pytest.approx(value, abs=0.005), name
