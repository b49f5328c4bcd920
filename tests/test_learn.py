"""`vpa learn` on short generated clips with tiny budgets (real retargeting network, MuJoCo training, Drake): a budget
too small for a round; then a second run, in a child process, stopped by SIGTERM inside its round's teacher phase and
resumed; a third run that goes on from the adapted student; the checkpoints, the adapted policy's metadata, the
before/after report, one-line errors for bad input; and a clip the base policy passes, which stops at step 1 and is
reused by the next run.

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
from test_hostile import hidden_or_partial

import vpa_drake
from vpa_drake.actions import make_action
from vpa_drake.cli import EXIT_BAD_INPUT, EXIT_FAIL, EXIT_SIGTERM, LOG_DIR_ENV, main
from vpa_drake.learn import load_learn_config
from vpa_drake.paths import models_dir
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.rl.export import load_policy
from vpa_drake.validation import load_torch

NAME = "pipe_carry_short"


def tiny_config(folder: Path) -> Path:
    """Rounds of a few seconds on 8 envs; the replay and the regression set are one short clip; the landing term
    changed for the teacher's fine-tune."""
    pipe = RobotMotion.load(models_dir() / "motions/eight/pipe_carry.npz")
    RobotMotion.from_qpos(pipe.qpos[:60], pipe.fps, source="pipe_carry, first 1.2 s").save(folder / "reg" / "pipe.npz")
    path = folder / "learn.yaml"
    path.write_text(f"""teacher_s: 8.0
student_s: 4.0
teacher_envs: 8
student_envs: 8
teacher_reward_weights: {{feet_landing: -6.0}}
replay: ["{folder / "reg" / "pipe.npz"}"]
regression: ["{folder / "reg" / "*.npz"}"]
""")
    return path


def short_clip(folder: Path, action: str, seconds: float) -> Path:
    """A generated human motion (no shared data), its first `seconds`."""
    human = make_action(action, seed=1, real=False)
    path = folder / f"{action}_short.npz"
    human.frames(0, int(seconds * human.fps)).save(path)
    return path


def start_vpa(argv: list[str], folder: Path) -> subprocess.Popen:
    """`vpa ARGV` in a child process that imports this checkout's vpa_drake; its stderr goes to folder/stderr.txt (a
    pipe nobody reads would fill with the progress bar and block it)."""
    source = str(Path(vpa_drake.__file__).resolve().parents[1])
    env = {**os.environ, LOG_DIR_ENV: str(folder / "logs")}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [source, env.get("PYTHONPATH")]))
    with open(folder / "stderr.txt", "w") as err:
        return subprocess.Popen(
            [sys.executable, "-m", "vpa_drake.cli", *argv], cwd=folder, env=env, stdout=subprocess.DEVNULL, stderr=err
        )


def wait_for_file(path: Path, child: subprocess.Popen, timeout_s: float = 600.0) -> None:
    """Until `path` exists (the child got that far); the child must still be running."""
    deadline = time.monotonic() + timeout_s
    while not path.is_file():
        assert child.poll() is None, f"the learn ended (exit {child.returncode}) before it wrote {path}"
        assert time.monotonic() < deadline, f"no {path} after {timeout_s} s"
        time.sleep(0.05)


def teacher_iterations(out: Path) -> list[int]:
    path = out / "learn" / "teacher" / "progress.jsonl"
    return [json.loads(line)["iteration"] for line in path.read_text().splitlines()]


def copy_of_learn(learned: dict, tmp_path: Path) -> tuple[Path, list[str]]:
    """The fixture's learn copied into tmp_path, and its command (ending in --budget-min) on that copy."""
    out, command = tmp_path / "out", list(learned["command"])
    shutil.copytree(learned["out"], out)
    command[command.index("--output") + 1] = str(out)
    return out, command


def learner_of(out: Path, command: list[str]):
    """A Learner on the learn in `out` (its state.json), with the command's learn settings and gate."""
    from vpa_drake.config import from_data
    from vpa_drake.gate import load_gate
    from vpa_drake.learn import Learner, LearnState, load_learn_config

    state = from_data(LearnState, json.loads((out / "learn" / "state.json").read_text()), "state")
    config = load_learn_config(command[command.index("--learn-config") + 1])
    return Learner(out, state, config, load_gate(command[command.index("--gate") + 1]), None)


