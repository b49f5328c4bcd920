"""Training pairs (human pose, IK robot pose) from every readable clip, and the seeded clip-level splits."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.retarget.features import canonical_human, canonical_robot
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.robots import G1, RobotSpec


@dataclass(frozen=True)
class PairSet:
    """Frame-aligned pairs, all in canonical body frames.

    Attributes:
        bones: (N, 20, 3) human unit bone directions (the network input).
        human_keypoints: (N, 14, 3) the human's 14 matched keypoints (m, human scale; for BAE).
        robot_keypoints: (N, 14, 3) IK robot keypoints (m).
        joints: (N, J) IK joint angles (rad).
        tilt: (N, 2) IK pelvis roll, pitch (rad).
        clip: (N,) clip index into `clips`.
        clips: Clip names.
    """

    bones: np.ndarray
    human_keypoints: np.ndarray
    robot_keypoints: np.ndarray
    joints: np.ndarray
    tilt: np.ndarray
    clip: np.ndarray
    clips: tuple[str, ...]

    def subset(self, names) -> PairSet:
        """The pairs of the named clips (clip indices kept)."""
        keep = np.isin(self.clip, [self.clips.index(n) for n in names])
        return PairSet(
            self.bones[keep],
            self.human_keypoints[keep],
            self.robot_keypoints[keep],
            self.joints[keep],
            self.tilt[keep],
            self.clip[keep],
            self.clips,
        )

    def __len__(self) -> int:
        return len(self.clip)


def ground_truth(name: str, human: HumanMotion, folder: Path, fps: float, spec: RobotSpec = G1) -> RobotMotion:
    """The robot's IK RobotMotion of a clip from `folder/<name>.npz`, solved (and saved there) if absent or stale
    (another frame count or rate, or solved by another version of the IK)."""
    from vpa_drake.retarget.ik import IKConfig, IKRetargeter, is_current_ik

    path = folder / f"{name}.npz"
    expected = human.resample(fps).num_frames
    if path.is_file():
        motion = RobotMotion.load(path, spec)
        if is_current_ik(motion) and motion.num_frames == expected and np.isclose(motion.fps, fps):
            return motion
    motion, _ = IKRetargeter(IKConfig(fps=fps), spec).retarget(human, progress=True)
    motion.save(path)
    return motion


def build_pairs(humans: dict[str, HumanMotion], robots: dict[str, RobotMotion], fps: float) -> PairSet:
    """Pairs from clips (same names in both dicts; humans are resampled to `fps` to match the robots)."""
    parts = []
    names = tuple(sorted(humans))
    for i, name in enumerate(tqdm(names, desc="pairs", unit="clip", leave=False)):
        human = humans[name].resample(fps)
        motion = robots[name]
        if motion.num_frames != human.num_frames:
            raise InputError(f"{name}: {human.num_frames} human frames but {motion.num_frames} robot frames")
        bones, hkp = canonical_human(human.joints, motion.robot)
        rkp, tilt = canonical_robot(motion.qpos, motion.keypoints)
        parts.append((bones, hkp, rkp, motion.joint_positions, tilt, np.full(len(bones), i)))
    arrays = [
        np.concatenate(a).astype(np.float32 if k < 5 else np.int64) for k, a in enumerate(zip(*parts, strict=False))
    ]
    return PairSet(*arrays, clips=names)


@dataclass(frozen=True)
class Split:
    """A clip-level split: held-out test clips (the library's held-out groups) and 5 cross-validation folds of the
    rest."""

    test: tuple[str, ...]
    train: tuple[str, ...]
    folds: tuple[tuple[str, ...], ...]


def clip_group(name: str) -> str:
    """The library's subject group of a retargeting clip ("mocap/<stem>", "deepmimic/<stem>", generated ones)."""
    from vpa_drake.library.sources import shared_group

    kind, _, stem = name.partition("/")
    if kind == "mocap":
        return shared_group(stem)
    return "deepmimic" if kind == "deepmimic" else "catalogue"


def split_clips(names, seed: int, folds: int = 5) -> Split:
    """The committed library split (models/library/split.yaml): clips of held-out groups are the test set, never
    trained on; the rest, shuffled with `seed`, form `folds` cross-validation folds."""
    from vpa_drake.library.split import HELDOUT, load_split

    split = load_split()
    names = sorted(names)
    test = [n for n in names if split.of(clip_group(n)) == HELDOUT]
    rest = [n for n in names if n not in test]
    if not test or len(rest) < folds:
        raise InputError(f"need held-out clips and at least {folds} training clips, got {len(test)} and {len(rest)}")
    rest = [rest[i] for i in np.random.default_rng(seed).permutation(len(rest))]
    return Split(tuple(test), tuple(sorted(rest)), tuple(tuple(sorted(rest[k::folds])) for k in range(folds)))


def add_mirrors(humans: dict[str, HumanMotion], robots: dict[str, RobotMotion]) -> None:
    """Add the mirrored copy of every clip (named `<name>~mirror`) to both dicts, in place."""
    from vpa_drake.retarget.mirror import MIRROR_SUFFIX, mirror_human, mirror_robot

    for name in [n for n in humans if not n.endswith(MIRROR_SUFFIX)]:
        humans[name + MIRROR_SUFFIX] = mirror_human(humans[name])
        robots[name + MIRROR_SUFFIX] = mirror_robot(robots[name])


def with_mirrors(names) -> tuple[str, ...]:
    """Clip names plus their mirrored copies' names."""
    from vpa_drake.retarget.mirror import MIRROR_SUFFIX

    return (*names, *(n + MIRROR_SUFFIX for n in names))


def clip_loaders(*, mocap: Path | None, suite: str, trial_subjects: int, seed: int, use_mocap: bool = True) -> dict:
    """Clip name -> loader of every clip `collect_clips` reads (nothing is read yet)."""
    from vpa_drake.retarget.clips import action_clips, deepmimic_clips, mocap_clips, trial_clips

    loaders = {}
    if suite:
        loaders |= action_clips(suite, seed)
        if trial_subjects:
            loaders |= trial_clips(suite, trial_subjects, 1, seed)
    if use_mocap:
        loaders |= mocap_clips(mocap)
        loaders |= deepmimic_clips()
    return loaders


def collect_clips(
    motions: Path,
    *,
    mocap: Path | None = None,
    suite: str = "eight",
    trial_subjects: int = 3,
    seed: int = 0,
    fps: float = G1.control_rate_hz,
    use_mocap: bool = True,
    spec: RobotSpec = G1,
) -> tuple[dict[str, HumanMotion], dict[str, RobotMotion], dict[str, str]]:
    """Every readable clip (suite actions, their sampled trials, shared mocap) with its IK ground truth for the
    robot `spec` from `motions/<name>.npz` (solved and cached there where missing). Returns humans, robots,
    skipped clips."""
    from vpa_drake.retarget.clips import load_clips

    loaders = clip_loaders(mocap=mocap, suite=suite, trial_subjects=trial_subjects, seed=seed, use_mocap=use_mocap)
    humans, skipped = load_clips(loaders)
    robots = {}
    for name, human in tqdm(humans.items(), desc="ground truth", unit="clip"):
        robots[name] = ground_truth(name, human, Path(motions), fps, spec=spec)
    return humans, robots, skipped
