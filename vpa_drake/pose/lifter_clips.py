"""Where the lifter's training poses come from, and what is held out of them.

The poses: windows of the real mocap clips under the given folders (resampled to the lifter's `fps`), of the
action catalogue's generated trials (`vpa_drake.actions`: squats, bends, lifts, carries), of the user's own
recordings if any, and procedurally composed poses (`synthetic_poses`: sitting, kneeling, squatting, reaching, arms
raised) on mocap torsos and bone lengths, each a fixed share of every batch (`PoseMixConfig`).
Held out: the last part of every mocap clip and, by file name (`held_out_clips`), whole clips, so that what a
new data source adds can be scored on clips of it that were never trained on; the own recordings' tails apart.
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HUMAN_JOINTS
from vpa_drake.pose.synthetic_poses import Donors, make_donors, synthetic_windows

if TYPE_CHECKING:
    from vpa_drake.pose.lifter_training import TrainLifterConfig


@dataclass(frozen=True)
class PoseMixConfig:
    """Where the training poses come from (fractions of every batch; the rest is real mocap)."""

    synthetic_fraction: float = 0.35
    action_fraction: float = 0.2
    moving_fraction: float = 0.5  # synthetic windows that move between two poses instead of holding one
    action_subjects: int = 3  # generated trials per catalogue action (one repetition each)
    donors_per_clip: int = 200  # upright mocap frames per clip lending torsos to the synthetic poses
    own_fraction: float = 0.3  # of every batch from the own recordings (`TrainLifterConfig.own_dirs`), if any

    def __post_init__(self) -> None:
        if not 0.0 <= self.own_fraction < 1.0:
            raise InputError(f"lifter training mix: own_fraction must be in [0, 1), got {self.own_fraction}")


@dataclass(frozen=True)
class TrainingPoses:
    """Everything a batch is drawn from: clips (mocap and actions) with sampling weights, and donors."""

    clips: list[np.ndarray]
    weights: np.ndarray
    donors: Donors | None = None
    synthetic_fraction: float = 0.0
    moving_fraction: float = 0.5


def load_clips(
    mocap_dirs: tuple[Path, ...], fps: float, min_frames: int
) -> tuple[list[np.ndarray], list[str], list[str]]:
    """Every readable human mocap file under each of `mocap_dirs` with at least `min_frames` frames once
    resampled to `fps`, but those of the motion library's held-out groups (models/library/split.yaml: no learned
    stage trains on them). Returns (clips, used, skipped)."""
    from vpa_drake.library.sources import SHARED
    from vpa_drake.library.split import HELDOUT, load_split
    from vpa_drake.pose.readers import MOCAP_KINDS, READERS, read_motion

    split = load_split()

    suffixes = tuple(ext for ext, (kind, _) in READERS.items() if kind in MOCAP_KINDS)
    missing = [str(d) for d in mocap_dirs if not Path(d).is_dir()]
    if missing:
        raise InputError(f"mocap folder(s) not found: {', '.join(missing)}")
    clips, used, skipped = [], [], []
    files = [sorted(p for p in Path(d).rglob("*") if p.suffix.lower() in suffixes) for d in mocap_dirs]
    for path in (p for folder in files for p in folder):
        if path.stem in SHARED and split.of(SHARED[path.stem][0]) == HELDOUT:
            skipped.append(f"{path}: held out (models/library/split.yaml)")
            continue
        try:
            clip = read_motion(path).resample(fps).joints
        except InputError as err:
            skipped.append(f"{path}: {err}")
            continue
        if len(clip) < min_frames:
            skipped.append(f"{path}: {len(clip)} frames at {fps:g} fps, shorter than a window ({min_frames})")
            continue
        clips.append(clip)
        used.append(str(path))
    if not clips:
        raise InputError(
            f"{', '.join(map(str, mocap_dirs)) or 'no mocap folder'}: no readable mocap clips ({', '.join(suffixes)}) "
            f"of at least {min_frames} frames found"
        )
    return clips, used, skipped


def action_clips(subjects: int, seed: int) -> list[np.ndarray]:
    """Generated trials of every catalogue action (parametric: the same on every machine), joints (T, 21, 3)."""
    from vpa_drake.actions import catalogue, trials

    return [m.joints.astype(np.float32) for name in catalogue().actions
            for m in trials(name, subjects=subjects, reps=1, seed=seed, real=False).values()]  # fmt: skip


def split_held_out_clips(
    clips: list[np.ndarray], used: list[str], patterns: tuple[str, ...]
) -> tuple[list[np.ndarray], list[np.ndarray], list[str]]:
    """(clips to train on, whole clips held out, `used` with the held-out ones marked): a clip is held out when its
    file name matches one of `patterns`; a pattern that matches nothing, or leaves nothing to train on, is an error."""
    names = [Path(u).name for u in used]
    for pattern in patterns:
        if not any(fnmatch.fnmatch(n, pattern) for n in names):
            raise InputError(f"held-out clip pattern {pattern!r} matches none of the {len(names)} mocap clips")
    held = [any(fnmatch.fnmatch(n, p) for p in patterns) for n in names]
    if all(held):
        raise InputError(f"held-out clip patterns {list(patterns)} leave no mocap clip to train on")
    marked = [f"{u} (held out)" if h else u for u, h in zip(used, held, strict=False)]
    return (
        [c for c, h in zip(clips, held, strict=False) if not h],
        [c for c, h in zip(clips, held, strict=False) if h],
        marked,
    )


def split_tails(clips: list[np.ndarray], fraction: float, window: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """(heads to train on, held-out tails): the last `fraction` of every clip (>= `window` frames) is held out,
    where that leaves a whole window beyond the head's last centre frame."""
    cut = [max(window, int(len(c) * (1 - fraction))) for c in clips]
    heads = [c[:n] for c, n in zip(clips, cut, strict=False)]
    tails = [c[n - window // 2 :] for c, n in zip(clips, cut, strict=False) if len(c) - n + window // 2 >= window]
    return heads, tails


def training_poses(
    config: TrainLifterConfig, rng: np.random.Generator
) -> tuple[TrainingPoses, dict[str, list[np.ndarray]], list[str], list[str]]:
    """The training poses (mocap heads, action trials, own recordings' heads, donors), the held-out clips
    ("mocap": every training clip's tail; "clips": the whole clips of `held_out_clips`, if any; "own": the own
    recordings' tails, if long enough), used, skipped."""
    window = config.lifter.receptive_field
    clips, used, skipped = load_clips(config.mocap_dirs, config.lifter.fps, window)
    clips, whole, used = split_held_out_clips(clips, used, config.held_out_clips)
    train, held = split_tails(clips, config.validation_fraction, window)  # every clip has >= window frames (load_clips)
    own_train, own_held = [], []
    if config.own_dirs:
        own, own_used, own_skipped = load_clips(config.own_dirs, config.lifter.fps, window)
        own_train, own_held = split_tails(own, config.validation_fraction, window)
        used, skipped = used + [f"{u} (own)" for u in own_used], skipped + own_skipped
    mix = config.mix
    actions = (
        [c for c in action_clips(mix.action_subjects, config.seed) if len(c) >= window]
        if mix.action_fraction > 0
        else []
    )
    action_share = mix.action_fraction / (1.0 - mix.synthetic_fraction) if actions else 0.0
    own_share = mix.own_fraction / (1.0 - mix.synthetic_fraction) if own_train else 0.0
    if action_share + own_share >= 1.0:
        raise InputError(
            f"lifter training mix: actions {mix.action_fraction} + own recordings {mix.own_fraction} "
            "leave no real mocap"
        )
    mocap_weights = np.sqrt([len(c) for c in train])
    own_weights = np.sqrt([len(c) for c in own_train])
    weights = np.concatenate([
        (1.0 - action_share - own_share) * mocap_weights / mocap_weights.sum(),
        np.full(len(actions), action_share / max(len(actions), 1)),
        own_share * own_weights / max(own_weights.sum(), 1.0),
    ])  # fmt: skip
    donors = make_donors(train, mix.donors_per_clip, rng) if mix.synthetic_fraction > 0 else None
    poses = TrainingPoses(train + actions + own_train, weights, donors, mix.synthetic_fraction, mix.moving_fraction)
    held_out = {
        "mocap": held or train,
        **({"clips": whole} if whole else {}),
        **({"own": own_held} if own_held else {}),
    }
    return poses, held_out, used + [f"vpa_drake.actions: {len(actions)} generated trials"], skipped


def pose_windows(poses: TrainingPoses, batch: int, window: int, rng: np.random.Generator) -> np.ndarray:
    """World windows (batch, window, 21, 3): random clip windows, and composed poses for a fraction."""
    synthetic = rng.random(batch) < (poses.synthetic_fraction if poses.donors is not None else 0.0)
    windows = np.empty((batch, window, len(HUMAN_JOINTS), 3))
    for b, k in zip(
        np.flatnonzero(~synthetic),
        rng.choice(len(poses.clips), size=int((~synthetic).sum()), p=poses.weights),
        strict=False,
    ):
        clip = poses.clips[k]
        start = rng.integers(0, len(clip) - window + 1)
        windows[b] = clip[start : start + window]
    if synthetic.any():
        windows[synthetic] = synthetic_windows(poses.donors, int(synthetic.sum()), window, poses.moving_fraction, rng)
    return windows
