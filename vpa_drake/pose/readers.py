"""`read_motion`: any supported file -> `HumanMotion`, plus the conversion steps every mocap reader shares.

Readers are chosen from the file extension through `READERS` (a table of "module:function" names, imported
lazily so reading a BVH never imports MediaPipe). Mocap readers all finish with `finish_motion`:
source skeleton -> 21 human joints (tables in `skeletons.py`), length unit -> metres, up axis -> z,
left/right handedness checked, and the ground put at z = 0.
"""

from __future__ import annotations

import importlib
import os
import re
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HUMAN_JOINTS, JOINT_INDEX, HumanMotion
from vpa_drake.pose.skeletons import (
    SKELETONS,
    TYPICAL_ANKLE_TO_HEAD_M,
    UNIT_SCALES,
    UP_AXIS_ROTATIONS,
)
from vpa_drake.validation import MAX_CLIP_S, check_fps, check_human_plausible, check_number


@dataclass(frozen=True)
class MocapOptions:
    """Options shared by the mocap readers (BVH, C3D, named-joint npz, DeepMimic).

    Attributes:
        units: Source length unit, a key of `UNIT_SCALES`; None = as the file states, else guessed from
            body size.
        up_axis: Source up axis, a key of `UP_AXIS_ROTATIONS` ("y", "z", "-y", ...); None = detected from
            the body (head above feet).
        skeleton: Skeleton table name in `SKELETONS`; None = detected by joint-name overlap.
        fps: Frame rate; None = as the file states, else the skeleton table's default.
        ground_percentile: The lowest foot/toe joint per frame sits at z = 0 at this percentile over the clip
            (robust to a few bad frames).
        max_gap_s: C3D marker gaps up to this long are interpolated (confidence 0.5); longer gaps are
            bridged too but get confidence 0.
    """

    units: str | None = None
    up_axis: str | None = None
    skeleton: str | None = None
    fps: float | None = None
    ground_percentile: float = 5.0
    max_gap_s: float = 0.25

    def __post_init__(self) -> None:
        if self.units is not None and self.units not in UNIT_SCALES:
            raise InputError(f"unknown units {self.units!r}; choose one of {sorted(UNIT_SCALES)}")
        if self.up_axis is not None and self.up_axis not in UP_AXIS_ROTATIONS:
            raise InputError(f"unknown up axis {self.up_axis!r}; choose one of {sorted(UP_AXIS_ROTATIONS)}")
        if self.skeleton is not None and self.skeleton not in SKELETONS:
            raise InputError(f"unknown skeleton {self.skeleton!r}; choose one of {sorted(SKELETONS)}")
        if self.fps is not None:
            check_fps(self.fps, "option")
        check_number(self.ground_percentile, "ground_percentile", 0.0, 100.0)
        check_number(self.max_gap_s, "max_gap_s", 0.0, MAX_CLIP_S)


VIDEO_SUFFIXES = (".mp4", ".mov", ".avi", ".mkv", ".webm", ".m4v")
IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".bmp", ".webp")
# Extension -> (kind, "module:function"). Video/image kinds go to the video pipeline.
READERS: dict[str, tuple[str, str]] = {
    ".bvh": ("bvh", "vpa_drake.pose.bvh:read_bvh"),
    ".c3d": ("c3d", "vpa_drake.pose.c3d:read_c3d"),
    ".npz": ("npz", "vpa_drake.pose.named_arrays:read_npz"),
    ".txt": ("deepmimic", "vpa_drake.pose.deepmimic:read_deepmimic"),
    **{ext: ("video", "vpa_drake.pose.video:read_video") for ext in VIDEO_SUFFIXES + IMAGE_SUFFIXES},
}
KIND_READERS: dict[str, str] = {kind: target for kind, target in READERS.values()}
MOCAP_KINDS = ("bvh", "c3d", "npz", "deepmimic")


def motion_kind(path: str | os.PathLike, kind: str | None = None) -> str:
    """The reader kind for `path`: `kind` if given, else from the extension (a folder is an image folder)."""
    if kind is not None:
        if kind not in KIND_READERS:
            raise InputError(f"unknown input kind {kind!r}; choose one of {sorted(KIND_READERS)}")
        return kind
    path = Path(path)
    if path.is_dir():
        return "video"
    suffix = path.suffix.lower()
    if suffix not in READERS:
        raise InputError(f"{path}: cannot tell the input type from {suffix!r}; pass a kind ({sorted(KIND_READERS)})")
    return READERS[suffix][0]


