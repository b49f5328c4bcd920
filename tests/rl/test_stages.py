"""The stages file: every committed policy's training history as data, checked against git and the policies."""

import io
import json
import shutil
import subprocess
from pathlib import Path

import pytest
import torch

from vpa_drake.errors import InputError
from vpa_drake.paths import models_dir
from vpa_drake.rl.stages import CHECKPOINT, load_stages, replay_commands

REPO = Path(__file__).resolve().parents[2]


def _has_history() -> bool:
    """A clone holding the stages' commits (not an sdist or a shallow clone)."""
    if shutil.which("git") is None or not (REPO / ".git").exists():
        return False
    first = load_stages().policies[0].stages[0].commit
    return subprocess.run(["git", "cat-file", "-e", first], cwd=REPO, capture_output=True).returncode == 0


GIT = _has_history()


def _checkpoint_at(commit: str, kind: str) -> dict:
    blob = subprocess.run(
        ["git", "show", f"{commit}:{CHECKPOINT.format(kind=kind)}"], cwd=REPO, capture_output=True, check=True
    ).stdout
    return torch.load(io.BytesIO(blob), weights_only=True, map_location="cpu")


def test_each_committed_policy_is_its_historys_last_stage():
    stages = load_stages()
    for history in stages.policies:
        path = models_dir() / history.policy
        if path.suffix != ".onnx":
            continue
        training = json.loads(path.with_suffix(".json").read_text())["training"]
        last = history.stages[-1]
        assert (training["iteration"], training["samples"]) == (last.last_iteration, last.samples), history.policy


@pytest.mark.skipif(not GIT, reason="needs the git history (a clone, not an sdist)")
def test_each_stage_ends_with_the_checkpoint_its_commit_holds():
    for history in load_stages().policies:
        for s in history.stages:
            ckpt = _checkpoint_at(s.commit, s.kind)
            assert (ckpt["kind"], ckpt["iteration"], ckpt["samples"]) == (s.kind, s.last_iteration, s.samples), s.name


def test_a_replay_resumes_the_start_stages_checkpoint_at_the_stages_own_commit():
    stages = load_stages()
    lines = replay_commands(stages, "t4_feet")
    assert lines[0].endswith(" b82e1e9") and any(line.startswith("git show 00f547c:") for line in lines)
    assert lines[-1].endswith("--resume --max-iterations 7201")


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("start: t1_eight", "start: t9_none"), "starts from 't9_none'"),
        (("first_iteration: 2508", "first_iteration: 2500"), "ended at 2508"),
        (("name: s2\n", "name: s1\n"), "named twice"),
        (("teacher: t1_eight", "teacher: s1"), "no earlier teacher"),
        (("samples: 15409152", "sampels: 15409152"), "sampels"),
    ],
)
def test_a_broken_history_is_an_error_naming_the_stage(tmp_path, edit, message):
    from vpa_drake.paths import systems_dir

    text = (systems_dir() / "training/stages.yaml").read_text()
    assert edit[0] in text
    (tmp_path / "stages.yaml").write_text(text.replace(edit[0], edit[1], 1))
    with pytest.raises(InputError, match=message):
        load_stages(tmp_path / "stages.yaml")