@pytest.fixture(scope="module")
def learned(tmp_path_factory) -> dict:
    """`vpa learn` with a gate no policy passes (5 mm): first with a budget too small for a round; then again, in a
    child process, with a budget for about 12 s of training beyond the verifications it sets aside, stopped by SIGTERM
    once its teacher has logged an iteration; then `--resume` with a budget for one short round beyond what it spent."""
    folder = tmp_path_factory.mktemp("learn")
    gate = folder / "strict_gate.yaml"
    gate.write_text("max_mpjpe_mm: 5.0\n")
    clip, out = short_clip(folder, "pipe_carry", 1.2), folder / "out"
    command = [
        "learn",
        str(clip),
        "--output",
        str(out),
        "--learn-config",
        str(tiny_config(folder)),
        "--gate",
        str(gate),
        "--no-library",
        "--budget-min",
    ]
    first_code = main([*command, "0.01"])
    first = json.loads((out / "report.json").read_text())
    state = json.loads((out / "learn" / "state.json").read_text())
    before_mtime = os.stat(out / "before" / "report.json").st_mtime_ns

    child = start_vpa([*command, f"{(state['clip_verify_s'] + state['regression_verify_s'] + 12.0) / 60:.4f}"], folder)
    try:
        wait_for_file(out / "learn" / "teacher" / "progress.jsonl", child)
        child.send_signal(signal.SIGTERM)
        child.wait(timeout=300)
    finally:
        if child.poll() is None:
            child.kill()
    stopped = json.loads((out / "learn" / "state.json").read_text())
    interrupted = {
        "code": child.returncode,
        "stderr": (folder / "stderr.txt").read_text(),
        "state": stopped,
        "report": json.loads((out / "report.json").read_text()),
        "policy": (out / "policy").exists(),
        "after": (out / "after").exists(),
        "partial": hidden_or_partial(out),
        "teacher": load_torch(out / "learn" / "teacher" / "latest.pt", "teacher checkpoint")["samples"],
        "iterations": teacher_iterations(out),
    }
    # A round's worth beyond what the learn spent and sets aside (its phases' overheads are known now).
    budget_s = (
        stopped["spent_s"]
        + stopped["clip_verify_s"]
        + stopped["regression_verify_s"]
        + 2 * stopped["phase_overhead_s"]
        + 8.0
    )
    resumed_code = main([*command, f"{budget_s / 60:.4f}", "--resume"])
    return {
        "out": out,
        "clip": clip,
        "command": command,
        "first": (first_code, first),
        "first_state": state,
        "interrupted": interrupted,
        "resumed": resumed_code,
        "budget_s": budget_s,
        "before_redone": os.stat(out / "before" / "report.json").st_mtime_ns != before_mtime,
        "report": json.loads((out / "report.json").read_text()),
    }


def test_a_budget_too_small_for_a_round_reports_the_base_verdict_and_exits_1(learned):
    code, report = learned["first"]
    assert code == EXIT_FAIL
    assert report["result"] == "budget" and report["rounds"] == 0 and report["samples"] == 0
    assert report["policy"] is None and report["clips"][NAME]["after"] is None
    before = report["clips"][NAME]["before"]
    assert before["verdict"] == "fail" and "poor tracking" in before["failures"] and before["mpjpe_mm"] > 5.0


def test_sigterm_in_a_training_round_saves_the_state_and_writes_no_policy(learned):
    stop = learned["interrupted"]
    assert stop["code"] == EXIT_SIGTERM, stop["stderr"]
    last = stop["stderr"].strip().splitlines()[-1]
    assert "Traceback" not in stop["stderr"] and "SIGTERM" in last and "--resume" in last, stop["stderr"]
    state, first = stop["state"], learned["first_state"]
    assert state["status"] == "interrupted" and state["rounds"] == 0 and state["history"] == []
    assert state["base_sha256"] == first["base_sha256"] and state["before"] == first["before"]
    # The teacher's iterations are in its checkpoint.
    assert stop["iterations"] and stop["teacher"] > state["teacher_base_samples"]
    # No policy, no after/, nothing half-written: the report there is still the first run's.
    assert not stop["policy"] and not stop["after"] and stop["partial"] == []
    assert stop["report"] == learned["first"][1]


