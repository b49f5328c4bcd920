"""`vpa learn` on short clips with tiny budgets (real pose reading, retargeting network, MuJoCo training, Drake):
stop at pass, SIGTERM then --resume, stop at the budget, the adapted policy's metadata, the report, reuse, errors.

The tests assert what the command does (its stops, files, metadata and budget), not that seconds of training learn.
"""

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from vpa_drake.actions import make_action
from vpa_drake.cli import main
from vpa_drake.errors import InputError
from vpa_drake.learn import LearnConfig, learn
from vpa_drake.paths import models_dir
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.rl.export import load_policy

REPO = Path(__file__).resolve().parents[1]


def tiny_config(folder: Path) -> Path:
    """Rounds of a few seconds on 8 envs; the replay and the regression set are short clips."""
    pipe = RobotMotion.load(models_dir() / "motions/eight/pipe_carry.npz")
    short = RobotMotion.from_qpos(pipe.qpos[:60], pipe.fps, source="pipe_carry, first 1.2 s")
    short.save(folder / "regression" / "pipe_start.npz")
    path = folder / "learn.yaml"
    path.write_text(f"""teacher_s: 6.0
student_s: 4.0
min_round_fraction: 0.25
teacher_envs: 8
student_envs: 8
replay: ["{folder / 'regression' / 'pipe_start.npz'}"]
regression: ["{folder / 'regression' / '*.npz'}"]
""")
    return path


def short_clip(folder: Path, action: str, seconds: float) -> Path:
    """A generated human motion (no shared data), its first `seconds`."""
    human = make_action(action, seed=1, real=False)
    path = folder / f"{action}_short.npz"
    human.frames(0, int(seconds * human.fps)).save(path)
    return path


@pytest.fixture(scope="module")
def setup(tmp_path_factory) -> dict:
    folder = tmp_path_factory.mktemp("learn")
    strict = folder / "strict_gate.yaml"
    strict.write_text("max_mpjpe_mm: 5.0\n")  # no policy tracks within 5 mm: the clip fails until the budget
    return {"folder": folder, "config": tiny_config(folder), "strict_gate": strict,
            "clip": short_clip(folder, "pipe_carry", 2.0)}


def _learn_command(setup: dict, out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "vpa_drake.cli", "learn", str(setup["clip"]), "--output", str(out),
            "--learn-config", str(setup["config"]), "--gate", str(setup["strict_gate"]), "--no-library", *extra]


def budget_after(state: dict, training_s: float) -> float:
    """A budget (min) that leaves about `training_s` of training beyond what `state` spent and set aside: the tests
    then run a round or two whatever the machine's speed."""
    reserved = state["clip_verify_s"] + state["regression_verify_s"] + state["phase_overhead_s"]
    return (state["spent_s"] + reserved + training_s) / 60


@pytest.fixture(scope="module")
def interrupted_then_resumed(setup) -> dict:
    """A learn stopped by SIGTERM during its first teacher phase, its state at that point, then resumed with a budget
    for about 15 s more of training."""
    out = setup["folder"] / "out"
    proc = subprocess.Popen(_learn_command(setup, out, "--budget-min", "30"), cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    progress = out / "learn" / "teacher" / "progress.jsonl"
    deadline = time.monotonic() + 1800  # a guard against a hang, not a timing
    try:
        while not (progress.is_file() and progress.read_text().strip()) and proc.poll() is None:
            assert time.monotonic() < deadline, "the learn never started training"
            time.sleep(0.2)
        assert proc.poll() is None, f"the learn ended before it trained: {proc.communicate()[1][-2000:]}"
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=1800)
    finally:
        if proc.poll() is None:
            proc.kill()
    snapshot = {"returncode": proc.returncode, "stderr": stderr,
                "state": json.loads((out / "learn" / "state.json").read_text()),
                "policy_existed": (out / "policy").exists()}
    with pytest.raises(InputError, match="--resume"):  # an interrupted learn is not silently restarted
        learn(setup["clip"], out, config=_config(setup), gate=_gate(setup), library="")
    report = learn(setup["clip"], out, config=_config(setup), gate=_gate(setup), library="", resume=True,
                   budget_min=budget_after(snapshot["state"], 15.0))
    return {"out": out, "interrupted": snapshot, "report": report}


def _config(setup) -> LearnConfig:
    from vpa_drake.learn import load_learn_config

    return load_learn_config(setup["config"])


def _gate(setup):
    from vpa_drake.gate import load_gate

    return load_gate(setup["strict_gate"])


def test_sigterm_saves_a_resumable_state_and_leaves_no_policy(interrupted_then_resumed):
    snap = interrupted_then_resumed["interrupted"]
    assert snap["returncode"] == 128 + signal.SIGTERM, snap["stderr"]
    assert "--resume" in snap["stderr"]
    assert snap["state"]["status"] == "interrupted" and snap["state"]["rounds"] == 0
    assert snap["state"]["teacher_samples"] > 0  # the teacher checkpointed what it had trained
    assert not snap["policy_existed"]


