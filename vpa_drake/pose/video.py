"""RGB video, image folders and single images -> HumanMotion, and an overlay preview to check by eye.

Pipeline: BlazePose 2D + world landmarks per frame (`landmarks.py`; its left/right mislabels undone) -> short
gaps interpolated, frames with no person get confidence 0 (`filtering.py`) -> hip-relative 3D by one of
`methods.py`'s methods ("blend" of the lifting network and MediaPipe's world landmarks, the default; "lifted";
"mediapipe", the baseline) -> root translation from the 2D joints and a pinhole camera of `fov_deg`
(`camera.py`) -> One-Euro smoothing -> world frame from the feet: z up, ground at z = 0 -> stance feet planted
(`contacts.py`: the body follows its feet on the ground, so the root path and the stride agree). A track that comes
back from a gap on another person (`motion.track_breaks`) is cut there, each stretch a person on their own ground.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.pose.camera import FOOT_JOINTS, GroundConfig, PinholeCamera, camera_to_world, solve_root_translation
from vpa_drake.pose.contacts import FootPlantConfig, plant_feet
from vpa_drake.pose.detector import BlazePose, KeypointDetector
from vpa_drake.pose.filtering import OneEuroConfig, fill_gaps, one_euro
from vpa_drake.pose.landmarks import BlazePoseConfig, LandmarkTrack, consistent_sides
from vpa_drake.pose.lifting import Lifter, load_lifter
from vpa_drake.pose.methods import METHODS, hip_relative_joints, needs_lifter, needs_world
from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX, MAX_PERSON_GAP_S, HumanMotion, track_breaks
from vpa_drake.pose.readers import IMAGE_SUFFIXES, VIDEO_SUFFIXES
from vpa_drake.pose.unseen import stand_unseen_legs
from vpa_drake.validation import check_fps, check_frame_size, check_frames, check_image_size, check_input_file

# Joints that place the body in the camera (root translation): the near-rigid torso and the legs; the
# elbows and wrists are left out, their 3D is the least sure and would make the depth breathe.
ROOT_JOINTS: tuple[str, ...] = (
    "left_arm", "right_arm", "left_up_leg", "right_up_leg", "left_leg", "right_leg",
    "left_foot", "right_foot", "left_toe_base", "right_toe_base",
)  # fmt: skip


@dataclass(frozen=True)
class VideoPoseConfig:
    """Settings of video -> HumanMotion.

    Attributes:
        max_gap_s: Gaps without a person up to this long are interpolated; longer ones hold the
            nearest pose. Both get confidence 0.
        inference_max_side: Frames are downscaled to this longer side before BlazePose (it works at
            256 x 256 internally, so this only saves time).
        image_fps: Frame rate given to image folders (read in name order as a sequence) and images.
    """

    max_gap_s: float = MAX_PERSON_GAP_S
    inference_max_side: int = 960
    image_fps: float = 30.0
    blazepose: BlazePoseConfig = field(default_factory=BlazePoseConfig)
    smoothing: OneEuroConfig = field(default_factory=OneEuroConfig)
    ground: GroundConfig = field(default_factory=GroundConfig)
    feet: FootPlantConfig = field(default_factory=FootPlantConfig)


@dataclass(frozen=True)
class FrameSource:
    """A readable input: a video file, or a sorted list of image files (one image = one frame)."""

    path: Path
    images: tuple[Path, ...]
    fps: float
    size: tuple[int, int]  # (width, height)

    @property
    def is_video(self) -> bool:
        return not self.images


def open_source(path: str | os.PathLike, image_fps: float = 30.0) -> FrameSource:
    """Check the input and read its frame rate and size; InputError names what is wrong."""
    import cv2

    path = Path(path)
    if path.is_dir():
        images = tuple(sorted(p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES))
        if not images:
            raise InputError(f"{path}: folder holds no images ({', '.join(IMAGE_SUFFIXES)})")
    elif path.suffix.lower() in IMAGE_SUFFIXES:
        images = (path,)
    elif path.suffix.lower() in VIDEO_SUFFIXES:
        images = ()
    else:
        raise InputError(f"{path}: not a video ({', '.join(VIDEO_SUFFIXES)}), image or image folder")
    if not path.exists():
        raise InputError(f"{path}: no such file or folder")
    if images:
        check_frames(len(images), image_fps, str(path))
        check_image_size(images[0])
        first = cv2.imread(str(images[0]))
        if first is None:
            raise InputError(f"{images[0]}: cannot read the image (corrupt or unsupported)")
        return FrameSource(path, images, image_fps, (first.shape[1], first.shape[0]))
    check_input_file(path, "video")
    capture = cv2.VideoCapture(str(path))
    try:
        if capture.isOpened():
            check_frame_size(capture.get(cv2.CAP_PROP_FRAME_WIDTH), capture.get(cv2.CAP_PROP_FRAME_HEIGHT), str(path))
        ok, frame = capture.read() if capture.isOpened() else (False, None)
        if not ok or frame is None:
            raise InputError(f"{path}: cannot read any frame from the video (empty, corrupt or unsupported codec)")
        fps, count = capture.get(cv2.CAP_PROP_FPS), capture.get(cv2.CAP_PROP_FRAME_COUNT)
    finally:
        capture.release()
    fps = check_fps(float(fps), str(path)) if np.isfinite(fps) and fps > 0 else image_fps
    if np.isfinite(count) and count > 0:
        check_frames(int(count), fps, str(path))
    return FrameSource(path, (), fps, (frame.shape[1], frame.shape[0]))


def iter_frames(
    source: FrameSource, max_frames: int | None = None, max_side: int | None = None
) -> Iterator[np.ndarray]:
    """RGB frames (H, W, 3 uint8), downscaled to `max_side` if given; stops after `max_frames`."""
    import cv2

    def rgb(frame: np.ndarray) -> np.ndarray:
        if frame.shape[1] != source.size[0] or frame.shape[0] != source.size[1]:
            raise InputError(
                f"{source.path}: frames differ in size ({frame.shape[1]}x{frame.shape[0]} vs {source.size})"
            )
        scale = min(1.0, max_side / max(frame.shape[:2])) if max_side else 1.0
        if scale < 1.0:
            frame = cv2.resize(frame, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        return cv2.cvtColor(frame, cv2.COLOR_BGR2RGB)

    limit = max_frames if max_frames is not None else np.inf
    if source.images:
        for count, image_path in enumerate(source.images):
            if count >= limit:
                return
            check_image_size(image_path)
            frame = cv2.imread(str(image_path))
            if frame is None:
                raise InputError(f"{image_path}: cannot read the image (corrupt or unsupported)")
            yield rgb(frame)
        return
    capture = cv2.VideoCapture(str(source.path))
    try:
        count = 0
        while count < limit:
            ok, frame = capture.read()
            if not ok:
                return
            yield rgb(frame)
            count += 1
    finally:
        capture.release()


# The latest input's landmarks, so `vpa pose --preview` does not run BlazePose twice.
_TRACKS: dict[tuple, tuple[int | None, FrameSource, LandmarkTrack]] = {}


def landmark_track(
    path: str | os.PathLike, config: VideoPoseConfig, max_frames: int | None = None, progress: bool = True
) -> tuple[FrameSource, LandmarkTrack]:
    """The detector's landmarks of every frame (up to `max_frames`), remembered for the latest input."""
    from tqdm import tqdm

    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such file or folder")
    key = (str(path.resolve()), path.stat().st_mtime_ns, config)
    if key in _TRACKS:
        cached_max, source, track = _TRACKS[key]
        if cached_max == max_frames or len(track.found) == max_frames:
            return source, track
    source = open_source(path, config.image_fps)
    frames = tqdm(
        iter_frames(source, max_frames, config.inference_max_side),
        desc=f"pose {path.name}",
        unit="frame",
        disable=not progress,
    )
    track = make_detector(config).track(frames, source.size, static_images=not source.is_video)
    if len(track.found) == 0:
        raise InputError(f"{path}: no frames to read")
    _TRACKS.clear()
    _TRACKS[key] = (max_frames, source, track)
    return _TRACKS[key][1:]