def read_motion(path: str | os.PathLike, *, kind: str | None = None, **options) -> HumanMotion:
    """Read a BVH, C3D, npz, DeepMimic motion, video, image folder or image into a `HumanMotion`.

    Mocap kinds take the fields of `MocapOptions` (and `progress`); video takes `read_video`'s keywords.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such file or folder")
    kind = motion_kind(path, kind)
    module_name, func_name = KIND_READERS[kind].split(":")
    reader = getattr(importlib.import_module(module_name), func_name)
    if kind not in MOCAP_KINDS:
        motion = reader(path, **options)
    else:
        progress = bool(options.pop("progress", False))
        allowed = {f.name for f in fields(MocapOptions)}
        unknown = sorted(set(options) - allowed)
        if unknown:
            raise InputError(f"{path}: option(s) {unknown} do not apply to {kind} input (allowed: {sorted(allowed)})")
        if not path.is_file():
            raise InputError(f"{path}: not a file ({kind} input is one file)")
        motion = reader(path, MocapOptions(**options), progress=progress)
    units = re.search(r"units=\w+", motion.source)
    check_human_plausible(motion.joints, f"{path} (read with {units.group()})" if units else str(path))
    return motion


def normalise_name(name: str) -> str:
    """Joint/marker name for matching: namespace prefix ("mixamorig:", "Matt:") dropped, case and
    separators ("_", ".", "-", spaces) ignored."""
    return re.sub(r"[\s_.\-]", "", name.rsplit(":", 1)[-1]).lower()


def _table_names(table: dict) -> tuple[set[str], set[str]]:
    """Normalised (mapped, marks) names of a skeleton table."""
    mapped = {normalise_name(n) for n in table["joints"].values()}
    return mapped, {normalise_name(n) for n in table.get("marks", ())}


def detect_skeleton(names: list[str] | tuple[str, ...], *, what: str) -> str:
    """The `SKELETONS` table whose joint names all occur in `names` and that matches most of them."""
    present = {normalise_name(n) for n in names}
    best, best_score, closest, closest_missing = None, -1, None, None
    for key, table in SKELETONS.items():
        mapped, marks = _table_names(table)
        missing = mapped - present
        if not missing:
            score = len(mapped & present) + len(marks & present)
            if score > best_score:
                best, best_score = key, score
        elif closest_missing is None or len(missing) < len(closest_missing):
            closest, closest_missing = key, missing
    if best is None:
        lacking = sorted(n for n in SKELETONS[closest]["joints"].values() if normalise_name(n) in closest_missing)
        raise InputError(
            f"{what}: skeleton not recognised from its {len(names)} joint names; the closest table "
            f"{closest!r} lacks {lacking}. Pass a skeleton ({sorted(SKELETONS)}) or add a table to "
            "vpa_drake/pose/skeletons.py"
        )
    return best


def derive_joints(joints: np.ndarray, rules: dict[str, tuple[str, str, float]]) -> None:
    """Fill human joints in place by the `derived` rules of a skeleton table: j = a + t * (b - a)."""
    for name, (a, b, t) in rules.items():
        pa, pb = joints[:, JOINT_INDEX[a]], joints[:, JOINT_INDEX[b]]
        joints[:, JOINT_INDEX[name]] = pa + t * (pb - pa)


def map_skeleton(
    positions: np.ndarray, names: list[str] | tuple[str, ...], skeleton: str | None, *, what: str
) -> tuple[np.ndarray, str]:
    """Source joint positions (T, N, 3) with `names` -> human joints (T, 21, 3) and the table used."""
    key = skeleton or detect_skeleton(names, what=what)
    table = SKELETONS[key]
    index = {normalise_name(n): i for i, n in enumerate(names)}
    missing = [n for n in table["joints"].values() if normalise_name(n) not in index]
    if missing:
        raise InputError(f"{what}: skeleton {key!r} needs joints {missing}, which the file lacks")
    joints = np.full((positions.shape[0], len(HUMAN_JOINTS), 3), np.nan)
    for human, src in table["joints"].items():
        joints[:, JOINT_INDEX[human]] = positions[:, index[normalise_name(src)]]
    derive_joints(joints, table["derived"])
    return joints, key


_UNIT_CHAIN = ("left_foot", "left_leg", "left_up_leg", "hips", "spine", "thorax", "neck", "head")


def guess_units(joints: np.ndarray) -> str:
    """The `UNIT_SCALES` unit that makes the ankle-to-head chain closest (in log) to a typical adult's."""
    idx = [JOINT_INDEX[n] for n in _UNIT_CHAIN]
    segments = np.linalg.norm(np.diff(joints[:, idx], axis=1), axis=-1)
    chain = float(np.sum(np.nanmedian(segments, axis=0)))
    if not np.isfinite(chain) or chain <= 0:
        raise InputError("cannot guess the length unit: the body has no size; pass units")
    return min(UNIT_SCALES, key=lambda u: abs(np.log(chain * UNIT_SCALES[u] / TYPICAL_ANKLE_TO_HEAD_M)))


