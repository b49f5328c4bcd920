"""`vpa library build`: every motion on this machine, retargeted to the G1 by the Drake IK, checked, described.

Output folder: `clips/<name>.npz` (RobotMotion, 50 fps) and `manifest.json` (one entry per clip: source file,
kind, licence, subject group, split, variant, duration, content hash, checks). Deterministic from the seed (the
catalogue's trials); resumable: a clip whose entry and file exist with the same source hash is kept, and the
manifest is rewritten (atomically) after every source, so a kill loses at most the source in progress and leaves
nothing half-written. A source is redone whole when its content hash or its split changed (split.yaml held its
group out since the last build); clips it no longer makes are removed. Train-split clips also get variants:
mirrored left-right and played at 0.8x and 1.2x speed (derived from the retargeted clip: no second IK solve).
Held-out clips get none: they are for scoring.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from fnmatch import fnmatchcase
from pathlib import Path

from tqdm import tqdm

from vpa_drake.errors import InputError
from vpa_drake.fileio import write_json_atomic
from vpa_drake.library.sources import Source, catalogue_sources, deepmimic_sources, shared_sources
from vpa_drake.library.split import HELDOUT, SPLIT_FILE, TRAIN, Split, load_split
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.retarget.motion import RobotMotion

MANIFEST = "manifest.json"
FORMAT = "vpa-drake-library/1"
# Playback speeds of the time-scaled variants.
SPEEDS = (0.8, 1.2)
# A video stretch that shows a person must last this long to become a clip (s).
MIN_VIDEO_STRETCH_S = 1.0


@dataclass(frozen=True)
class LibraryConfig:
    """What a library build draws on.

    Attributes:
        data_dir: The shared data folder (../shared/data); absent = no shared mocap or videos.
        catalogue_seeds: Trials per catalogue action (each seed draws body, pace, duration, load side, phase).
        seed: The first catalogue seed (one seed drives every generated clip).
        deepmimic: Include pybullet's DeepMimic clips.
        videos: Include the shared videos (through `vpa pose`; held out).
        fps: Retargeting rate.
        sources: Build only the sources whose name ("mocap/131_01", "catalogue/jogging_seed0") matches one of these
            shell patterns (empty: every source); clips of other sources already in the folder stay.
    """

    data_dir: Path | None = Path("../shared/data")
    catalogue_seeds: int = 4
    seed: int = 0
    deepmimic: bool = True
    videos: bool = True
    fps: float = 50.0
    sources: tuple[str, ...] = ()


def clip_file(name: str) -> str:
    """The clip's file under clips/ (names hold "/" and "~")."""
    return name.replace("/", "__").replace("~", "--") + ".npz"


def plan_sources(config: LibraryConfig) -> list[Source]:
    """Every source of a build (those `config.sources` names), in a fixed order."""
    sources = []
    if config.data_dir is not None and Path(config.data_dir).is_dir():
        sources += [s for s in shared_sources(Path(config.data_dir)) if config.videos or s.kind != "video"]
    if config.deepmimic:
        sources += deepmimic_sources()
    sources += catalogue_sources(config.catalogue_seeds, config.seed)
    if config.sources:
        unmatched = [p for p in config.sources if not any(fnmatchcase(s.name, p) for s in sources)]
        if unmatched:
            named = ", ".join(map(repr, unmatched))
            raise InputError(f"no library source matches {named} (sources are named like mocap/131_01, deepmimic/walk)")
        sources = [s for s in sources if any(fnmatchcase(s.name, p) for p in config.sources)]
    return sources


def read_manifest(folder: Path) -> dict:
    """The library's manifest (empty for a new folder)."""
    path = folder / MANIFEST
    if not path.is_file():
        return {"format": FORMAT, "clips": {}}
    try:
        manifest = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise InputError(f"{path}: not a library manifest ({err})") from None
    if manifest.get("format") != FORMAT:
        raise InputError(f"{path}: not a {FORMAT} manifest")
    return manifest


def _stretches(source: Source, human: HumanMotion) -> dict[str, HumanMotion]:
    """A video's stretches that show a person (>= MIN_VIDEO_STRETCH_S), as `<name>_part<k>`; mocap whole."""
    if source.kind != "video":
        return {source.name: human}
    spans = human.person_spans(min_s=MIN_VIDEO_STRETCH_S)
    if spans == [(0, human.num_frames)]:
        return {source.name: human}
    return {f"{source.name}_part{k}": human.frames(a, b) for k, (a, b) in enumerate(spans, start=1)}


def _variants(name: str, motion: RobotMotion) -> dict[str, tuple[str, RobotMotion]]:
    """Mirrored and time-scaled copies of a retargeted clip: name -> (variant, motion)."""
    from vpa_drake.retarget.mirror import MIRROR_SUFFIX, mirror_robot

    out = {f"{name}{MIRROR_SUFFIX}": ("mirror", mirror_robot(motion))}
    for speed in SPEEDS:
        scaled = RobotMotion.from_qpos(motion.qpos, motion.fps * speed, source=f"{motion.source} at {speed}x speed")
        out[f"{name}~x{speed:g}"] = (f"speed {speed:g}", scaled)
    return out