def test_resume_continues_the_round_it_stopped_in_and_keeps_the_budget(learned):
    out, report, stop = learned["out"], learned["report"], learned["interrupted"]
    assert learned["resumed"] == EXIT_FAIL and not learned["before_redone"]  # step 1 (pose, retarget, verify) reused
    assert report["result"] == "budget" and report["rounds"] >= 1 and report["samples"] > 0
    assert [e["round"] for e in report["history"]] == list(range(1, report["rounds"] + 1))
    # The teacher went on from its checkpoint: the stopped run's iterations kept, the resumed ones after them.
    iterations = teacher_iterations(out)
    assert iterations[: len(stop["iterations"])] == stop["iterations"] and len(iterations) > len(stop["iterations"])
    assert iterations == list(range(iterations[0], iterations[0] + len(iterations)))
    teacher = load_torch(out / "learn" / "teacher" / "latest.pt", "teacher checkpoint")
    assert teacher["samples"] > stop["teacher"]
    state = json.loads((out / "learn" / "state.json").read_text())
    assert state["base_sha256"] == stop["state"]["base_sha256"] and state["spent_s"] > stop["state"]["spent_s"]
    assert state["teacher_base_samples"] == stop["state"]["teacher_base_samples"]
    # Training stops so that the last verification fits; only the first round's phase overheads (env build, export)
    # are not known in advance.
    assert report["spent_s"] <= learned["budget_s"] + 2 * state["phase_overhead_s"] + 5.0


def test_the_report_holds_both_verdicts_the_regression_set_and_the_recordings(learned):
    out, report = learned["out"], learned["report"]
    assert report == json.loads((out / "report.json").read_text())
    clip = report["clips"][NAME]
    for when in ("before", "after"):
        assert clip[when]["verdict"] == "fail" and "poor tracking" in clip[when]["failures"]
        assert clip[when]["mpjpe_mm"] > 5.0
    reg = report["regression"]
    assert reg["before"]["of"] == reg["after"]["of"] == 1 and reg["needed"] == reg["before"]["passed"]
    for path in report["recordings"]["before"] + report["recordings"]["after"] + [report["progress_plot"]]:
        assert (out / path).is_file(), path
    assert (out / "after" / f"{NAME}_plots.png").is_file()
    md = (out / "report.md").read_text()
    assert md.startswith(f"# vpa learn {NAME}.npz") and "| before |" in md and "| after |" in md


def test_the_training_checkpoints_can_be_resumed(learned):
    out, report = learned["out"], learned["report"]
    teacher = load_torch(out / "learn" / "teacher" / "latest.pt", "teacher checkpoint")
    base = load_torch(models_dir() / "policy/checkpoints/teacher_latest.pt", "teacher checkpoint")
    assert teacher["kind"] == "teacher" and teacher["samples"] > base["samples"]
    assert {"alg", "env", "torch_rng", "iteration", "config"} <= set(teacher)
    assert report["teacher_samples"] == teacher["samples"] - base["samples"]
    student = load_torch(out / "learn" / "student" / f"round_{report['rounds']:03d}" / "latest.pt", "student")
    assert student["kind"] == "student" and student["samples"] > 0


def test_the_adapted_policy_carries_its_learn_in_its_metadata(learned):
    out, report = learned["out"], learned["report"]
    policy = load_policy(out / report["policy"])
    training = policy.meta["training"]
    assert training["made_by"] == "vpa learn"
    assert training["clip_sha256"] == hashlib.sha256(learned["clip"].read_bytes()).hexdigest()
    base = models_dir() / "policy/student.onnx"
    assert Path(training["base_policy"]) == base
    assert training["base_policy_sha256"] == hashlib.sha256(base.read_bytes()).hexdigest()
    assert training["samples"] == report["samples"] > 0
    assert training["gate_passed"] is False and training["gate"]["max_mpjpe_mm"] == 5.0
    from vpa_drake.learn import base_checkpoints  # its checkpoints sit beside it: it can be another learn's base

    assert set(base_checkpoints(out / report["policy"])) == {"teacher", "student"}


def test_a_third_run_goes_on_from_the_adapted_student(learned, tmp_path, capsys):
    """Again on the same clip (in a copy of the output), with a budget too small for a round: the learn it finds is
    kept (rounds, samples, the adapted student as the result), and its next round would fine-tune that student."""
    out, command = copy_of_learn(learned, tmp_path)
    before = learned["report"]
    capsys.readouterr()
    assert main([*command, "0.01"]) == EXIT_FAIL
    assert "going on from the student adapted to this clip" in " ".join(capsys.readouterr().out.split())
    report = json.loads((out / "report.json").read_text())
    for key in ("rounds", "samples", "history", "clips", "regression", "policy"):
        assert report[key] == before[key], key
    step_one = [os.stat(o / "before" / "report.json").st_mtime_ns for o in (out, learned["out"])]
    assert step_one[0] == step_one[1]  # not redone
    training = load_policy(out / report["policy"]).meta["training"]
    assert training["rounds"] == before["rounds"] and training["samples"] == before["samples"]
    learner = learner_of(out, command)
    state = learner.state
    student = learner._train_config("student")
    assert Path(student.distill.student_init) == out / "learn" / "student" / f"round_{state.rounds:03d}" / "latest.pt"
    assert Path(student.distill.teacher_checkpoint) == out / "learn" / "teacher" / "latest.pt"


