"""Every motion source the library draws on, with its licence and subject group: the shared mocap and videos,
pybullet's DeepMimic clips, and the action catalogue generated with many seeds.

A `Source` is one source file (or one generated trial) and knows how to load itself as a HumanMotion. Its `group`
is the subject (or recording set) the split holds out as a whole (models/library/split.yaml).
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from vpa_drake.pose.motion import HumanMotion

# Shared files (by file stem): (group, licence). Groups put one subject's or one lab's files together.
SHARED: dict[str, tuple[str, str]] = {
    "131_01": ("cmu_131", "CMU mocap: free for research and commercial use, not for resale"),
    "131_02": ("cmu_131", "CMU mocap: free for research and commercial use, not for resale"),
    "neutral_01_000": ("styled_walks", "CMU skeleton styled walks; test and research use"),
    "depressed_13_000": ("styled_walks", "CMU skeleton styled walks; test and research use"),
    "old_13_000": ("styled_walks", "CMU skeleton styled walks; test and research use"),
    "angry_13_000": ("styled_walks", "CMU skeleton styled walks; test and research use"),
    "strutting_01_000": ("styled_walks", "CMU skeleton styled walks; test and research use"),
    "walk_meredith": ("meredith", "no licence stated; test use only"),
    "crouch_mocapbank": ("mocapbank", "MocapBank; test use only"),
    "MAC_Walk1": ("motion_analysis", "C3D.org public sample; test use only"),
    "MAC_Sample_Jump2": ("motion_analysis", "C3D.org public sample; test use only"),
    "Vicon_sub_labels_fullbody_walk": ("vicon_matt", "C3D.org public sample; test use only"),
    "sub3_largebox_003": ("omomo_sub3", "OMOMO via holosoma-retargeting (Apache-2.0 package; OMOMO's terms may apply)"),
    "mocap_climb_seq_0_f900-3700": ("climb", "research data; test use only"),
    "mocap_climb_seq_1_f0-2422": ("climb", "research data; test use only"),
    "mocap_climb_seq_2_f100-3110": ("climb", "research data; test use only"),
}
# Shared mocap that is not a human recording (a peer's robot retargeting): not a library source; each names the
# human recording it was made from, whose group (and split) it shares.
NOT_HUMAN = {"sub3_largebox_003_g1_reference": "sub3_largebox_003"}
# DeepMimic clips a G1 cannot or should not do (flips, rolling on the ground, crawling, getting up from lying).
DEEPMIMIC_LEFT_OUT = ("backflip", "cartwheel", "crawl", "roll", "getup_facedown", "getup_faceup")
DEEPMIMIC_LICENCE = "pybullet_data (zlib); DeepMimic's humanoid3d motions"
VIDEO_LICENCES = {
    "sports2d_walk_jump": "BSD-3 (Sports2D demo)",
    "walk_side_whitebg": "no licence stated; test use only",
}


def shared_group(path: str | Path) -> str:
    """The subject group of a shared motion file, or of a file made from one (a peer's retargeting of it)."""
    stem = Path(path).stem
    stem = NOT_HUMAN.get(stem, stem)
    return SHARED.get(stem, (f"file_{stem}", ""))[0]


@dataclass(frozen=True)
class Source:
    """One library source: a file or a generated trial.

    Attributes:
        name: The clip name in the library ("<kind>/<stem>").
        kind: "mocap", "deepmimic", "video" (recorded people) or "catalogue" (generated).
        group: The subject group the split holds out as a whole.
        licence: Its licence, as the data README states it.
        file: The source file ("" for a generated trial).
        load: Reads (or generates) the HumanMotion.
    """

    name: str
    kind: str
    group: str
    licence: str
    file: str
    load: Callable[[], HumanMotion] = field(compare=False, repr=False)

    @property
    def real(self) -> bool:
        """Recorded from a person (not generated)."""
        return self.kind != "catalogue"

    def content_hash(self, retargeter: str = "") -> str:
        """SHA-1 of the source file (or of the generator's name and parameters) and of `retargeter` (what made the
        clip: the IK's version and config): a rebuilt library redoes a clip only when either changed."""
        digest = hashlib.sha1((self.name + retargeter).encode())
        if self.file:
            digest.update(Path(self.file).read_bytes())
        return digest.hexdigest()


def shared_sources(data_dir: Path) -> list[Source]:
    """The shared mocap (BVH, C3D, npz) and videos under `data_dir` (../shared/data), where present."""
    from vpa_drake.pose.readers import read_motion
    from vpa_drake.retarget.clips import MOCAP_EXTENSIONS

    out = []
    mocap = data_dir / "mocap"
    for path in sorted(p for p in mocap.rglob("*") if p.suffix.lower() in MOCAP_EXTENSIONS) if mocap.is_dir() else []:
        if path.stem in NOT_HUMAN:
            continue
        group, licence = shared_group(path), SHARED.get(path.stem, ("", "unknown; test use only"))[1]
        out.append(Source(f"mocap/{path.stem}", "mocap", group, licence, str(path), lambda p=path: read_motion(p)))
    video = data_dir / "video"
    for path in sorted(video.glob("*.mp4")) if video.is_dir() else []:
        out.append(
            Source(
                f"video/{path.stem}",
                "video",
                "video",
                VIDEO_LICENCES.get(path.stem, "test use only"),
                str(path),
                lambda p=path: read_motion(p, progress=False),
            )
        )
    return out


def deepmimic_sources() -> list[Source]:
    """pybullet's DeepMimic humanoid3d clips, without the ones a G1 should not do."""
    from vpa_drake.pose.deepmimic import deepmimic_motions_dir
    from vpa_drake.pose.readers import read_motion

    folder = deepmimic_motions_dir()
    if folder is None:
        return []
    out = []
    for path in sorted(folder.glob("humanoid3d_*.txt")):
        stem = path.stem.removeprefix("humanoid3d_")
        if stem in DEEPMIMIC_LEFT_OUT:
            continue
        out.append(
            Source(
                f"deepmimic/{stem}",
                "deepmimic",
                "deepmimic",
                DEEPMIMIC_LICENCE,
                str(path),
                lambda p=path: read_motion(p, kind="deepmimic"),
            )
        )
    return out


def catalogue_sources(seeds: int, first_seed: int = 0) -> list[Source]:
    """Every catalogue action generated with `seeds` seeds (each draws a body, pace, duration, load side, phase and
    posture jitter), parametric so that every machine makes the same clips."""
    from vpa_drake.actions import catalogue, make_action

    names = sorted(catalogue().actions)
    return [
        Source(
            f"catalogue/{action}_seed{seed}",
            "catalogue",
            "catalogue",
            "project-authored (parametric)",
            "",
            lambda a=action, s=seed: make_action(a, s, real=False),
        )
        for action in names
        for seed in range(first_seed, first_seed + seeds)
    ]
