"""npz reader: a saved `HumanMotion`, or world joint positions with named joints (OMOMO, climb, SMPL...).

Named arrays: positions under one of `POSITION_KEYS` (T, N, 3) and `joint_names` (N,); the skeleton is
detected from the names (tables in `skeletons.py`). Frame rate: the `fps` option, else the file's `fps`
array, else the detected skeleton table's default (e.g. 120 fps for Motive-named files).
Units default to metres as stored; `units` overrides.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HUMAN_JOINTS, HumanMotion
from vpa_drake.pose.readers import MocapOptions, finish_motion, map_skeleton
from vpa_drake.pose.skeletons import SKELETONS
from vpa_drake.validation import check_real_array, check_scalar, check_text, load_npz

POSITION_KEYS = ("joint_positions", "joints", "positions", "keypoints3d")


def read_npz(path: str | os.PathLike, options: MocapOptions = MocapOptions(), *, progress: bool = False) -> HumanMotion:
    """Read a HumanMotion npz or a named joint-position npz into a `HumanMotion`."""
    path = Path(path)
    arrays = load_npz(path)
    names = check_text(arrays["joint_names"], f"{path}: joint_names") if "joint_names" in arrays else ()
    if "confidence" in arrays and names == HUMAN_JOINTS:
        return HumanMotion.load(path)
    key = next((k for k in POSITION_KEYS if k in arrays), None)
    if key is None or not names:
        raise InputError(
            f"{path}: expected joint positions (one of {list(POSITION_KEYS)}) and joint_names; "
            f"found arrays {sorted(arrays)}"
        )
    positions = check_real_array(arrays[key], f"{path}: {key}")
    if positions.ndim != 3 or positions.shape[2] != 3:
        raise InputError(f"{path}: {key} must have shape (T, N, 3), got {positions.shape}")
    if positions.shape[1] != len(names):
        raise InputError(
            f"{path}: wrong joint count: {key} has {positions.shape[1]} joints but joint_names has {len(names)}"
        )
    if positions.shape[0] == 0:
        raise InputError(f"{path}: {key} has no frames")
    bad = ~np.isfinite(positions).all(axis=2)
    if bad.any():
        frames, joints = np.nonzero(bad)
        raise InputError(
            f"{path}: {int(bad.any(axis=1).sum())} frame(s) hold NaN or inf positions "
            f"(first: frame {int(frames[0])}, joint {names[int(joints[0])]!r})"
        )
    human, skeleton = map_skeleton(positions, names, options.skeleton, what=str(path))
    fps = options.fps or (
        check_scalar(arrays["fps"], f"{path}: fps") if "fps" in arrays else SKELETONS[skeleton]["fps"]
    )
    return finish_motion(human, fps=fps, source=f"{path} [npz, skeleton={skeleton}]", options=options, file_units="m")