def make_detector(config: VideoPoseConfig) -> KeypointDetector:
    """The keypoint detector the video pipeline runs (`detector.KeypointDetector`): the one place to swap it."""
    return BlazePose(config.blazepose)


def person_track(
    path: str | os.PathLike, config: VideoPoseConfig, max_frames: int | None = None, progress: bool = True
) -> tuple[FrameSource, LandmarkTrack]:
    """`landmark_track` with, for a video, BlazePose's left/right mislabels undone (`consistent_sides`). Not for
    image folders: their images may be unrelated (BlazePose detects in each one afresh), and relabelling one image
    by its neighbours would then be a guess."""
    source, track = landmark_track(path, config, max_frames, progress)
    return source, consistent_sides(track) if source.is_video else track


def read_video(
    path: str | os.PathLike,
    *,
    fov_deg: float = 60.0,
    method: str = "blend",
    progress: bool = True,
    max_frames: int | None = None,
    config: VideoPoseConfig = VideoPoseConfig(),
    lifter_path: str | os.PathLike | None = None,
) -> HumanMotion:
    """Human motion from a video file, an image folder (a frame sequence) or one image.

    `fov_deg` is the camera's field of view across the longer image side; `method` is one of
    `methods.METHODS`: "blend" (the lifting network averaged with MediaPipe's world landmarks), "lifted" or
    "mediapipe" (the baseline). Raises
    InputError for an unreadable or empty input, or when no frame shows a person.
    """
    if method not in METHODS:
        raise InputError(f"unknown pose method {method!r}; choose one of {METHODS}")
    if not 1.0 < fov_deg < 179.0:
        raise InputError(f"fov_deg must be within (1, 179) degrees, got {fov_deg}")
    lifter = load_lifter(lifter_path) if needs_lifter((method,)) else None  # a bad checkpoint fails before any work
    source, track = person_track(path, config, max_frames, progress)
    if not track.found.any():
        raise InputError(f"{path}: no person detected in any of the {len(track.found)} frame(s)")
    if needs_world((method,)) and np.isnan(track.world[track.found]).all():
        raise InputError(
            f"{path}: pose method {method!r} needs 3D world landmarks, which the detector gives none of; "
            "use method 'lifted'"
        )
    camera = PinholeCamera.from_fov(*source.size, fov_deg)
    return pose_from_track(
        track, source.fps, camera, method, lifter, config, f"{path} (video, {method}, fov {fov_deg:g} deg)"
    )


