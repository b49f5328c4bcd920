"""The 2D keypoint detector that the video pipeline runs: its interface, and BlazePose behind it.

A detector turns RGB frames into a `LandmarkTrack` in HUMAN_JOINTS order. Required: `pixels`, `visibility` and
`found` per frame. Optional: `world`, hip-centred metric 3D joints in the camera's axes (x right, y down, z
away); a detector without them fills `world` with NaN, and then only the "lifted" pose method applies ("blend"
and "mediapipe" use them, `methods.needs_world`). Everything after the track (gap filling, left/right
consistency, lifting, camera and ground) is the detector's neutral ground. To use another detector, implement
`KeypointDetector` (map its keypoints to HUMAN_JOINTS as `landmarks.LANDMARK_WEIGHTS` does for BlazePose's 33)
and return it from `video.make_detector`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import ClassVar, Protocol

import numpy as np

from vpa_drake.pose.landmarks import BlazePoseConfig, LandmarkTrack, detect_landmarks, track_from_detections


class KeypointDetector(Protocol):
    """What the video pipeline needs from a keypoint detector."""

    name: ClassVar[str]

    def track(self, frames: Iterable[np.ndarray], image_size: tuple[int, int], *, static_images: bool) -> LandmarkTrack:
        """The landmarks of every frame (RGB, H x W x 3 uint8; `image_size` = (width, height) of the originals,
        whatever size the frames were scaled to). `static_images`: the frames may be unrelated images, so detect
        in each afresh rather than tracking."""
        ...


@dataclass(frozen=True)
class BlazePose:
    """MediaPipe 0.10.14's bundled BlazePose (full), with its metric world landmarks."""

    config: BlazePoseConfig = field(default_factory=BlazePoseConfig)
    name: ClassVar[str] = "BlazePose"

    def track(self, frames: Iterable[np.ndarray], image_size: tuple[int, int], *, static_images: bool) -> LandmarkTrack:
        """See `KeypointDetector.track`."""
        detections = list(detect_landmarks(frames, static_images=static_images, config=self.config))
        return track_from_detections(detections, image_size)