def build_library(
    output: str | Path, config: LibraryConfig = LibraryConfig(), *, split: Split | None = None, progress: bool = True
) -> dict:
    """Build (or resume building) the library in `output`; returns the manifest."""
    from vpa_drake.library.checks import CHECKS_VERSION, check_clip
    from vpa_drake.retarget.ik import IK_VERSION, IKConfig, IKRetargeter
    from vpa_drake.sim.self_collision import checker as self_collision

    sources = plan_sources(config)
    output = Path(output)
    (output / "clips").mkdir(parents=True, exist_ok=True)
    split = split or load_split()
    manifest = read_manifest(output)
    clips: dict = manifest["clips"]
    manifest["config"] = json.loads(json.dumps(vars(config), default=str))  # as written: paths as text, lists
    ik_config = IKConfig(fps=config.fps)
    ik = IKRetargeter(ik_config)
    retargeter = f"ik {IK_VERSION} {ik_config}"
    checker = self_collision()  # the one the retargeters use (built once)
    skipped: dict[str, str] = manifest.setdefault("skipped", {})
    stale = [e for e in clips.values() if e.get("checks_version") != CHECKS_VERSION]
    for entry in tqdm(stale, desc="re-check", unit="clip", disable=not progress or not stale):
        clip = RobotMotion.load(output / "clips" / entry["file"])
        checks = check_clip(
            clip, failed_frames=entry.get("failed_frames", 0), self_collision_m=checker.depth(clip.qpos)
        )
        entry.update(checks=checks.to_dict(), ok=checks.ok, checks_version=CHECKS_VERSION)
    if stale:
        write_json_atomic(output / MANIFEST, manifest)
    for source in tqdm(sources, desc="library", unit="source", disable=not progress):
        digest, clip_split = source.content_hash(retargeter), split.of(source.group)
        done = {n: e for n, e in clips.items() if e["source"] == source.name}
        if done and all(
            e["content_hash"] == digest and e["split"] == clip_split and (output / "clips" / e["file"]).is_file()
            for e in done.values()
        ):
            continue
        try:
            human = source.load()
        except InputError as err:
            skipped[source.name] = str(err)
            write_json_atomic(output / MANIFEST, manifest)
            continue
        for name in done:  # redone whole: a clip it no longer makes (a variant of a now held-out source) goes
            del clips[name]
        for name, part in _stretches(source, human).items():
            motion, report = ik.retarget(part)
            entries = {name: ("original", motion, len(report.failed_frames))}
            if clip_split == TRAIN:
                entries |= {n: (v, m, len(report.failed_frames)) for n, (v, m) in _variants(name, motion).items()}
            for clip_name, (variant, clip, failed) in entries.items():
                checks = check_clip(clip, failed_frames=failed, self_collision_m=checker.depth(clip.qpos))
                clip.save(output / "clips" / clip_file(clip_name))
                clips[clip_name] = {
                    "source": source.name,
                    "kind": source.kind,
                    "group": source.group,
                    "licence": source.licence,
                    "file": clip_file(clip_name),
                    "source_file": source.file,
                    "split": clip_split,
                    "variant": variant,
                    "real": source.real,
                    "frames": clip.num_frames,
                    "fps": clip.fps,
                    "duration_s": clip.duration_s,
                    "content_hash": digest,
                    "failed_frames": failed,
                    "checks": checks.to_dict(),
                    "ok": checks.ok,
                    "checks_version": CHECKS_VERSION,
                }
        skipped.pop(source.name, None)
        write_json_atomic(output / MANIFEST, manifest)
        for name in done.keys() - clips.keys():
            (output / "clips" / done[name]["file"]).unlink(missing_ok=True)
    write_json_atomic(output / MANIFEST, manifest)
    return manifest


def library_clips(folder: str | Path, split: str, *, only_ok: bool = True, originals: bool = False) -> list[Path]:
    """The clip files of one split ("train" or "heldout") of a built library. A library whose clips were split
    otherwise than the committed split says (built before a group was held out) is refused: it would give training
    held-out clips."""
    if split not in (TRAIN, HELDOUT):
        raise InputError(f"unknown split {split!r}; choose {TRAIN} or {HELDOUT}")
    folder = Path(folder)
    entries = read_manifest(folder)["clips"]
    if not entries:
        raise InputError(f"{folder}: no library here; build one with `vpa library build --output {folder}`")
    committed = load_split()
    moved = [(n, committed.of(e["group"])) for n, e in entries.items() if e["split"] != committed.of(e["group"])]
    if moved:
        raise InputError(
            f"{folder}: built under another split ({moved[0][0]} is now {moved[0][1]} in {SPLIT_FILE}, "
            f"{len(moved)} clips in all); `vpa library build --output {folder}` redoes them"
        )
    return [
        folder / "clips" / e["file"]
        for e in entries.values()
        if e["split"] == split and (e["ok"] or not only_ok) and (e["variant"] == "original" or not originals)
    ]
