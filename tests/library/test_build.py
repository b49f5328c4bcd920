"""`vpa library build` on a tiny library: two small shared mocap files (one train, one held out) and one catalogue
trial, retargeted by the real Drake IK. Deterministic from the seed, resumable after a kill with nothing
half-written, every clip described in the manifest, variants of train clips only."""

import dataclasses
import glob
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from vpa_drake.cli import LOG_DIR_ENV
from vpa_drake.errors import InputError
from vpa_drake.library.build import LibraryConfig, build_library, library_clips, plan_sources, read_manifest
from vpa_drake.library.checks import CHECKS_VERSION
from vpa_drake.library.sources import SHARED
from vpa_drake.library.split import HELDOUT, TRAIN, Split, load_split
from vpa_drake.pose.readers import read_motion
from vpa_drake.retarget.motion import RobotMotion

REPO = Path(__file__).resolve().parents[2]
# (folder under mocap/, file): a 1.2 s styled walk (train) and the 3 s Vicon walker (held out).
TRAIN_FILE, HELDOUT_FILE = ("bvh", "angry_13_000.bvh"), ("c3d", "Vicon_sub_labels_fullbody_walk.c3d")
TRAIN_NAME, HELDOUT_NAME, CATALOGUE_NAME = "mocap/angry_13_000", "mocap/Vicon_sub_labels_fullbody_walk", "jogging"
SOURCES = ("mocap/*", f"catalogue/{CATALOGUE_NAME}_*")
VARIANTS = {"~mirror": "mirror", "~x0.8": "speed 0.8", "~x1.2": "speed 1.2"}


@pytest.fixture(scope="module")
def data_dir(shared_data, tmp_path_factory) -> Path:
    """A data folder holding the two shared files alone."""
    folder = tmp_path_factory.mktemp("data")
    for sub, name in (TRAIN_FILE, HELDOUT_FILE):
        (folder / "mocap" / sub).mkdir(parents=True)
        shutil.copyfile(shared_data / "mocap" / sub / name, folder / "mocap" / sub / name)
    return folder


def tiny(data_dir: Path, seed: int = 0) -> LibraryConfig:
    """The tiny library's config: what `vpa library build --data D --catalogue-seeds 1 --source ...` makes."""
    return LibraryConfig(data_dir=data_dir, catalogue_seeds=1, seed=seed, sources=SOURCES)


@pytest.fixture(scope="module")
def library(data_dir, tmp_path_factory) -> Path:
    """The tiny library, built once, uninterrupted."""
    folder = tmp_path_factory.mktemp("built") / "library"
    manifest = build_library(folder, tiny(data_dir), progress=False)
    assert manifest == read_manifest(folder)
    return folder


def cli_build(folder: Path, data_dir: Path) -> list[str]:
    """The command line of the tiny library's build."""
    argv = ["library", "build", "--output", folder, "--data", data_dir, "--catalogue-seeds", "1", "--no-progress"]
    return [sys.executable, "-m", "vpa_drake.cli", *map(str, argv), *(a for s in SOURCES for a in ("--source", s))]


def same_arrays(a: Path, b: Path) -> bool:
    """Whether two clip files hold the same motion, bit for bit."""
    ma, mb = RobotMotion.load(a), RobotMotion.load(b)
    return ma.fps == mb.fps and all(
        np.array_equal(getattr(ma, k), getattr(mb, k)) for k in ("qpos", "qvel", "keypoints")
    )


def test_a_build_is_deterministic_from_its_seed(library, data_dir, tmp_path):
    again = build_library(tmp_path / "again", tiny(data_dir), progress=False)
    built = read_manifest(library)
    assert again == built  # clip names, sources, content hashes, checks: all of it
    for name, entry in built["clips"].items():
        assert same_arrays(library / "clips" / entry["file"], tmp_path / "again" / "clips" / entry["file"]), name

    other = dataclasses.replace(tiny(data_dir), seed=1, sources=(f"catalogue/{CATALOGUE_NAME}_*",))
    trials = build_library(tmp_path / "seed1", other, progress=False)["clips"]
    assert set(trials) == {f"catalogue/{CATALOGUE_NAME}_seed1{v}" for v in ("", *VARIANTS)}
    seed0 = RobotMotion.load(library / "clips" / built["clips"][f"catalogue/{CATALOGUE_NAME}_seed0"]["file"])
    seed1 = RobotMotion.load(tmp_path / "seed1" / "clips" / trials[f"catalogue/{CATALOGUE_NAME}_seed1"]["file"])
    assert seed0.qpos.shape != seed1.qpos.shape or not np.allclose(seed0.qpos, seed1.qpos, atol=1e-3)