def _median_direction(vectors: np.ndarray) -> np.ndarray:
    """The median of the unit vectors (N, 3) (NaN rows ignored)."""
    return np.nanmedian(vectors / np.linalg.norm(vectors, axis=-1, keepdims=True), axis=0)


def _up_direction(joints: np.ndarray) -> np.ndarray:
    """Where the body's vertical segments point: the feet-to-head direction plus the knee-to-hip one. The trunk
    stays upright when the thighs do not (squatting, sitting), the thighs when the trunk does not (bending down
    to the floor, climbing onto a box with the hands)."""
    j = {
        n: joints[:, JOINT_INDEX[n]]
        for n in ("head", "left_foot", "right_foot", "left_up_leg", "right_up_leg", "left_leg", "right_leg")
    }
    trunk = _median_direction(j["head"] - 0.5 * (j["left_foot"] + j["right_foot"]))
    thighs = _median_direction(np.concatenate([j["left_up_leg"] - j["left_leg"], j["right_up_leg"] - j["right_leg"]]))
    return trunk + thighs


def detect_up_axis(joints: np.ndarray) -> str:
    """The signed source axis ("y", "-z", ...) closest to the body's median up direction (`_up_direction`)."""
    up = _up_direction(joints)
    axis = int(np.argmax(np.abs(up)))
    return ("" if up[axis] > 0 else "-") + "xyz"[axis]


def is_mirrored(joints: np.ndarray) -> bool:
    """True if the body's left is on its right in this z-up frame (a left-handed source).

    With z up and the toes pointing forward, up x forward points to the body's left in a right-handed frame.
    """
    j = {
        n: joints[:, JOINT_INDEX[n]]
        for n in ("left_up_leg", "right_up_leg", "left_foot", "right_foot", "left_toe_base", "right_toe_base")
    }
    forward = (j["left_toe_base"] - j["left_foot"]) + (j["right_toe_base"] - j["right_foot"])
    forward[:, 2] = 0.0
    left = j["left_up_leg"] - j["right_up_leg"]
    side = np.einsum("ij,ij->i", np.cross(np.array([0.0, 0.0, 1.0]), forward), left)
    return bool(np.nanmedian(side) < 0)


def place_on_ground(joints: np.ndarray, percentile: float) -> np.ndarray:
    """Shift z so the lowest foot/toe joint per frame sits at 0 at `percentile` over the clip."""
    feet = [JOINT_INDEX[n] for n in ("left_foot", "left_toe_base", "right_foot", "right_toe_base")]
    lowest = np.nanmin(joints[:, feet, 2], axis=1)
    out = joints.copy()
    out[..., 2] -= np.nanpercentile(lowest, percentile)
    return out


def finish_motion(
    joints: np.ndarray,
    *,
    fps: float,
    source: str,
    options: MocapOptions,
    file_units: str | None = None,
    confidence: np.ndarray | None = None,
    right_handed: bool = False,
) -> HumanMotion:
    """Human joints in source units/axes (T, 21, 3) -> a grounded, metric, z-up `HumanMotion`.

    `right_handed`: the format fixes its handedness, so the body-based mirror check (which assumes toes
    point forward, untrue when crawling) is skipped."""
    units = options.units or file_units or guess_units(joints)
    up = options.up_axis or detect_up_axis(joints)
    world = joints @ (np.asarray(UP_AXIS_ROTATIONS[up], dtype=float).T * UNIT_SCALES[units])
    notes = [f"units={units}", f"up={up}"]
    if not right_handed and is_mirrored(world):
        world[..., 0] *= -1.0
        notes.append("mirrored left-handed source")
    world = place_on_ground(world, options.ground_percentile)
    if confidence is None:
        confidence = np.ones(world.shape[:2], dtype=np.float32)
    return HumanMotion(world, fps, confidence, f"{source} ({', '.join(notes)})")