def pose_from_track(
    track: LandmarkTrack,
    fps: float,
    camera: PinholeCamera,
    method: str,
    lifter: Lifter | None,
    config: VideoPoseConfig = VideoPoseConfig(),
    source: str = "",
) -> HumanMotion:
    """`read_video`'s steps after the detector, on a landmark track at `fps` seen through `camera`.

    Where the track comes back from a gap on another person (`track_breaks` of the root translation: the tracker
    lost the jumper on a box and found the walker on the grass below), each stretch is its own person: lifted,
    placed, smoothed and planted alone, standing on its own ground (`camera_to_world`), never interpolated or
    smoothed into the next one.
    """
    count = len(track.found)
    joints_cam, translation = _camera_joints(track, 0, count, fps, camera, method, lifter, config)
    breaks = track_breaks(translation, track.found, fps)
    stretches = list(zip([0, *breaks], [*breaks, count], strict=True))
    if len(stretches) > 1:
        joints_cam = np.concatenate(
            [_camera_joints(track, a, b, fps, camera, method, lifter, config)[0] for a, b in stretches]
        )
    joints, _ = camera_to_world(joints_cam, config.ground, breaks)
    confidence = track.visibility * track.found[:, None]
    joints = np.concatenate(
        [plant_feet(stand_unseen_legs(joints[a:b], confidence[a:b], fps), fps, config.feet) for a, b in stretches]
    )
    joints, confidence = hide_sunken_frames(joints, confidence)
    return HumanMotion(joints, fps, confidence, source)


