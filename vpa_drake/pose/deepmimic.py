"""DeepMimic motion reader: the humanoid3d clips (JSON "Frames" of root pose and joint rotations) -> `HumanMotion`.

A DeepMimic file stores no positions, only the humanoid3d character's joint rotations; joint positions come
from forward kinematics on that character's link offsets (`HUMANOID3D`, metres, y up, x forward, z to the
body's right; DeepMimic's humanoid3d.txt, the same as pybullet's humanoid.urdf at its 0.25 scale). Each frame
row is: duration, root position (3), then per `HUMANOID3D` joint a quaternion (w, x, y, z) or, for knees and
elbows, one angle about z. Head and toe points are fixed in their links (`HUMANOID3D_POINTS`). The clips ship
with pybullet (`pybullet_data/data/motions`: walks, runs, kicks, dances, crawling, rolling, getting up).
"""

from __future__ import annotations

import json
import os
from dataclasses import replace
from pathlib import Path

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.pose.readers import MocapOptions, finish_motion, map_skeleton
from vpa_drake.pose.skeletons import SKELETONS
from vpa_drake.rotations import quat_to_matrix

# (joint, parent, offset from the parent joint in the parent's frame (m), rotation columns: 4 quaternion, 1 hinge)
HUMANOID3D: tuple[tuple[str, str | None, tuple[float, float, float], int], ...] = (
    ("root", None, (0.0, 0.0, 0.0), 4),
    ("chest", "root", (0.0, 0.236151, 0.0), 4),
    ("neck", "chest", (0.0, 0.223894, 0.0), 4),
    ("right_hip", "root", (0.0, 0.0, 0.084887), 4),
    ("right_knee", "right_hip", (0.0, -0.421546, 0.0), 1),
    ("right_ankle", "right_knee", (0.0, -0.40987, 0.0), 4),
    ("right_shoulder", "chest", (-0.02405, 0.2435, 0.18311), 4),
    ("right_elbow", "right_shoulder", (0.0, -0.274788, 0.0), 1),
    ("left_hip", "root", (0.0, 0.0, -0.084887), 4),
    ("left_knee", "left_hip", (0.0, -0.421546, 0.0), 1),
    ("left_ankle", "left_knee", (0.0, -0.40987, 0.0), 4),
    ("left_shoulder", "chest", (-0.02405, 0.2435, -0.18311), 4),
    ("left_elbow", "left_shoulder", (0.0, -0.274788, 0.0), 1),
)
# Points fixed in a joint's link: the wrists (fixed joints), the head centre and the ball of each foot
# (on the foot box's sole, 0.12 m ahead of the ankle).
HUMANOID3D_POINTS: tuple[tuple[str, str, tuple[float, float, float]], ...] = (
    ("head", "neck", (0.0, 0.15, 0.0)),
    ("right_wrist", "right_elbow", (0.0, -0.258947, 0.0)),
    ("left_wrist", "left_elbow", (0.0, -0.258947, 0.0)),
    ("right_toe", "right_ankle", (0.12, -0.055, 0.0)),
    ("left_toe", "left_ankle", (0.12, -0.055, 0.0)),
)
FRAME_COLUMNS = 4 + sum(columns for *_, columns in HUMANOID3D)  # duration, root position, rotations


def hinge_matrices(angle: np.ndarray) -> np.ndarray:
    """Angles (T,) about z -> rotation matrices (T, 3, 3)."""
    c, s, zero, one = np.cos(angle), np.sin(angle), np.zeros_like(angle), np.ones_like(angle)
    return np.stack([np.stack([c, -s, zero], -1), np.stack([s, c, zero], -1), np.stack([zero, zero, one], -1)], axis=1)


def humanoid3d_positions(frames: np.ndarray) -> tuple[np.ndarray, tuple[str, ...]]:
    """Frame rows (T, FRAME_COLUMNS) -> positions (T, N, 3) of the joints and points, and their names."""
    position = {"root": frames[:, 1:4]}
    rotation: dict[str, np.ndarray] = {}
    column = 4
    for name, parent, offset, columns in HUMANOID3D:
        values = frames[:, column : column + columns]
        column += columns
        local = quat_to_matrix(values) if columns == 4 else hinge_matrices(values[:, 0])
        if parent is None:
            rotation[name] = local
            continue
        position[name] = position[parent] + rotation[parent] @ np.asarray(offset)
        rotation[name] = rotation[parent] @ local
    for name, link, offset in HUMANOID3D_POINTS:
        position[name] = position[link] + rotation[link] @ np.asarray(offset)
    names = tuple(position)
    return np.stack([position[n] for n in names], axis=1), names


def _frames(path: Path) -> np.ndarray:
    """The validated frame rows of a DeepMimic file (T, FRAME_COLUMNS)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise InputError(f"{path}: not a DeepMimic motion file (JSON with 'Frames'): {err}") from err
    rows = data.get("Frames") if isinstance(data, dict) else None
    if not isinstance(rows, list) or not rows:
        raise InputError(f"{path}: a DeepMimic motion file needs a non-empty 'Frames' list")
    lengths = sorted({len(r) if isinstance(r, list) else -1 for r in rows})
    if lengths != [FRAME_COLUMNS]:
        raise InputError(
            f"{path}: every frame of a humanoid3d motion has {FRAME_COLUMNS} numbers; found lengths {lengths} "
            "(another character's motion, or a truncated file)"
        )
    try:
        frames = np.asarray(rows, dtype=float)
    except (TypeError, ValueError) as err:
        raise InputError(f"{path}: frames hold non-numbers ({err})") from err
    bad = ~np.isfinite(frames).all(axis=1)
    if bad.any():
        raise InputError(f"{path}: {int(bad.sum())} frame(s) hold NaN or inf (first: frame {int(np.argmax(bad))})")
    return frames


def read_deepmimic(
    path: str | os.PathLike, options: MocapOptions = MocapOptions(), *, progress: bool = False
) -> HumanMotion:
    """Read a DeepMimic humanoid3d motion (.txt) into a `HumanMotion` (y up, metres unless overridden)."""
    path = Path(path)
    frames = _frames(path)
    positions, names = humanoid3d_positions(frames)
    human, skeleton = map_skeleton(positions, names, options.skeleton or "deepmimic", what=str(path))
    durations = frames[:-1, 0][frames[:-1, 0] > 0]  # the last frame's duration is unused (often 0)
    fps = options.fps or (1.0 / float(np.median(durations)) if durations.size else SKELETONS[skeleton]["fps"])
    return finish_motion(
        human, fps=fps, source=f"{path} [deepmimic, skeleton={skeleton}]",
        options=replace(options, up_axis=options.up_axis or "y"), file_units="m", right_handed=True,
    )  # fmt: skip


def deepmimic_motions_dir() -> Path | None:
    """pybullet's folder of DeepMimic clips (`pybullet_data/data/motions`), or None where pybullet is absent."""
    try:
        import pybullet_data
    except ImportError:
        return None
    folder = Path(pybullet_data.getDataPath()) / "data" / "motions"
    return folder if folder.is_dir() else None