def test_the_teacher_fine_tunes_under_the_objective_its_checkpoint_records(learned, tmp_path):
    """The fine-tune's rewards, randomisation and PPO settings are the ones the base teacher trained with (its
    checkpoint's), not the generalist's recipe (whose feet terms are 2.5x the committed teacher's); only the clips, the
    envs, the run folder and the reward weights that systems/learn.yaml names are the learn's."""
    from vpa_drake.paths import systems_dir
    from vpa_drake.rl.config import load_config, to_dict

    out, command = copy_of_learn(learned, tmp_path)
    learner = learner_of(out, command)
    teacher = learner._train_config("teacher")
    base = json.loads(load_torch(models_dir() / "policy/checkpoints/teacher_latest.pt", "teacher checkpoint")["config"])
    plain = json.loads(json.dumps(to_dict(teacher)))
    for key in ("physics", "randomization", "sampling", "reward_scales", "terminations"):
        assert plain["env"][key] == base["env"][key], key
    assert plain["env"]["reward_weights"] == base["env"]["reward_weights"] | {"feet_landing": -6.0}  # tiny_config's
    assert load_learn_config().teacher_reward_weights  # the default learn changes some (systems/learn.yaml)
    assert plain["ppo"] == base["ppo"]
    assert teacher.env.reward_weights != load_config(systems_dir() / "training" / "teacher.yaml").env.reward_weights
    assert Path(teacher.run_dir) == out / "learn" / "teacher"


def test_a_learn_stopped_between_its_last_round_and_its_report_finishes_on_resume(learned, tmp_path, capsys):
    """The final status is saved with the report, not before it: once the rounds are done (here, the budget spent)
    the state on disk is still a learn to resume, so a signal before the report leaves one that --resume finishes
    (no training, the budget kept), not one taken for finished (a new budget, or a stale report reused)."""
    out, command = copy_of_learn(learned, tmp_path)
    learner = learner_of(out, command)
    assert learner.run() == "budget"
    stopped = json.loads((out / "learn" / "state.json").read_text())
    assert stopped["status"] == "learning"  # what a signal here leaves: not a finished learn
    capsys.readouterr()
    assert main([*command, f"{stopped['budget_s'] / 60:.6f}", "--resume"]) == EXIT_FAIL
    assert "going on" not in capsys.readouterr().out
    report, before = json.loads((out / "report.json").read_text()), learned["report"]
    assert report["result"] == "budget"
    for key in ("rounds", "samples", "history", "clips", "regression", "policy"):
        assert report[key] == before[key], key
    state = json.loads((out / "learn" / "state.json").read_text())
    assert state["status"] == "budget" and state["spent_s"] >= stopped["spent_s"]


