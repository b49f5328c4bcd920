"""Reference clips for tracking: RobotMotion files, and a converter for peers' 29-DoF G1 reference files.

A peer reference `.npz` holds `joint_pos` (T, 7 + 29): root xyz, root quaternion wxyz, joints in the order of
its `joint_names`; `fps`. The converter keeps robot.JOINT_NAMES by name (the wrists are dropped) and raises
the root so the feet touch the floor.
"""

from __future__ import annotations

import glob
from pathlib import Path

import numpy as np

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.library.split import refuse_heldout
from vpa_drake.paths import models_dir
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.rl.config import EnvConfig
from vpa_drake.validation import check_real_array, check_robot_plausible, check_scalar, check_text, load_npz

PEER_LIFT_M = 0.0008  # the peer clip's soles sit 0.8 mm below the floor


def motion_from_g1_reference(path: str | Path, lift_m: float = PEER_LIFT_M) -> RobotMotion:
    """A peer's 29-DoF G1 reference `.npz` as a 23-DoF RobotMotion (wrist joints dropped by name)."""
    data = load_npz(path)
    missing = {"joint_pos", "joint_names", "fps"} - set(data)
    if missing:
        raise InputError(f"{path}: not a G1 reference file, missing arrays {sorted(missing)}")
    names = list(check_text(data["joint_names"], f"{path}: joint_names"))
    joint_pos = check_real_array(data["joint_pos"], f"{path}: joint_pos")
    fps = check_scalar(np.asarray(data["fps"]).ravel()[:1], f"{path}: fps")
    absent = [n for n in robot.JOINT_NAMES if n not in names]
    if absent:
        raise InputError(f"{path}: joint_names lack {absent}")
    if joint_pos.ndim != 2 or joint_pos.shape[1] != 7 + len(names):
        raise InputError(f"{path}: joint_pos must have shape (T, {7 + len(names)}), got {joint_pos.shape}")
    columns = [7 + names.index(n) for n in robot.JOINT_NAMES]
    qpos = np.concatenate([joint_pos[:, :7], joint_pos[:, columns]], axis=1)
    qpos[:, 2] += lift_m
    motion = RobotMotion.from_qpos(qpos, fps, source=str(path))
    check_robot_plausible(motion.qpos, str(path))
    return motion


def load_clip(path: str | Path) -> RobotMotion:
    """A RobotMotion file, or a peer G1 reference file (told apart by its arrays)."""
    names = set(load_npz(path))
    return motion_from_g1_reference(path) if "joint_pos" in names and "qpos" not in names else RobotMotion.load(path)


def resolve_clip_paths(patterns: list[str]) -> list[Path]:
    """Expand glob patterns; a pattern starting with "models/" is looked up in the installed models folder."""
    paths: list[Path] = []
    for pattern in patterns:
        if pattern.startswith("models/"):
            pattern = str(models_dir() / pattern.removeprefix("models/"))
        matches = sorted(glob.glob(str(Path(pattern).expanduser())))
        if not matches:
            raise InputError(f"no motion clip matches {pattern!r}")
        paths += [Path(m) for m in matches]
    return paths


def _clip_paths(patterns: list[str], library: str | Path) -> list[Path]:
    paths = resolve_clip_paths(patterns) if patterns else []
    if library:
        from vpa_drake.library.build import library_clips

        paths += library_clips(library, "train")
    return paths


def load_clips(patterns: list[str], library: str | Path = "") -> list[RobotMotion]:
    """Every clip matched by `patterns`, and the train split of the motion library in `library` ("" = none)."""
    paths = _clip_paths(patterns, library)
    if not paths:
        raise InputError("no motion clips: give env.motions patterns or an env.library")
    return [load_clip(p) for p in paths]


def load_training_clips(cfg: EnvConfig) -> tuple[list[RobotMotion], list[int]]:
    """The env's clips and each one's share group: the clips of each `cfg.shares` pattern (group 0, 1, ... in
    order), then those of `cfg.motions` and `cfg.library` not already loaded (group -1: the rest)."""
    grouped: dict[Path, int] = {}
    for group, pattern in enumerate(cfg.shares):
        for path in resolve_clip_paths([pattern]):
            grouped.setdefault(path.resolve(), group)
    # `shares` may hold a held-out clip on purpose (`vpa learn` adapts to the clip it is given); the recipe's own
    # motions may not (the library's clips are split by `library_clips` itself)
    refuse_heldout(resolve_clip_paths(cfg.motions) if cfg.motions else [], "env.motions")
    rest = [p for p in _clip_paths(cfg.motions, cfg.library) if p.resolve() not in grouped]
    paths = list(grouped) + rest
    if not paths:
        raise InputError("no motion clips: give env.motions patterns or an env.library")
    return [load_clip(p) for p in paths], list(grouped.values()) + [-1] * len(rest)