def _camera_joints(
    track: LandmarkTrack,
    start: int,
    stop: int,
    fps: float,
    camera: PinholeCamera,
    method: str,
    lifter: Lifter | None,
    config: VideoPoseConfig,
) -> tuple[np.ndarray, np.ndarray]:
    """Frames [start, stop) of the track (some found) as one person: smoothed camera-frame joints (T, 21, 3) and
    the root translation (T, 3) solved from the 2D joints, before smoothing."""
    found = track.found[start:stop]
    max_gap = int(round(config.max_gap_s * fps))
    pixels, _ = fill_gaps(track.pixels[start:stop], found, max_gap)
    world, _ = fill_gaps(track.world[start:stop], found, max_gap)
    confidence = track.visibility[start:stop] * found[:, None]
    relative = hip_relative_joints((method,), pixels, world, confidence, camera, lifter, fps)[method]
    observed = [JOINT_INDEX[n] for n in ROOT_JOINTS]
    translation = solve_root_translation(
        relative[:, observed], pixels[:, observed], np.maximum(confidence[:, observed], 0.05), camera
    )
    return one_euro(relative + translation[:, None], fps, config.smoothing), translation


# A frame whose lowest foot the estimate puts this far under its ground (m) is an estimate gone wrong, not a pose
# anyone performed: such frames count as not showing the person. A last guard: a track that comes back from a gap on
# someone standing elsewhere gets that person's own ground (`pose_from_track`); on the shared videos it marks nothing.
MAX_SUNKEN_FOOT_M = 0.3


