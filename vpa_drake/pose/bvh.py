"""BVH reader: own parser + forward kinematics of the channels, then the shared mocap conversion.

Each joint's rotation is composed in its own channel order (e.g. "Zrotation Xrotation Yrotation" gives
R = Rz @ Rx @ Ry, the BVH convention). A joint with position channels takes them as its local translation
(instead of its OFFSET), as BVH exporters write absolute root positions. End sites are kept as joints
named "<parent> End" so skeleton tables can use them (e.g. as a toe).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation
from tqdm import tqdm

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.pose.readers import MocapOptions, finish_motion, map_skeleton

_ROTATION_AXES = {"xrotation": "X", "yrotation": "Y", "zrotation": "Z"}
_POSITION_AXES = {"xposition": 0, "yposition": 1, "zposition": 2}


@dataclass
class BvhJoint:
    """One joint of a BVH hierarchy (end sites have no channels)."""

    name: str
    parent: int
    offset: np.ndarray
    channels: list[str] = field(default_factory=list)
    first_channel: int = 0


@dataclass(frozen=True)
class BvhData:
    """A parsed BVH file: hierarchy, frame time and the raw channel values (T, C)."""

    joints: list[BvhJoint]
    frame_time: float
    values: np.ndarray


def _fail(path: Path, line: int, msg: str) -> InputError:
    return InputError(f"{path}: line {line}: {msg}")


def parse_bvh(path: str | os.PathLike) -> BvhData:
    """Parse a BVH file; a malformed or truncated file raises InputError naming the line or frame."""
    path = Path(path)
    try:
        lines = path.read_text(errors="replace").splitlines()
    except OSError as err:
        raise InputError(f"{path}: cannot read ({err})") from err
    joints: list[BvhJoint] = []
    stack: list[int] = []
    pending: BvhJoint | None = None
    n_channels = 0
    i = 0
    if not lines or lines[0].strip().upper() != "HIERARCHY":
        raise _fail(path, 1, "not a BVH file (expected HIERARCHY)")
    for i in range(1, len(lines)):
        tok = lines[i].split()
        if not tok:
            continue
        key = tok[0].upper()
        if key in ("ROOT", "JOINT", "END"):
            if key != "ROOT" and not stack:
                raise _fail(path, i + 1, f"{tok[0]} outside any joint")
            parent = stack[-1] if stack else -1
            name = f"{joints[parent].name} End" if key == "END" else " ".join(tok[1:])
            if not name:
                raise _fail(path, i + 1, f"{tok[0]} without a name")
            pending = BvhJoint(name, parent, np.zeros(3))
            joints.append(pending)
        elif key == "{":
            if pending is None:
                raise _fail(path, i + 1, "'{' without a joint")
            stack.append(len(joints) - 1)
            pending = None
        elif key == "}":
            if not stack:
                raise _fail(path, i + 1, "unbalanced '}'")
            stack.pop()
        elif key == "OFFSET":
            if not stack or len(tok) != 4:
                raise _fail(path, i + 1, "OFFSET needs 3 numbers inside a joint")
            try:
                joints[stack[-1]].offset = np.array([float(v) for v in tok[1:]])
            except ValueError as err:
                raise _fail(path, i + 1, f"bad OFFSET ({err})") from err
        elif key == "CHANNELS":
            if not stack or len(tok) < 2 or not tok[1].isdigit() or len(tok) != 2 + int(tok[1]):
                raise _fail(path, i + 1, "CHANNELS must be a count followed by that many names")
            chans = [c.lower() for c in tok[2:]]
            unknown = [c for c in chans if c not in _ROTATION_AXES and c not in _POSITION_AXES]
            if unknown:
                raise _fail(path, i + 1, f"unknown channel(s) {unknown}")
            joint = joints[stack[-1]]
            joint.channels, joint.first_channel = chans, n_channels
            n_channels += len(chans)
        elif key == "MOTION":
            break
        else:
            raise _fail(path, i + 1, f"unexpected {tok[0]!r} in HIERARCHY")
    else:
        raise InputError(f"{path}: file ends at line {len(lines)} before the MOTION section (truncated?)")
    if stack or not joints:
        raise _fail(path, i + 1, "MOTION before the hierarchy is complete (unbalanced braces)")
    header = {}
    for j in (i + 1, i + 2):
        if j >= len(lines) or ":" not in lines[j]:
            raise _fail(path, j + 1, "expected 'Frames:' and 'Frame Time:' after MOTION (truncated?)")
        k, v = lines[j].split(":", 1)
        header[k.strip().lower()] = v.strip()
    try:
        n_frames, frame_time = int(header["frames"]), float(header["frame time"])
    except (KeyError, ValueError) as err:
        raise _fail(path, i + 2, f"bad Frames / Frame Time header ({err})") from err
    if n_frames <= 0 or not frame_time > 0:
        raise _fail(path, i + 2, f"need Frames > 0 and Frame Time > 0, got {n_frames}, {frame_time}")
    data_lines = [(n + 1, s) for n, s in enumerate(lines[i + 3 :], start=i + 3) if s.strip()]
    if len(data_lines) < n_frames:
        raise InputError(
            f"{path}: truncated: header says {n_frames} frames but only {len(data_lines)} follow "
            f"(file ends at line {len(lines)}, frame {len(data_lines) + 1} missing)"
        )
    values = np.empty((n_frames, n_channels))
    for f, (line_no, text) in enumerate(data_lines[:n_frames]):
        row = text.split()
        if len(row) != n_channels:
            raise _fail(path, line_no, f"frame {f}: {len(row)} values, expected {n_channels} (truncated?)")
        try:
            values[f] = [float(v) for v in row]
        except ValueError as err:
            raise _fail(path, line_no, f"frame {f}: not a number ({err})") from err
    if not np.isfinite(values).all():
        bad = int(np.argmax(~np.isfinite(values).all(axis=1)))
        raise _fail(path, data_lines[bad][0], f"frame {bad}: NaN or inf channel value")
    return BvhData(joints, frame_time, values)


def forward_kinematics(bvh: BvhData, *, progress: bool = False) -> np.ndarray:
    """World positions (T, J, 3) of every joint (end sites included), in the file's units and axes."""
    t = bvh.values.shape[0]
    rot = np.empty((len(bvh.joints), t, 3, 3))
    pos = np.empty((len(bvh.joints), t, 3))
    for j, joint in enumerate(tqdm(bvh.joints, desc="BVH kinematics", disable=not progress, leave=False)):
        local_t = np.broadcast_to(joint.offset, (t, 3)).copy()
        rot_axes = "".join(_ROTATION_AXES[c] for c in joint.channels if c in _ROTATION_AXES)
        rot_cols = [joint.first_channel + k for k, c in enumerate(joint.channels) if c in _ROTATION_AXES]
        for k, c in enumerate(joint.channels):
            if c in _POSITION_AXES:
                local_t[:, _POSITION_AXES[c]] = bvh.values[:, joint.first_channel + k]
        local_r = (
            Rotation.from_euler(rot_axes, bvh.values[:, rot_cols], degrees=True).as_matrix()
            if rot_axes
            else np.broadcast_to(np.eye(3), (t, 3, 3))
        )
        if joint.parent < 0:
            rot[j], pos[j] = local_r, local_t
        else:
            rot[j] = rot[joint.parent] @ local_r
            pos[j] = pos[joint.parent] + np.einsum("tij,tj->ti", rot[joint.parent], local_t)
    return pos.transpose(1, 0, 2)


def read_bvh(path: str | os.PathLike, options: MocapOptions = MocapOptions(), *, progress: bool = False) -> HumanMotion:
    """Read a BVH file into a `HumanMotion` (units and up axis detected unless `options` set them)."""
    path = Path(path)
    bvh = parse_bvh(path)
    positions = forward_kinematics(bvh, progress=progress)
    names = [j.name for j in bvh.joints]
    joints, skeleton = map_skeleton(positions, names, options.skeleton, what=str(path))
    fps = options.fps or round(1.0 / bvh.frame_time, 2)  # "0.033333" means 30 fps
    return finish_motion(joints, fps=fps, source=f"{path} [bvh, skeleton={skeleton}]", options=options)