def test_resumed_learn_stops_at_the_budget_and_reports_before_and_after(interrupted_then_resumed):
    out, report = interrupted_then_resumed["out"], interrupted_then_resumed["report"]
    snap = interrupted_then_resumed["interrupted"]["state"]
    assert report == json.loads((out / "report.json").read_text())
    assert report["result"] == "budget" and report["rounds"] >= 1
    assert report["samples"] > snap["teacher_samples"]  # it went on from the interrupted state
    state = json.loads((out / "learn" / "state.json").read_text())
    # The budget bounds the adaptation: training stops so that the last verification fits; only the first phase's
    # overhead (env build, export) is not known in advance.
    assert report["spent_s"] <= report["budget_s"] + state["phase_overhead_s"] + 5.0
    name = "pipe_carry_short"
    clip = report["clips"][name]
    for when in ("before", "after"):
        assert clip[when]["verdict"] == "fail" and "poor tracking" in clip[when]["failures"]
        assert clip[when]["mpjpe_mm"] > 5.0
    assert report["regression"]["before"]["of"] == 1 and report["regression"]["after"]["of"] == 1
    assert report["regression"]["needed"] == report["regression"]["before"]["passed"]  # min(7, the base's passes)
    assert [e["round"] for e in report["history"]] == list(range(1, report["rounds"] + 1))
    assert all(e["samples"] > 0 and not e["passed"] for e in report["history"])
    for path in report["recordings"]["before"] + report["recordings"]["after"] + [report["progress_plot"]]:
        assert (out / path).is_file(), path
    assert (out / "after" / f"{name}_plots.png").is_file()
    md = (out / "report.md").read_text()
    assert md.startswith("# vpa learn pipe_carry_short.npz") and "before" in md and "after" in md


def test_the_adapted_policy_carries_its_learn_in_its_metadata(interrupted_then_resumed, setup):
    out, report = interrupted_then_resumed["out"], interrupted_then_resumed["report"]
    policy = load_policy(out / report["policy"])
    training = policy.meta["training"]
    assert training["made_by"] == "vpa learn"
    assert training["clip_sha256"] == hashlib.sha256(setup["clip"].read_bytes()).hexdigest()
    base = models_dir() / "policy/student.onnx"
    assert Path(training["base_policy"]) == base
    assert training["base_policy_sha256"] == hashlib.sha256(base.read_bytes()).hexdigest()
    assert training["samples"] == report["samples"] > 0
    assert 0 < training["wall_s"] <= report["adaptation_s"]
    assert training["gate_passed"] is False and training["gate"]["max_mpjpe_mm"] == 5.0
    assert json.loads(policy.session.get_modelmeta().custom_metadata_map["training"]) == training
    # Its checkpoints sit beside it: it can be the base of another learn.
    from vpa_drake.learn import base_checkpoints

    assert set(base_checkpoints(out / report["policy"])) == {"teacher", "student"}


def test_a_second_run_on_the_same_clip_goes_on_from_the_adapted_policy(interrupted_then_resumed, setup):
    out = setup["folder"] / "again"
    shutil.copytree(interrupted_then_resumed["out"], out)
    first = interrupted_then_resumed["report"]
    before_mtime = os.stat(out / "before" / "report.json").st_mtime_ns
    state = json.loads((out / "learn" / "state.json").read_text())
    budget = budget_after({**state, "spent_s": 0.0}, 10.0)  # a new budget: this run's own
    again = learn(setup["clip"], out, config=_config(setup), gate=_gate(setup), library="", budget_min=budget)
    assert os.stat(out / "before" / "report.json").st_mtime_ns == before_mtime  # no new pose / retarget / verify
    assert again["rounds"] > first["rounds"] and again["samples"] > first["samples"]
    state = json.loads((out / "learn" / "state.json").read_text())
    assert again["spent_s"] <= budget * 60 + state["phase_overhead_s"] + 5.0
    other = short_clip(setup["folder"], "wood_panel_carry", 2.0)
    with pytest.raises(InputError, match="another clip"):
        learn(other, out, config=_config(setup), gate=_gate(setup), library="")


def test_a_clip_the_base_passes_stops_at_step_one_without_training(setup, tmp_path):
    clip = short_clip(tmp_path, "wood_panel_carry", 2.0)
    out = tmp_path / "out"
    assert main(["run", str(clip), "--learn", "--output", str(out), "--learn-config", str(setup["config"]),
                 "--no-library"]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["result"] == "base passes" and report["rounds"] == 0 and report["samples"] == 0
    assert report["clips"]["wood_panel_carry_short"]["before"]["verdict"] == "pass"
    assert report["policy"] is None and not (out / "policy").exists() and not (out / "learn" / "teacher").exists()
    assert report["regression"]["before"] is None  # no regression run: nothing changed
    assert (out / "before" / "wood_panel_carry_short_drake.html").is_file()


def test_bad_input_gets_one_line_errors_before_any_work(setup, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["learn", str(tmp_path / "none.bvh"), "--output", str(out)]) == 2
    assert "none.bvh" in capsys.readouterr().err
    assert main(["learn", str(setup["clip"]), "--output", str(out), "--budget-min", "0"]) == 2
    assert "--budget-min" in capsys.readouterr().err
    from sim.test_policy_system import write_policy

    no_checkpoints = write_policy(tmp_path / "p" / "student.onnx")
    assert main(["learn", str(setup["clip"]), "--output", str(out), "--policy", no_checkpoints]) == 2
    assert "checkpoints" in capsys.readouterr().err
    assert main(["run", str(setup["clip"]), "--output", str(out), "--budget-min", "3"]) == 2
    assert "--learn" in capsys.readouterr().err
    assert not out.exists()