def hide_sunken_frames(joints: np.ndarray, confidence: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joints (T, J, 3) and confidence (T, J) with the frames whose feet sink below the ground (`MAX_SUNKEN_FOOT_M`)
    marked unseen (confidence 0) and holding the next kept frame's pose (the last one's at the end), as the gaps
    around a person do (`HumanMotion.person_spans` then leaves them out). Unchanged if none sink; all of them
    sinking is an InputError."""
    feet_z = joints[:, [JOINT_INDEX[n] for n in FOOT_JOINTS], 2].min(axis=1)
    sunken = feet_z < -MAX_SUNKEN_FOOT_M
    if not sunken.any():
        return joints, confidence
    kept = np.flatnonzero(~sunken)
    if len(kept) == 0:
        raise InputError(f"the pose estimate puts the feet over {MAX_SUNKEN_FOOT_M} m under the ground in every frame")
    nearest = kept[np.clip(np.searchsorted(kept, np.arange(len(joints))), 0, len(kept) - 1)]
    source = np.where(sunken, nearest, np.arange(len(joints)))
    return joints[source], np.where(sunken[:, None], 0.0, confidence)


# Drawing colours (BGR) by side; bones are coloured by their child joint's side.
_SIDE_COLOURS = {"left": (255, 140, 30), "right": (40, 40, 230), "centre": (60, 200, 60)}
PREVIEW_SUFFIXES = (".mp4", ".png")


def _bone_colour(child: str) -> tuple[int, int, int]:
    return _SIDE_COLOURS[child.split("_")[0] if child.startswith(("left_", "right_")) else "centre"]


def _draw_2d(frame_bgr: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    import cv2

    out = frame_bgr.copy()
    thickness = max(2, frame_bgr.shape[0] // 300)
    if np.isfinite(pixels).all():
        for parent, child in HUMAN_BONES:
            a, b = pixels[JOINT_INDEX[parent]], pixels[JOINT_INDEX[child]]
            cv2.line(
                out, tuple(int(v) for v in a), tuple(int(v) for v in b), _bone_colour(child), thickness, cv2.LINE_AA
            )
    return out


def _draw_3d(joints: np.ndarray, size: int, radius: float = 1.2) -> np.ndarray:
    """An oblique orthographic view of one frame's world joints over the ground grid (z = 0) around
    the hips, `radius` metres each way (size x size, BGR)."""
    import cv2

    centre = joints[JOINT_INDEX["hips"]] * np.array([1.0, 1.0, 0.0]) + np.array([0.0, 0.0, 0.8])
    azimuth, elevation = np.radians(35.0), np.radians(20.0)
    right = np.array([np.cos(azimuth), -np.sin(azimuth), 0.0])
    toward = np.array([np.sin(azimuth), np.cos(azimuth), 0.0])
    up = np.array([0.0, 0.0, 1.0]) * np.cos(elevation) - toward * np.sin(elevation)

    def to_px(points: np.ndarray) -> np.ndarray:
        rel = points - centre
        return np.stack([rel @ right, -(rel @ up)], -1) / radius * (0.45 * size) + size / 2

    panel = np.full((size, size, 3), 245, np.uint8)
    for k in np.linspace(-radius, radius, 7):
        for a, b in (((k, -radius, 0), (k, radius, 0)), ((-radius, k, 0), (radius, k, 0))):
            pa, pb = to_px(np.array([a, b], float) + np.array([centre[0], centre[1], 0.0]))
            cv2.line(panel, tuple(int(v) for v in pa), tuple(int(v) for v in pb), (200, 200, 200), 1, cv2.LINE_AA)
    pts = to_px(joints)
    for parent, child in HUMAN_BONES:
        a, b = pts[JOINT_INDEX[parent]], pts[JOINT_INDEX[child]]
        cv2.line(panel, tuple(int(v) for v in a), tuple(int(v) for v in b), _bone_colour(child), 3, cv2.LINE_AA)
    return panel


def _panel(frame_rgb: np.ndarray, pixels: np.ndarray, joints: np.ndarray, label: str) -> np.ndarray:
    """Overlay frame beside the 3D view, both `height` tall, with a label."""
    import cv2

    height = 360
    frame = cv2.cvtColor(frame_rgb, cv2.COLOR_RGB2BGR)
    overlay = _draw_2d(frame, pixels)
    overlay = cv2.resize(overlay, (int(round(overlay.shape[1] * height / overlay.shape[0])) // 2 * 2, height))
    panel = np.concatenate([overlay, _draw_3d(joints, height)], axis=1)
    cv2.putText(panel, label, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 2, cv2.LINE_AA)
    return panel


def write_overlay_preview(
    input_path: str | os.PathLike,
    motion: HumanMotion,
    preview_path: str | os.PathLike,
    config: VideoPoseConfig = VideoPoseConfig(),
) -> None:
    """Write `preview_path` (.mp4: every frame; .png: a contact sheet of six frames): the 2D skeleton
    BlazePose found drawn over the frames, beside a 3D view of `motion` on the ground grid."""
    import cv2

    from vpa_drake.fileio import atomic_path

    preview_path = Path(preview_path)
    if preview_path.suffix.lower() not in PREVIEW_SUFFIXES:
        raise InputError(f"{preview_path}: preview must be one of {PREVIEW_SUFFIXES}")
    source, track = person_track(input_path, config, motion.num_frames, progress=False)
    if len(track.found) != motion.num_frames:
        raise InputError(f"{input_path}: has {len(track.found)} frames but the motion has {motion.num_frames}")
    frames = iter_frames(source, motion.num_frames)
    with atomic_path(preview_path) as tmp:
        if preview_path.suffix.lower() == ".mp4":
            writer = None
            for t, frame in enumerate(frames):
                panel = _panel(frame, track.pixels[t], motion.joints[t], f"frame {t}")
                if writer is None:
                    writer = cv2.VideoWriter(
                        str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), motion.fps, (panel.shape[1], panel.shape[0])
                    )
                writer.write(panel)
            writer.release()
        else:
            chosen = set(np.unique(np.linspace(0, motion.num_frames - 1, 6).round().astype(int)).tolist())
            panels = [
                _panel(frame, track.pixels[t], motion.joints[t], f"frame {t}")
                for t, frame in enumerate(frames)
                if t in chosen
            ]
            width = max(p.shape[1] for p in panels)
            panels = [np.pad(p, ((0, 0), (0, width - p.shape[1]), (0, 0)), constant_values=255) for p in panels]
            panels += [np.full_like(panels[0], 255)] * (len(panels) % 2)
            sheet = np.concatenate([np.concatenate(panels[i : i + 2], axis=1) for i in range(0, len(panels), 2)])
            if not cv2.imwrite(str(tmp), sheet):
                raise InputError(f"{preview_path}: cannot write the PNG")