def test_a_learn_resumed_after_its_last_round_passed_trains_no_more_and_reports_it(learned, tmp_path):
    """A learn stopped after a round that passed but before its report (the report there an earlier run's): --resume
    writes the passed report from that round at once, however its budget stands, and replaces the stale report."""
    out, command = copy_of_learn(learned, tmp_path)
    path = out / "learn" / "state.json"
    state = json.loads(path.read_text())
    state["history"][-1].update(clip_passed=True, passed=True)  # as if that round had passed the gate
    state["status"] = "interrupted"
    path.write_text(json.dumps(state))
    assert json.loads((out / "report.json").read_text())["result"] == "budget"
    assert main([*command[:-1], "--resume"]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["result"] == "passed" and report["rounds"] == state["rounds"]
    assert report["history"][-1]["passed"] and report["samples"] == state["teacher_samples"] + state["student_samples"]
    assert load_policy(out / report["policy"]).meta["training"]["rounds"] == state["rounds"]
    assert json.loads(path.read_text())["status"] == "passed"


def test_a_student_phase_resumed_after_its_samples_were_counted_counts_them_once(learned, tmp_path):
    """The state a signal leaves between counting a round's student run and saving its phase (the count in, the phase
    still "student"): resuming repeats the phase, and the round's student samples still count once."""
    from tqdm import tqdm

    out, command = copy_of_learn(learned, tmp_path)
    learner = learner_of(out, command)
    s = learner.state
    last = s.history.pop()
    s.rounds, s.phase, s.status = last["round"] - 1, "student", "interrupted"
    s.teacher_samples, s.student_samples = last["teacher_samples"], last["student_samples"]
    learner.bar = tqdm(total=1, disable=True)  # run() makes the bar the phase's progress callback updates
    learner._train("student", 0.0)  # the round's student run resumed: it trains one more iteration
    run = load_torch(learner._round_dir() / "latest.pt", "student checkpoint")["samples"]
    previous = s.history[-1]["student_samples"] if s.history else 0
    assert run > last["student_samples"] - previous > 0
    assert s.phase == "verify" and s.student_samples == previous + run
    assert json.loads((out / "learn" / "state.json").read_text())["student_samples"] == previous + run


def test_another_clip_in_the_same_folder_is_refused(learned, tmp_path, capsys):
    other = short_clip(tmp_path, "wood_panel_carry", 1.2)
    assert main(["learn", str(other), "--output", str(learned["out"]), "--no-library"]) == EXIT_BAD_INPUT
    assert "another clip" in capsys.readouterr().err


def unpaired_base(folder: Path) -> Path:
    """The committed student beside a teacher checkpoint that is not the committed teacher's (one weight moved): the
    student was not distilled from it."""
    import torch

    (folder / "checkpoints").mkdir(parents=True)
    for name in ("student.onnx", "student.json", "teacher.onnx", "teacher.json", "checkpoints/student_latest.pt"):
        shutil.copyfile(models_dir() / "policy" / name, folder / name)
    teacher = load_torch(models_dir() / "policy/checkpoints/teacher_latest.pt", "teacher checkpoint")
    teacher["alg"]["actor_state_dict"]["mlp.0.bias"][0] += 1.0
    torch.save(teacher, folder / "checkpoints/teacher_latest.pt")
    return folder / "student.onnx"


def test_bad_input_gets_one_line_errors_before_any_work(tmp_path, capsys):
    from sim.test_policy_system import write_policy

    clip, out = short_clip(tmp_path, "pipe_carry", 1.2), tmp_path / "out"
    no_checkpoints = write_policy(tmp_path / "p" / "student.onnx")
    other_teacher = unpaired_base(tmp_path / "unpaired")
    typo = tmp_path / "typo.yaml"
    typo.write_text("teacher_reward_weights: {feet_landig: -4.0}\n")
    cases = [
        (["learn", str(tmp_path / "none.bvh")], "none.bvh"),
        (["learn", str(clip), "--budget-min", "0"], "--budget-min"),
        (["learn", str(clip), "--budget-min", "nan"], "--budget-min"),
        (["learn", str(clip), "--policy", no_checkpoints], "checkpoints"),
        (["learn", str(clip), "--policy", str(other_teacher)], "does not hold the policy"),
        (["learn", str(clip), "--gate", str(tmp_path / "none.yaml")], "none.yaml"),
        (["learn", str(clip), "--learn-config", str(typo)], "feet_landig"),
        (["run", str(clip), "--budget-min", "3"], "--learn"),
        (["run", str(clip), "--learn", "--simulators", "mujoco,drake"], "--simulators"),
    ]
    for argv, named in cases:
        assert main([*argv, "--output", str(out)]) == EXIT_BAD_INPUT, argv
        err = capsys.readouterr().err
        assert named in err and err.count("\n") == 1, (argv, err)
    assert not out.exists()  # nothing was written


def test_a_clip_the_base_passes_stops_at_step_one_and_the_next_run_reuses_it(tmp_path, capsys):
    clip, out = short_clip(tmp_path, "pipe_carry", 2.0), tmp_path / "out"
    gate = tmp_path / "gate.yaml"  # a gate of the user's (the base passes the default one too): --gate reaches it
    gate.write_text("max_touchdown_peak_body_weights_p99: 100.0\n")
    argv = [
        "run",
        str(clip),
        "--learn",
        "--output",
        str(out),
        "--gate",
        str(gate),
        "--no-library",
        "--learn-config",
        str(tiny_config(tmp_path)),
    ]
    assert main(argv) == 0  # `vpa run --learn` chains
    report = json.loads((out / "report.json").read_text())
    assert report["result"] == "base passes" and report["rounds"] == 0 and report["samples"] == 0
    assert report["gate"]["max_touchdown_peak_body_weights_p99"] == 100.0  # judged by the user's gate
    assert report["clips"]["pipe_carry_short"]["before"]["verdict"] == "pass"
    assert report["policy"] is None and not (out / "policy").exists() and not (out / "learn" / "teacher").exists()
    assert report["regression"]["before"] is None  # no regression run: nothing changed
    assert (out / "before" / "pipe_carry_short_drake.html").is_file()
    files = {p: p.stat().st_mtime_ns for p in out.rglob("*")}
    capsys.readouterr()
    assert main(["learn", *argv[1:2], *argv[3:]]) == 0  # the same clip again: its learn is reused, nothing redone
    assert "reusing it" in " ".join(capsys.readouterr().out.split())
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*")} == files
