"""The keypoint detector interface: a detector with pixels only (no world landmarks) drives the video pipeline."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import cv2
import numpy as np
import pytest

from vpa_drake.actions.generate import make_action
from vpa_drake.errors import InputError
from vpa_drake.pose import video
from vpa_drake.pose.camera import PinholeCamera
from vpa_drake.pose.detector import BlazePose, KeypointDetector
from vpa_drake.pose.landmarks import LandmarkTrack
from vpa_drake.pose.motion import HUMAN_JOINTS, JOINT_INDEX


@dataclass
class ProjectingDetector:
    """Projects a known motion through a pinhole camera 4 m in front of it: pixels, no world landmarks."""

    joints: np.ndarray  # (T, 21, 3) world, z up
    name: ClassVar[str] = "projector"
    frames_seen: int = 0

    def track(self, frames: Iterable[np.ndarray], image_size: tuple[int, int], *, static_images: bool) -> LandmarkTrack:
        self.frames_seen = sum(1 for _ in frames)
        joints = self.joints[: self.frames_seen]
        camera_frame = np.stack([joints[..., 0], 1.0 - joints[..., 2], joints[..., 1] + 4.0], axis=-1)
        pixels = PinholeCamera.from_fov(*image_size, 60.0).project(camera_frame).astype(np.float32)
        count = len(pixels)
        return LandmarkTrack(
            pixels,
            np.full((count, len(HUMAN_JOINTS), 3), np.nan, np.float32),
            np.ones((count, len(HUMAN_JOINTS)), np.float32),
            np.ones(count, bool),
            image_size,
        )


def image_folder(folder: Path, count: int) -> Path:
    folder.mkdir()
    for k in range(count):
        cv2.imwrite(str(folder / f"{k:03d}.png"), np.full((480, 640, 3), 90, np.uint8))
    return folder


def test_a_detector_without_world_landmarks_gives_a_lifted_motion(tmp_path: Path, monkeypatch) -> None:
    person = make_action("flagger_signaling", real=False)
    detector = ProjectingDetector(person.joints)
    monkeypatch.setattr(video, "make_detector", lambda config: detector)
    motion = video.read_video(image_folder(tmp_path / "frames", 45), method="lifted", progress=False)
    assert detector.frames_seen == 45 and motion.num_frames == 45 and np.isfinite(motion.joints).all()
    height = motion.joints[:, JOINT_INDEX["head"], 2] - motion.joints[
        :, [JOINT_INDEX["left_foot"], JOINT_INDEX["right_foot"]], 2
    ].min(1)
    assert 1.2 < np.median(height) < 2.0  # a standing person, metric, ground at z = 0
    with pytest.raises(InputError, match="needs 3D world landmarks"):
        video.read_video(tmp_path / "frames", method="blend", progress=False)


def test_blazepose_is_a_keypoint_detector() -> None:
    detector: KeypointDetector = BlazePose()
    blank = [np.full((240, 320, 3), 90, np.uint8)] * 2
    track = detector.track(iter(blank), (640, 480), static_images=True)
    assert track.found.tolist() == [False, False] and track.pixels.shape == (2, len(HUMAN_JOINTS), 2)
    assert track.image_size == (640, 480) and np.isnan(track.world).all() and (track.visibility == 0).all()
