"""Legs the camera does not see stand under the pelvis, marked unseen (not invented)."""

import cv2
import numpy as np
import pytest

from vpa_drake.actions import make_action
from vpa_drake.pose.motion import JOINT_INDEX
from vpa_drake.pose.unseen import LEG_JOINTS, legs_unseen, stand_unseen_legs


def test_an_unseen_stretch_gets_standing_legs_with_the_clips_bone_lengths():
    walk = make_action("pipe_carry", 0, real=False)
    joints, fps = walk.joints.astype(np.float64), walk.fps
    confidence = np.ones(joints.shape[:2])
    confidence[60:120, [JOINT_INDEX[n] for n in LEG_JOINTS]] = 0.05  # 2 s with the legs out of view
    out = stand_unseen_legs(joints, confidence, fps)
    assert legs_unseen(confidence, fps)[60:120].all() and not legs_unseen(confidence, fps)[:60].any()
    assert np.array_equal(out[:60], joints[:60])  # seen frames unchanged
    stance = out[60:120]
    for side in ("left", "right"):
        toe, ankle = stance[:, JOINT_INDEX[f"{side}_toe_base"]], stance[:, JOINT_INDEX[f"{side}_foot"]]
        assert np.abs(toe[:, 2]).max() < 1e-6  # on the floor
        assert np.ptp(ankle[:, :2], axis=0).max() < 1e-6  # and still: the pelvis is held over the feet
        seen_shank = np.median(
            np.linalg.norm(joints[:60, JOINT_INDEX[f"{side}_foot"]] - joints[:60, JOINT_INDEX[f"{side}_leg"]], axis=-1)
        )
        shank = np.linalg.norm(ankle - stance[:, JOINT_INDEX[f"{side}_leg"]], axis=-1)
        assert shank == pytest.approx(seen_shank, rel=0.05)


def test_a_video_cropped_to_the_upper_body_marks_its_legs_unseen(shared_data, tmp_path):
    from vpa_drake.pose.readers import read_motion

    source = cv2.VideoCapture(str(shared_data / "video/walk_side_whitebg.mp4"))
    fps, width, height = source.get(cv2.CAP_PROP_FPS), int(source.get(3)), int(source.get(4))
    cropped = tmp_path / "upper.mp4"
    writer = cv2.VideoWriter(str(cropped), cv2.VideoWriter_fourcc(*"mp4v"), fps, (width, int(0.55 * height)))
    for _ in range(72):  # 3 s
        ok, frame = source.read()
        assert ok
        writer.write(frame[: int(0.55 * height)])
    writer.release()
    motion = read_motion(cropped, progress=False)
    legs = [JOINT_INDEX[n] for n in LEG_JOINTS]
    assert np.median(motion.confidence[:, legs]) < 0.5  # not seen, and said so
    assert legs_unseen(motion.confidence, motion.fps).all()
    toes = motion.joints[:, [JOINT_INDEX["left_toe_base"], JOINT_INDEX["right_toe_base"]]]
    assert np.abs(toes[..., 2]).max() < 1e-4 and np.ptp(toes[..., :2], axis=0).max() < 1e-4  # standing still
