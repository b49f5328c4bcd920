"""Every human clip the project can read: the construction action suite and the shared mocap files."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.pose.readers import MOCAP_KINDS, READERS

# Where the shared mocap sits relative to the working directory (the repo root) when no folder is given.
DEFAULT_MOCAP_DIR = Path("../shared/data/mocap")
MOCAP_EXTENSIONS = tuple(ext for ext, (kind, _) in READERS.items() if kind in MOCAP_KINDS)


def action_clips(suite_name: str = "eight", seed: int = 0) -> dict[str, Callable[[], HumanMotion]]:
    """Clip name ("eight/<action>") -> loader for each action of a suite of vpa_drake.actions."""
    from vpa_drake.actions import catalogue, make_action

    return {f"{suite_name}/{a}": (lambda a=a: make_action(a, seed)) for a in catalogue().suite(suite_name)}


def trial_clips(
    suite_name: str = "eight", subjects: int = 3, reps: int = 1, seed: int = 0
) -> dict[str, Callable[[], HumanMotion]]:
    """Clip name ("trials/<action>_s<subject>r<rep>") -> loader for extra sampled bodies/repetitions of each
    action (vpa_drake.actions.trials; more varied training pairs than the suite's one clip per action)."""
    from vpa_drake.actions import catalogue, trials

    out = {}
    for a in catalogue().suite(suite_name):
        for s in range(subjects):
            for r in range(reps):
                out[f"trials/{a}_s{s}r{r}"] = lambda a=a, s=s, r=r: trials(a, s + 1, r + 1, seed)[(s, r)]
    return out


def mocap_clips(folder: str | Path | None = None) -> dict[str, Callable[[], HumanMotion]]:
    """Clip name ("mocap/<stem>") -> loader for each mocap file (BVH, C3D, npz) under `folder`, recursively.

    `folder` None = ../shared/data/mocap if present (else no clips). Files that turn out not to be human
    motions (e.g. a robot reference npz) raise InputError when loaded; `load_clips` skips them.
    """
    from vpa_drake.pose.readers import read_motion

    root = Path(folder) if folder is not None else DEFAULT_MOCAP_DIR
    if not root.is_dir():
        if folder is not None:
            raise InputError(f"{root}: no such mocap folder")
        return {}
    files = sorted(p for p in root.rglob("*") if p.suffix.lower() in MOCAP_EXTENSIONS)
    return {f"mocap/{p.stem}": (lambda p=p: read_motion(p)) for p in files}


def load_clips(loaders: dict[str, Callable[[], HumanMotion]]) -> tuple[dict[str, HumanMotion], dict[str, str]]:
    """Load every clip; returns (name -> motion, name -> reason for the clips that could not be read)."""
    motions, skipped = {}, {}
    for name, load in loaders.items():
        try:
            motions[name] = load()
        except InputError as err:
            skipped[name] = str(err)
    return motions, skipped


def deepmimic_clips() -> dict[str, Callable[[], HumanMotion]]:
    """Clip name ("deepmimic/<stem>") -> loader for pybullet's DeepMimic clips that the motion library keeps."""
    from vpa_drake.library.sources import deepmimic_sources

    return {s.name: s.load for s in deepmimic_sources()}
