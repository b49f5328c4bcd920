"""MediaPipe BlazePose landmarks: running the bundled model, mapping its 33 landmarks to HUMAN_JOINTS, and
undoing its left/right mislabels over a frame sequence (`consistent_sides`).

mediapipe 0.10.14 ships only the legacy solution's models inside the wheel (`pose_detection.tflite`,
`pose_landmark_full.tflite`); the Tasks API `PoseLandmarker` needs a `.task` bundle with metadata that
the wheel lacks, so this module uses `mediapipe.solutions.pose` with `model_complexity=1` (full). Nothing
is downloaded: the lite and heavy models are not in the wheel and are never requested.

Joint mapping (each of the 21 joints is a fixed weighted mean of landmarks, `LANDMARK_WEIGHTS`):
limb joints are the matching landmark (arm = shoulder landmark, forearm = elbow, hand = wrist, up_leg =
hip landmark, leg = knee, foot = ankle); toe_base sits 80 % of the way from heel to foot index. Derived
joints: hips = mid-hips; thorax = 75 % from mid-hips to mid-shoulders; spine = 35 %; neck = mid-shoulders
moved 20 % towards mid-ears; head = mid-ears; left/right_shoulder (clavicle) = half-way between
mid-shoulders and that side's shoulder landmark.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace

import numpy as np

from vpa_drake.pose.motion import HUMAN_JOINTS, JOINT_INDEX, SIDE_GROUPS, half_mirror

# BlazePose's 33 landmarks, in model output order.
BLAZEPOSE_LANDMARKS: tuple[str, ...] = (
    "nose", "left_eye_inner", "left_eye", "left_eye_outer", "right_eye_inner", "right_eye",
    "right_eye_outer", "left_ear", "right_ear", "mouth_left", "mouth_right", "left_shoulder",
    "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_pinky",
    "right_pinky", "left_index", "right_index", "left_thumb", "right_thumb", "left_hip", "right_hip",
    "left_knee", "right_knee", "left_ankle", "right_ankle", "left_heel", "right_heel",
    "left_foot_index", "right_foot_index",
)  # fmt: skip

_MID_HIPS = (("left_hip", 0.5), ("right_hip", 0.5))
_MID_SHOULDERS = (("left_shoulder", 0.5), ("right_shoulder", 0.5))
_MID_EARS = (("left_ear", 0.5), ("right_ear", 0.5))


def _blend(
    a: tuple[tuple[str, float], ...], b: tuple[tuple[str, float], ...], t: float
) -> tuple[tuple[str, float], ...]:
    """Weights of the point (1 - t) * a + t * b."""
    return tuple((n, (1 - t) * w) for n, w in a) + tuple((n, t * w) for n, w in b)


# HUMAN_JOINTS name -> ((landmark, weight), ...); weights of one joint sum to 1.
LANDMARK_WEIGHTS: dict[str, tuple[tuple[str, float], ...]] = {
    "hips": _MID_HIPS,
    "spine": _blend(_MID_HIPS, _MID_SHOULDERS, 0.35),
    "thorax": _blend(_MID_HIPS, _MID_SHOULDERS, 0.75),
    "neck": _blend(_MID_SHOULDERS, _MID_EARS, 0.2),
    "head": _MID_EARS,
    "left_shoulder": _blend(_MID_SHOULDERS, (("left_shoulder", 1.0),), 0.5),
    "left_arm": (("left_shoulder", 1.0),),
    "left_forearm": (("left_elbow", 1.0),),
    "left_hand": (("left_wrist", 1.0),),
    "right_shoulder": _blend(_MID_SHOULDERS, (("right_shoulder", 1.0),), 0.5),
    "right_arm": (("right_shoulder", 1.0),),
    "right_forearm": (("right_elbow", 1.0),),
    "right_hand": (("right_wrist", 1.0),),
    "left_up_leg": (("left_hip", 1.0),),
    "left_leg": (("left_knee", 1.0),),
    "left_foot": (("left_ankle", 1.0),),
    "left_toe_base": (("left_heel", 0.2), ("left_foot_index", 0.8)),
    "right_up_leg": (("right_hip", 1.0),),
    "right_leg": (("right_knee", 1.0),),
    "right_foot": (("right_ankle", 1.0),),
    "right_toe_base": (("right_heel", 0.2), ("right_foot_index", 0.8)),
}


def landmark_matrix() -> np.ndarray:
    """The (21, 33) matrix M with joints = M @ landmarks, from `LANDMARK_WEIGHTS`."""
    index = {name: i for i, name in enumerate(BLAZEPOSE_LANDMARKS)}
    matrix = np.zeros((len(HUMAN_JOINTS), len(BLAZEPOSE_LANDMARKS)), dtype=np.float32)
    for j, joint in enumerate(HUMAN_JOINTS):
        for name, weight in LANDMARK_WEIGHTS[joint]:
            matrix[j, index[name]] += weight
    return matrix


@dataclass(frozen=True)
class BlazePoseConfig:
    """Settings of the bundled BlazePose (full) model."""

    min_detection_confidence: float = 0.5
    min_tracking_confidence: float = 0.5


@dataclass(frozen=True)
class LandmarkTrack:
    """BlazePose output over T frames, already mapped to HUMAN_JOINTS.

    Attributes:
        pixels: (T, 21, 2) image positions in pixels; NaN where no person was found.
        world: (T, 21, 3) MediaPipe world landmarks (metres, hip-centred, x right, y down, z away from
            the camera); NaN where no person was found.
        visibility: (T, 21) in [0, 1]; 0 where no person was found.
        found: (T,) whether a person was detected in the frame.
        image_size: (width, height) of the frames in pixels.
    """

    pixels: np.ndarray
    world: np.ndarray
    visibility: np.ndarray
    found: np.ndarray
    image_size: tuple[int, int]


def detect_landmarks(
    frames: Iterable[np.ndarray], *, static_images: bool, config: BlazePoseConfig = BlazePoseConfig()
) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray] | None]:
    """Run BlazePose on RGB frames (H, W, 3 uint8); yield per frame (image xy 33x2 normalized to [0, 1] of
    the frame's width and height, world 33x3, visibility 33) or None when no person is found.
    `static_images` runs the detector on every frame instead of tracking (unrelated images)."""
    import mediapipe as mp

    with mp.solutions.pose.Pose(
        static_image_mode=static_images,
        model_complexity=1,
        smooth_landmarks=False,
        enable_segmentation=False,
        min_detection_confidence=config.min_detection_confidence,
        min_tracking_confidence=config.min_tracking_confidence,
    ) as pose:
        for frame in frames:
            result = pose.process(frame)
            if result.pose_landmarks is None or result.pose_world_landmarks is None:
                yield None
                continue
            image = np.array([(p.x, p.y) for p in result.pose_landmarks.landmark], np.float32)
            world = np.array([(p.x, p.y, p.z) for p in result.pose_world_landmarks.landmark], np.float32)
            vis = np.array([p.visibility for p in result.pose_landmarks.landmark], np.float32)
            yield image, world, np.clip(vis, 0.0, 1.0)


def track_from_detections(
    detections: list[tuple[np.ndarray, np.ndarray, np.ndarray] | None], image_size: tuple[int, int]
) -> LandmarkTrack:
    """Stack per-frame BlazePose detections into a `LandmarkTrack` in HUMAN_JOINTS order; normalized
    image coordinates become pixels of `image_size` (width, height), whatever size the model saw."""
    matrix = landmark_matrix()
    count = len(detections)
    pixels = np.full((count, len(HUMAN_JOINTS), 2), np.nan, np.float32)
    world = np.full((count, len(HUMAN_JOINTS), 3), np.nan, np.float32)
    visibility = np.zeros((count, len(HUMAN_JOINTS)), np.float32)
    found = np.array([d is not None for d in detections], dtype=bool)
    for t, det in enumerate(detections):
        if det is None:
            continue
        image, world_lm, vis = det
        pixels[t] = matrix @ (image * np.array(image_size, np.float32))
        world[t] = matrix @ world_lm
        visibility[t] = matrix @ vis
    return LandmarkTrack(pixels, world, np.clip(visibility, 0.0, 1.0), found, image_size)


def relabelled(track: LandmarkTrack, order: np.ndarray, depth: np.ndarray | None = None) -> LandmarkTrack:
    """The first T frames of `track` with each frame's joints taken in `order` (T, 21), a left/right relabelling:
    pixels, world landmarks and visibility; `depth` (T, 21), if given, multiplies the world landmarks' depth."""
    frames = len(order)
    rows = np.arange(frames)[:, None]
    world = track.world[:frames][rows, order]
    if depth is not None:
        world[..., 2] *= depth
    return replace(
        track,
        pixels=track.pixels[:frames][rows, order],
        world=world,
        visibility=track.visibility[:frames][rows, order],
        found=track.found[:frames],
    )


SIDE_SWAP_COST = 0.01  # per frame a half is swapped, in body radii: a tie-breaker in favour of BlazePose's labels


def _smoothest_labels(halves: np.ndarray, radius: np.ndarray, swap_cost: float) -> np.ndarray:
    """Viterbi over one stretch of frames: halves (T, 2, K, 2) = a half's K side joints as labelled [:, 0] and
    swapped [:, 1], radius (T,) the body's size in pixels. Returns the states (T,) (1: swapped) whose summed
    frame-to-frame motion (mean joint distance / radius) plus `swap_cost` per swapped frame is least."""
    step = np.array([0.0, swap_cost])
    cost, back = step.copy(), []
    for t in range(1, len(halves)):
        moves = np.linalg.norm(halves[t][None] - halves[t - 1][:, None], axis=-1).mean(-1) / radius[t]  # (from, to)
        total = cost[:, None] + moves
        back.append(total.argmin(axis=0))
        cost = total.min(axis=0) + step
    states = [int(cost.argmin())]
    for choice in reversed(back):
        states.append(int(choice[states[-1]]))
    return np.array(states[::-1])


def consistent_sides(track: LandmarkTrack, swap_cost: float = SIDE_SWAP_COST) -> LandmarkTrack:
    """The track (a frame sequence) with BlazePose's left/right mislabels undone, for the arms and the legs apart
    (`SIDE_GROUPS`): over each stretch of frames with a person, each frame's half is taken as labelled or
    swapped so that its side joints move least from frame to frame, with `swap_cost` per swapped frame so that
    BlazePose's labels win every tie (`_smoothest_labels`). Pixels, world landmarks and visibility follow, and a
    swapped half's world depth is mirrored: relabelling alone would turn BlazePose's 3D of it into its mirror
    image, which no rotation undoes. A stretch mislabelled as a whole cannot be told from one view and stays as
    it is (calibrated views correct it: `multiview.consistent_tracks`)."""
    found = np.flatnonzero(track.found)
    stretches = np.split(found, np.flatnonzero(np.diff(found) > 1) + 1) if len(found) else []
    centred = track.pixels - track.pixels.mean(axis=1, keepdims=True)
    radius = np.sqrt((centred**2).sum(axis=-1).mean(axis=1))
    order = np.tile(np.arange(len(HUMAN_JOINTS)), (len(track.found), 1))
    depth = np.ones(track.world.shape[:2])  # -1 where a swapped half's world depth is mirrored too
    for parts in SIDE_GROUPS.values():
        mirror = half_mirror(parts)
        joints = [JOINT_INDEX[f"{side}_{p}"] for side in ("left", "right") for p in parts]
        halves = np.stack([track.pixels[:, joints], track.pixels[:, mirror[joints]]], axis=1)
        for frames in stretches:
            swapped = frames[_smoothest_labels(halves[frames], radius[frames], swap_cost) == 1]
            order[swapped] = order[swapped][:, mirror]
            depth[np.ix_(swapped, joints)] = -1.0
    return relabelled(track, order, depth)