def test_a_killed_build_resumes_keeping_its_finished_clips_and_leaves_nothing_half_written(library, data_dir, tmp_path):
    folder, env = tmp_path / "library", {**os.environ, LOG_DIR_ENV: str(tmp_path / "logs")}
    argv = cli_build(folder, data_dir)
    deadline = time.monotonic() + 300
    with open(tmp_path / "stderr", "wb") as stderr:
        # its own process group, killed whole: a process the build forked must not outlive the test
        child = subprocess.Popen(argv, cwd=REPO, env=env, stderr=stderr, start_new_session=True)
        try:
            # The manifest is written (atomically) after each source: wait until it lists the first one's clips.
            while not (folder / "manifest.json").is_file() or not read_manifest(folder)["clips"]:
                assert child.poll() is None, f"the build ended unkilled: {(tmp_path / 'stderr').read_text()}"
                assert time.monotonic() < deadline, "no clip written in 300 s"
                time.sleep(0.05)
        finally:
            os.killpg(child.pid, signal.SIGKILL)
            child.wait()
    full = read_manifest(library)["clips"]
    done = read_manifest(folder)["clips"]
    assert done and set(done) < set(full), "the kill came after the build had finished"

    # What a reader sees is complete: the manifest parses, its clips load, so does every visible clip file (the
    # glob of an env.motions pattern); the rest are hidden temporaries.
    visible = [p for p in folder.rglob("*") if not any(part.startswith(".") for part in p.relative_to(folder).parts)]
    assert {p.name for p in visible if p.parent == folder} == {"manifest.json", "clips"}
    for entry in done.values():
        assert (folder / "clips" / entry["file"]).is_file()
    for path in glob.glob(str(folder / "clips" / "*.npz")):
        RobotMotion.load(path)
    kept = {e["file"]: (folder / "clips" / e["file"]).stat().st_mtime_ns for e in done.values()}

    resumed = subprocess.run(argv, cwd=REPO, env=env, capture_output=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr.decode()
    assert read_manifest(folder) == read_manifest(library)
    assert {f: (folder / "clips" / f).stat().st_mtime_ns for f in kept} == kept  # not recomputed
    for entry in full.values():
        assert same_arrays(folder / "clips" / entry["file"], library / "clips" / entry["file"])


def test_the_manifest_describes_every_clip_and_only_train_clips_have_variants(library, data_dir):
    clips = read_manifest(library)["clips"]
    trial = f"catalogue/{CATALOGUE_NAME}_seed0"
    assert set(clips) == {HELDOUT_NAME} | {f"{n}{v}" for n in (TRAIN_NAME, trial) for v in ("", *VARIANTS)}
    split = load_split()
    for name, e in clips.items():
        original = name.split("~")[0]
        assert e["source"] == original and e["variant"] == (
            "original" if name == original else VARIANTS[name[len(original) :]]
        )
        assert e["split"] == split.of(e["group"]) == clips[original]["split"]
        clip = RobotMotion.load(library / "clips" / e["file"])
        assert (e["frames"], e["fps"]) == (clip.num_frames, clip.fps)
        assert e["duration_s"] == pytest.approx(clip.duration_s)
        assert e["ok"] == e["checks"]["ok"] == (not e["checks"]["reasons"]) and e["checks_version"] == CHECKS_VERSION
        assert e["checks"]["solved_fraction"] == pytest.approx(1 - e["failed_frames"] / e["frames"])
    for name, (sub, file) in ((TRAIN_NAME, TRAIN_FILE), (HELDOUT_NAME, HELDOUT_FILE)):
        e, path = clips[name], data_dir / "mocap" / sub / file
        group, licence = SHARED[path.stem]
        assert (e["kind"], e["source_file"], e["group"], e["licence"], e["real"]) == (
            "mocap",
            str(path),
            group,
            licence,
            True,
        )
        human = read_motion(path)
        assert e["duration_s"] == pytest.approx(human.num_frames / human.fps, abs=0.05)  # the whole file, at 50 fps
    assert clips[TRAIN_NAME]["split"] == TRAIN and clips[HELDOUT_NAME]["split"] == HELDOUT
    e = clips[trial]
    assert (e["kind"], e["source_file"], e["group"], e["real"], e["split"]) == (
        "catalogue",
        "",
        "catalogue",
        False,
        TRAIN,
    )
    # Variants: the mirror keeps the timing and differs; a speed variant keeps the frames and plays at speed x fps.
    for name in (TRAIN_NAME, trial):
        base = RobotMotion.load(library / "clips" / clips[name]["file"])
        mirror = RobotMotion.load(library / "clips" / clips[f"{name}~mirror"]["file"])
        assert mirror.num_frames == base.num_frames and not np.allclose(mirror.qpos, base.qpos)
        for speed in (0.8, 1.2):
            scaled = RobotMotion.load(library / "clips" / clips[f"{name}~x{speed:g}"]["file"])
            assert scaled.fps == pytest.approx(base.fps * speed) and np.allclose(scaled.qpos, base.qpos, atol=1e-12)


def test_training_gets_no_held_out_clip(library):
    clips = read_manifest(library)["clips"]
    groups = {e["file"]: e["group"] for e in clips.values()}
    train = library_clips(library, TRAIN, only_ok=False)
    assert train and not set(load_split().heldout_groups) & {groups[p.name] for p in train}
    assert {p.name for p in train} == {e["file"] for e in clips.values() if e["split"] == TRAIN}
    assert {p.name for p in library_clips(library, TRAIN)} == {
        e["file"] for e in clips.values() if e["split"] == TRAIN and e["ok"]
    }
    assert [p.name for p in library_clips(library, HELDOUT, only_ok=False)] == [clips[HELDOUT_NAME]["file"]]
    with pytest.raises(InputError, match="unknown split 'test'"):
        library_clips(library, "test")


def test_a_source_pattern_that_matches_nothing_is_refused_before_anything_is_written(data_dir, tmp_path):
    assert [s.name for s in plan_sources(tiny(data_dir))] == [
        TRAIN_NAME,
        HELDOUT_NAME,
        f"catalogue/{CATALOGUE_NAME}_seed0",
    ]
    with pytest.raises(InputError, match="no library source matches 'mocap/angry_13'"):
        build_library(tmp_path / "lib", dataclasses.replace(tiny(data_dir), sources=("mocap/angry_13",)))
    assert not (tmp_path / "lib").exists()


def test_a_library_built_before_its_group_was_held_out_gives_training_none_of_it(data_dir, tmp_path):
    folder = tmp_path / "library"
    config = dataclasses.replace(tiny(data_dir), sources=(HELDOUT_NAME,))
    before = build_library(folder, config, split=Split(), progress=False)["clips"]  # nothing held out back then
    assert {e["split"] for e in before.values()} == {TRAIN} and len(before) == 1 + len(VARIANTS)
    for split in (TRAIN, HELDOUT):
        with pytest.raises(InputError, match=rf"built under another split \({HELDOUT_NAME} is now heldout"):
            library_clips(folder, split)
    # The next build redoes that source under today's split: held out, its variants gone from manifest and disk.
    after = build_library(folder, config, progress=False)["clips"]
    assert set(after) == {HELDOUT_NAME} and after[HELDOUT_NAME]["split"] == HELDOUT
    assert [p.name for p in (folder / "clips").iterdir()] == [after[HELDOUT_NAME]["file"]]
    assert library_clips(folder, HELDOUT) == [folder / "clips" / after[HELDOUT_NAME]["file"]]
