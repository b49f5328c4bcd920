"""`HumanMotion`: the one human-motion format every later stage consumes.

Frames x 21 joints x 3 in metres, z-up right-handed world, ground at z = 0. Saved as `.npz` with arrays
`joints` (T,21,3) float32, `joint_names` (21,), `fps` (), `confidence` (T,21) float32, `source` ().
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.fileio import save_npz_atomic
from vpa_drake.validation import (
    check_fps,
    check_frames,
    check_human_plausible,
    check_real_array,
    check_scalar,
    check_text,
    load_npz,
)

MAX_PERSON_GAP_S = (
    0.5  # video: shorter stretches without a person are interpolated and belong to the stretch around them
)
# A person moves at most this fast (m/s, a sprint), give or take the depth error of one camera (m): a track that
# comes back from a gap farther away than that has found someone else (`track_breaks`).
MAX_PERSON_SPEED_MPS = 6.0
TRACK_SLACK_M = 0.5


def track_breaks(root: np.ndarray, seen: np.ndarray, fps: float) -> np.ndarray:
    """Frames (indices, ascending) at which a track finds another person: the first seen frame after a gap (frames
    not `seen`) across which `root` (T, 3), metres, moved farther than a person can (`MAX_PERSON_SPEED_MPS` over the
    gap, plus `TRACK_SLACK_M`). A tracker that loses one person often comes back on another one, or on the same one
    somewhere else; nothing measured joins the two."""
    frames = np.flatnonzero(seen)
    steps = np.diff(frames)
    moved = np.linalg.norm(root[frames[1:]] - root[frames[:-1]], axis=-1)
    far = moved > MAX_PERSON_SPEED_MPS * steps / fps + TRACK_SLACK_M
    return frames[1:][(steps > 1) & far]


# The paper's 21-joint human skeleton, in this order.
HUMAN_JOINTS: tuple[str, ...] = (
    "hips",  # pelvis centre: video and C3D put it at the hip joints' midpoint; BVH and npz files keep their root
    # joint, which CMU-style skeletons and OMOMO put ~10 cm above it (the retargeter places the G1 pelvis from
    # the hip joints)
    "spine",
    "thorax",
    "neck",
    "head",
    "left_shoulder",  # clavicle / shoulder girdle
    "left_arm",  # shoulder joint (upper arm start)
    "left_forearm",  # elbow
    "left_hand",  # wrist
    "right_shoulder",
    "right_arm",
    "right_forearm",
    "right_hand",
    "left_up_leg",  # hip joint
    "left_leg",  # knee
    "left_foot",  # ankle
    "left_toe_base",
    "right_up_leg",
    "right_leg",
    "right_foot",
    "right_toe_base",
)
JOINT_INDEX: dict[str, int] = {name: i for i, name in enumerate(HUMAN_JOINTS)}


def mirror_name(name: str) -> str:
    """The name with left and right swapped ("left_hand" -> "right_hand"; "hips" stays)."""
    return name.replace("left_", "@").replace("right_", "left_").replace("@", "right_")


MIRROR_JOINTS: tuple[int, ...] = tuple(JOINT_INDEX[mirror_name(n)] for n in HUMAN_JOINTS)  # left <-> right
# The two halves whose sides BlazePose can mislabel independently (`{side}_{part}` joints), keyed by the part whose
# left/right pair judges them across views (the shoulder joints for the arms, the hip joints for the legs).
SIDE_GROUPS: dict[str, tuple[str, ...]] = {
    "arm": ("shoulder", "arm", "forearm", "hand"),
    "up_leg": ("up_leg", "leg", "foot", "toe_base"),
}


def half_mirror(parts: tuple[str, ...]) -> np.ndarray:
    """The joint permutation (21,) that swaps left and right for the joints named `{side}_{part}` only."""
    return np.array(
        [JOINT_INDEX[mirror_name(n)] if n.split("_", 1)[-1] in parts else j for j, n in enumerate(HUMAN_JOINTS)]
    )


# Bones as (parent, child) joint names: the skeleton's tree, used for bone lengths and drawing.
HUMAN_BONES: tuple[tuple[str, str], ...] = (
    ("hips", "spine"),
    ("spine", "thorax"),
    ("thorax", "neck"),
    ("neck", "head"),
    ("thorax", "left_shoulder"),
    ("left_shoulder", "left_arm"),
    ("left_arm", "left_forearm"),
    ("left_forearm", "left_hand"),
    ("thorax", "right_shoulder"),
    ("right_shoulder", "right_arm"),
    ("right_arm", "right_forearm"),
    ("right_forearm", "right_hand"),
    ("hips", "left_up_leg"),
    ("left_up_leg", "left_leg"),
    ("left_leg", "left_foot"),
    ("left_foot", "left_toe_base"),
    ("hips", "right_up_leg"),
    ("right_up_leg", "right_leg"),
    ("right_leg", "right_foot"),
    ("right_foot", "right_toe_base"),
)


@dataclass(frozen=True)
class HumanMotion:
    """A human motion: world joint positions over time, with per-joint confidence.

    Attributes:
        joints: Shape (T, 21, 3), metres, z-up, ground at z = 0, joints in `HUMAN_JOINTS` order.
        fps: Frames per second.
        confidence: Shape (T, 21), in [0, 1]; 0 marks a joint (or a whole frame) that was not observed.
        source: Where it came from (file path and reader), for reports.
    """

    joints: np.ndarray
    fps: float
    confidence: np.ndarray
    source: str = ""

    def __post_init__(self) -> None:
        joints = np.asarray(self.joints, dtype=np.float32)
        conf = np.asarray(self.confidence, dtype=np.float32)
        object.__setattr__(self, "joints", joints)
        object.__setattr__(self, "confidence", conf)
        object.__setattr__(self, "fps", float(self.fps))
        validate_human_arrays(joints, conf, self.fps, what=self.source or "HumanMotion")

    @property
    def num_frames(self) -> int:
        """Number of frames T."""
        return int(self.joints.shape[0])

    @property
    def duration_s(self) -> float:
        """Duration in seconds (T / fps)."""
        return self.num_frames / self.fps

    def joint(self, name: str) -> np.ndarray:
        """Trajectory of one joint by name. Shape (T, 3)."""
        return self.joints[:, JOINT_INDEX[name]]

    def bone_lengths(self) -> np.ndarray:
        """Length of every bone in `HUMAN_BONES` per frame. Shape (T, 20)."""
        parents = [JOINT_INDEX[p] for p, _ in HUMAN_BONES]
        children = [JOINT_INDEX[c] for _, c in HUMAN_BONES]
        return np.linalg.norm(self.joints[:, children] - self.joints[:, parents], axis=-1)

    def person_spans(self, bridge_s: float = MAX_PERSON_GAP_S, min_s: float = 1.0) -> list[tuple[int, int]]:
        """Frame spans [start, stop) in which a person was seen (some joint confidence > 0).

        Gaps up to `bridge_s` join their neighbours (the video reader interpolates those), unless the hips come
        back farther away than a person can move (`track_breaks`: another person); spans shorter than
        `min_s` are dropped. A video where the person walks in late or leaves early gives the visible
        stretch(es) only: the frames around them hold a pose nobody performed. Mocap: the whole clip.
        """
        visible = self.confidence.max(axis=1) > 0
        seen = np.flatnonzero(visible)
        if len(seen) == 0:
            return []
        others = track_breaks(self.joint("hips"), visible, self.fps)
        breaks = np.flatnonzero((np.diff(seen) > bridge_s * self.fps + 1) | np.isin(seen[1:], others))
        starts = np.concatenate([[seen[0]], seen[breaks + 1]])
        stops = np.concatenate([seen[breaks], [seen[-1]]]) + 1
        return [(int(a), int(b)) for a, b in zip(starts, stops, strict=False) if b - a >= min_s * self.fps]

    def resample(self, fps: float) -> HumanMotion:
        """Linear resampling to `fps`: frames at k / fps, k = 0 .. within the clip (the same motion if fps is exactly
        its own; a nearly equal rate, e.g. 30.00003 fps, is resampled, which may drop the last frame)."""
        if fps == self.fps:
            return self
        return self.at_times(np.arange(0.0, (self.num_frames - 1) / self.fps + 1e-9, 1.0 / fps), fps)

    def at_times(self, times: np.ndarray, fps: float, source: str | None = None) -> HumanMotion:
        """The motion linearly interpolated at `times` (s from its first frame; held outside it), as a clip at
        `fps` (joints and confidence alike)."""
        own = np.arange(self.num_frames) / self.fps
        flat = np.concatenate([self.joints.reshape(self.num_frames, -1), self.confidence], axis=1)
        out = np.stack([np.interp(times, own, col) for col in flat.T], axis=1)
        joints, conf = np.split(out, [self.joints[0].size], axis=1)
        return HumanMotion(
            joints.reshape(len(times), *self.joints.shape[1:]), fps, conf, self.source if source is None else source
        )

    def frames(self, start: int, stop: int) -> HumanMotion:
        """The sub-clip of frames [start, stop)."""
        return HumanMotion(
            self.joints[start:stop], self.fps, self.confidence[start:stop], f"{self.source} [frames {start}-{stop}]"
        )

    def save(self, path: str | os.PathLike) -> None:
        """Write the `.npz` atomically."""
        save_npz_atomic(
            path,
            joints=self.joints,
            joint_names=np.array(HUMAN_JOINTS),
            fps=np.array(self.fps),
            confidence=self.confidence,
            source=np.array(self.source),
        )

    @classmethod
    def load(cls, path: str | os.PathLike) -> HumanMotion:
        """Read and validate a HumanMotion `.npz` (no pickles; errors name the file and the array)."""
        data = load_npz(path)
        missing = {"joints", "joint_names", "fps", "confidence"} - set(data)
        if missing:
            raise InputError(f"{path}: not a HumanMotion file, missing arrays {sorted(missing)}")
        names = check_text(data["joint_names"], f"{path}: joint_names")
        if names != HUMAN_JOINTS:
            raise InputError(f"{path}: joint_names must be the 21 HUMAN_JOINTS in order, got {len(names)}: {names}")
        joints = check_real_array(data["joints"], f"{path}: joints")
        confidence = check_real_array(data["confidence"], f"{path}: confidence")
        fps = check_scalar(data["fps"], f"{path}: fps")
        validate_human_arrays(joints, confidence, fps, what=str(path))
        check_human_plausible(joints, str(path))
        source = " ".join(check_text(data["source"], f"{path}: source")) if "source" in data else str(path)
        return cls(joints, fps, confidence, source)


def validate_human_arrays(joints: np.ndarray, confidence: np.ndarray, fps: float, *, what: str) -> None:
    """Raise InputError naming the problem if the arrays do not form a valid HumanMotion."""
    if joints.ndim != 3 or joints.shape[1:] != (len(HUMAN_JOINTS), 3):
        raise InputError(f"{what}: joints must have shape (T, {len(HUMAN_JOINTS)}, 3), got {joints.shape}")
    if joints.shape[0] == 0:
        raise InputError(f"{what}: the motion has no frames")
    if confidence.shape != joints.shape[:2]:
        raise InputError(f"{what}: confidence must have shape {joints.shape[:2]}, got {confidence.shape}")
    check_fps(fps, what)
    check_frames(joints.shape[0], fps, what)
    bad = ~np.isfinite(joints).all(axis=(1, 2))
    if bad.any():
        raise InputError(
            f"{what}: {int(bad.sum())} frame(s) hold NaN or inf joint positions (first at frame {int(np.argmax(bad))})"
        )
    if not np.isfinite(confidence).all() or (confidence < 0).any() or (confidence > 1).any():
        raise InputError(f"{what}: confidence must be finite and within [0, 1]")
