"""`vpa learn`: adapt a policy to one new clip (video or mocap) until Drake passes it, keeping what it knew.

1. Pose -> retarget -> verify the base policy (default: the committed student) on the clip in Drake (`run_pipeline`,
   into DIR/before). A clip it passes ends the learn here.
2. Otherwise fine-tune the base's teacher (PPO) and student (DAgger from that teacher) in rounds, from their training
   checkpoints, on the clip with a set share of the episode starts (`EnvConfig.shares`; within it, starts go where the
   policy fails) beside a replay of the training motions, with the training recipe's rewards and domain randomisation.
3. After each round the current student is verified in Drake on the clip and, when the clip passes, on the regression
   set (the eight actions); the learn stops at the first round that passes both, or at the budget.
4. Outputs: the adapted student (DIR/policy/student.onnx, its checkpoints beside it so that it can be the base of
   another learn), DIR/after (its verification: Meshcat recordings, logs, plots), report.json / report.md (before vs
   after) and progress.png (learn_report.py).

Teacher PPO then DAgger, not PPO on the student with a privileged critic: see docs/learn.md for the measurement.

The state lives in DIR/learn (state.json, the teacher run, one student run per round, each round's verification).
SIGINT/SIGTERM stop at the next safe point with everything saved, `--resume` continues, and a second run on the same
clip (same content hash) goes on from the adapted policy (or, once it passed, reuses it) instead of starting over.
The policy is written only at the end, so an interrupted learn leaves none that looks complete, and the final status
only after the report, so a learn stopped before its report is resumed rather than taken for finished.
"""

from __future__ import annotations

import contextlib
import dataclasses
import glob
import hashlib
import io
import json
import shutil
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rich.console import Console
from tqdm import tqdm

from vpa_drake.config import from_data, load_typed
from vpa_drake.errors import InputError
from vpa_drake.fileio import REPLACED, STAGING, atomic_path, staged_dir, write_json_atomic, write_text_atomic
from vpa_drake.gate import Gate, load_gate
from vpa_drake.paths import systems_dir
from vpa_drake.rl.config import RewardWeights
from vpa_drake.validation import check_number

STATE_FORMAT = "vpa-drake-learn/1"
# The longest budget a learn takes (min): a day.
MAX_BUDGET_MIN = 24 * 60.0
# Checkpoints beside a policy file that `vpa learn` can fine-tune: <policy dir>/checkpoints/<kind>_latest.pt.
CHECKPOINTS = "checkpoints"
# The adapted student in the output folder, and beside it the teacher it was distilled from.
POLICY = Path("policy/student.onnx")
TEACHER_POLICY = "teacher.onnx"


@dataclass(frozen=True)
class LearnConfig:
    """How `vpa learn` adapts a policy; the defaults and their reasons: systems/learn.yaml."""

    budget_min: float = 20.0
    teacher_s: float = 150.0
    student_s: float = 60.0
    min_round_fraction: float = 0.25
    clip_share: float = 0.5
    replay_share: float = 0.25
    replay: tuple[str, ...] = ("models/motions/eight/*.npz", "models/motions/eight_net/*.npz")
    student_recipe: str = "training/student.yaml"
    teacher_reward_weights: dict[str, float] = field(default_factory=dict)
    teacher_envs: int = 1024
    student_envs: int = 256
    regression: tuple[str, ...] = ("models/motions/eight/*.npz",)
    regression_min_passes: int = 7
    seed: int = 0

    def __post_init__(self) -> None:
        if self.budget_min <= 0 or self.teacher_s <= 0 or self.student_s <= 0:
            raise InputError("learn: budget_min, teacher_s and student_s must be positive")
        if not 0 < self.clip_share < 1 or not 0 < self.replay_share <= 1 - self.clip_share:
            raise InputError("learn: clip_share must be in (0, 1) and replay_share in (0, 1 - clip_share]")
        unknown = sorted(set(self.teacher_reward_weights) - {f.name for f in dataclasses.fields(RewardWeights)})
        if unknown:
            raise InputError(f"learn: teacher_reward_weights: unknown reward terms {unknown}")


def load_learn_config(path: str | Path | None = None) -> LearnConfig:
    """The learn settings in `path` (default systems/learn.yaml); a typo or wrong type is an error naming the key."""
    return load_typed(LearnConfig, systems_dir() / "learn.yaml" if path is None else path)


@dataclass
class LearnState:
    """What a learn has done (DIR/learn/state.json): enough to resume it, or to reuse it for the same clip."""

    input: str
    clip_sha256: str
    # What turned the input into the clip: retargeter, kind, fov_deg.
    options: dict[str, Any]
    base_policy: str
    base_sha256: str
    # The clip's stretches that show a person (DIR/learn/clips/<name>.npz).
    clips: list[str]
    library: str
    # The base policy's verification: each stretch's figures (learn.clip_figures), the regression set's
    # (learn.regression_figures), and the passes an adapted student must keep.
    before: dict[str, Any]
    regression_before: dict[str, Any]
    regression_needed: int
    # learning | interrupted | passed | budget | base passes
    status: str = "learning"
    rounds: int = 0
    # The phase the current round is in: teacher, student or verify.
    phase: str = "teacher"
    teacher_base_samples: int = 0
    teacher_samples: int = 0
    student_samples: int = 0
    # Adaptation wall time against the current budget, and over every run (s).
    spent_s: float = 0.0
    total_s: float = 0.0
    budget_s: float = 0.0
    # The longest verification of the clip and of the regression set so far (before the first: step 1's, as if its
    # runs had lasted their whole clips), and the longest phase overhead (env build, final checkpoint and export)
    # beyond its training time (s): set aside so the budget holds.
    clip_verify_s: float = 0.0
    regression_verify_s: float = 0.0
    phase_overhead_s: float = 0.0
    history: list[dict[str, Any]] = field(default_factory=list)
    format: str = STATE_FORMAT

    @property
    def samples(self) -> int:
        """Environment samples of the adaptation, teacher and student."""
        return self.teacher_samples + self.student_samples


class Interrupted(BaseException):
    """SIGINT or SIGTERM stopped the learn, its state saved (a BaseException, as KeyboardInterrupt: no `except
    Exception` on the way may swallow it)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _raise_interrupted(signum, frame) -> None:
    raise Interrupted(signum)


def content_hash(path: Path) -> str:
    """SHA-256 of a file, or of an image folder's file names and bytes: what identifies the clip."""
    digest = hashlib.sha256()
    for item in sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]:
        digest.update(item.relative_to(path).as_posix().encode() if path.is_dir() else b"")
        with open(item, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                digest.update(block)
    return digest.hexdigest()


def base_checkpoints(policy: Path) -> dict[str, Path]:
    """The teacher and student training checkpoints a student policy file is fine-tuned from: <dir>/checkpoints/,
    checked to be its pair: the student checkpoint computes what the file computes, and the teacher checkpoint what
    the teacher it was distilled from (`teacher.onnx` beside it) computes. A fine-tune from another teacher would
    distil the student toward that teacher's tracking, not adapt its own."""
    from vpa_drake.rl.export import load_policy
    from vpa_drake.rl.train import load_checkpoint

    paths = {kind: policy.parent / CHECKPOINTS / f"{kind}_latest.pt" for kind in ("teacher", "student")}
    teacher_policy = policy.parent / TEACHER_POLICY
    missing = [str(p) for p in (*paths.values(), teacher_policy) if not p.is_file()]
    if missing:
        raise InputError(
            f"cannot learn from {policy}: its teacher or training checkpoints are missing ({', '.join(missing)}); "
            "vpa learn fine-tunes a policy's teacher and student"
        )
    loaded = load_policy(policy)
    if loaded.meta.get("kind") != "student":
        raise InputError(f"cannot learn from {policy}: it is a {loaded.meta.get('kind')} policy, not a student")
    for kind, path in paths.items():
        checkpoint = load_checkpoint(path)
        if checkpoint.get("kind") != kind:
            raise InputError(f"{path}: not a {kind} checkpoint")
        _check_holds(checkpoint, kind, path, policy if kind == "student" else teacher_policy)
    return paths


# Where each kind's policy network lies in its training checkpoint's algorithm state.
POLICY_STATE = {"teacher": "actor_state_dict", "student": "student_state_dict"}


def _check_holds(checkpoint: dict, kind: str, path: Path, file: Path) -> None:
    """InputError unless the checkpoint (at `path`) holds a policy network that computes what the policy file
    computes."""
    import torch

    from vpa_drake.rl.export import load_policy
    from vpa_drake.rl.models import exported_policy

    policy = load_policy(file)
    state = checkpoint["alg"][POLICY_STATE[kind]]
    module = exported_policy(kind, {k: v for k, v in state.items() if k.startswith(("latent.", "mlp."))}, path)
    probe = torch.randn(16, sum(policy.meta["input_sizes"]), generator=torch.Generator().manual_seed(0))
    with torch.inference_mode():
        if (module(probe) - policy(probe)).abs().max() > 1e-4:
            raise InputError(f"{path} does not hold the policy {file} (their outputs differ)")


class Learner:
    """One learn in an output folder: its state, the clip and regression motions, the training rounds."""

    def __init__(self, output: Path, state: LearnState, cfg: LearnConfig, gate: Gate, console: Console) -> None:
        from vpa_drake.pose.motion import HumanMotion
        from vpa_drake.retarget.motion import RobotMotion
        from vpa_drake.rl.clips import resolve_clip_paths

        self.out, self.state, self.cfg, self.gate, self.console = output, state, cfg, gate, console
        self.work = output / "learn"
        self.clips = {name: RobotMotion.load(self.work / "clips" / f"{name}.npz") for name in state.clips}
        self.humans = {name: HumanMotion.load(output / "before" / f"{name}_human_motion.npz") for name in state.clips}
        self.regression = {p.stem: RobotMotion.load(p) for p in resolve_clip_paths(list(cfg.regression))}
        self._session_start = time.monotonic()
        self._spent_at_start = state.spent_s
        self._total_at_start = state.total_s
        self.bar: tqdm | None = None

    # ----- time and state -----
    def _tick(self) -> None:
        """Bring the state's clocks up to now."""
        now = time.monotonic() - self._session_start
        self.state.spent_s = self._spent_at_start + now
        self.state.total_s = self._total_at_start + now

    def save(self) -> None:
        """state.json, atomically."""
        self._tick()
        write_json_atomic(self.work / "state.json", dataclasses.asdict(self.state))

    def _left_for_training(self, phases: int) -> float:
        """Budget left once the final verification and the overhead of `phases` phases are set aside (s)."""
        self._tick()
        s = self.state
        return s.budget_s - s.spent_s - s.clip_verify_s - s.regression_verify_s - phases * s.phase_overhead_s

    # ----- the rounds -----
    def run(self) -> str:
        """Rounds until the clip and the regression set pass, or the budget is spent: "passed" or "budget", set in the
        state but not saved (`_finish` saves it once the outputs are written: a learn stopped before them is resumed,
        not taken for finished). On SIGINT/SIGTERM the state is saved (status "interrupted"), `Interrupted` raised."""
        s = self.state
        s.status = "learning"
        self.save()
        self.bar = tqdm(total=round(s.budget_s), unit="s", desc=f"learn {', '.join(s.clips)}", dynamic_ncols=True)
        try:
            self._show(s.samples)
            status = self._rounds()
            if s.history and s.history[-1]["regression"] is None:
                self._regression(s.history[-1])  # the report compares it before vs after; its time was set aside
        except Interrupted:
            s.status = "interrupted"
            self.save()
            raise
        finally:
            self.bar.close()
        self._tick()
        s.status = status
        return status

    def _rounds(self) -> str:
        """Train and verify round after round; "passed" or "budget" (at once when resumed after the last round)."""
        s, cfg = self.state, self.cfg
        full = cfg.teacher_s + cfg.student_s
        while not (s.history and s.history[-1]["passed"]):
            if s.phase == "teacher":  # a round's teacher phase is followed by its student's: two overheads
                left = self._left_for_training(phases=2)
                if left < cfg.min_round_fraction * full:
                    return "budget"
                self._train("teacher", min(cfg.teacher_s, left * cfg.teacher_s / full))
            if s.phase == "student":
                self._train("student", max(0.0, min(cfg.student_s, self._left_for_training(phases=1))))
            self._verify_round()
        return "passed"

    def _show(self, samples: int, **postfix) -> None:
        """The progress bar: elapsed adaptation time of the budget, samples, the clip's latest verdict and MPJPE."""
        self._tick()
        self.bar.n = min(round(self.state.spent_s), self.bar.total)
        clip = self.state.history[-1]["clip"] if self.state.history else self.state.before
        verdict = "pass" if all(c["verdict"] == "pass" for c in clip.values()) else "fail"
        mpjpe = max(c["mpjpe_mm"] for c in clip.values())
        self.bar.set_postfix(samples=f"{samples / 1e6:.2f}M", clip=verdict, mpjpe=f"{mpjpe:.0f}mm", **postfix)
        self.bar.refresh()

    def _train(self, kind: str, seconds: float) -> None:
        """One phase of the current round (training's own handlers take SIGINT/SIGTERM: it checkpoints, then this
        raises `Interrupted`)."""
        import torch

        from vpa_drake.rl.train import train

        s = self.state
        cfg = self._train_config(kind)
        # Student samples of the rounds before this one (what the count of this round's run adds to, so that a phase
        # resumed after its count was taken, before its end was saved, counts once); samples of the adaptation outside
        # this run, and this run's samples that are not the adaptation's.
        earlier = s.history[-1]["student_samples"] if s.history else 0
        other = earlier if kind == "teacher" else earlier + s.teacher_samples
        offset = s.teacher_base_samples if kind == "teacher" else 0

        def progress(record: dict) -> None:
            self._show(other + record["samples"] - offset, phase=f"{kind} {s.rounds + 1}")

        torch.set_num_threads(cfg.torch_threads)
        started = time.monotonic()
        with contextlib.redirect_stdout(io.StringIO()):  # rsl_rl prints each model it builds
            result = train(
                cfg,
                kind,
                resume=kind == "teacher" or (Path(cfg.run_dir) / "latest.pt").is_file(),
                show_progress=False,
                stop_after_s=seconds,
                on_iteration=progress,
            )
        s.phase_overhead_s = max(s.phase_overhead_s, time.monotonic() - started - seconds)
        if kind == "teacher":
            s.teacher_samples = result["samples"] - s.teacher_base_samples
        if result["interrupted"] is not None:
            raise Interrupted(result["interrupted"])
        if kind == "student":
            s.student_samples = earlier + result["samples"]  # the round's run (its total, resumed or not)
        s.phase = "student" if kind == "teacher" else "verify"
        self.save()

    def _round_dir(self, k: int | None = None) -> Path:
        return self.work / "student" / f"round_{self.state.rounds + 1 if k is None else k:03d}"

    def _teacher_config(self):
        """The TrainConfig the teacher under fine-tuning trained with (its checkpoint's: rewards, randomisation,
        physics, PPO), so that the fine-tune changes its data, not its objective: a learn under the generalist's recipe
        (teacher.yaml, other reward weights than the teacher's own) made the teacher trade tracking for the feet
        terms."""
        from vpa_drake.rl.config import TrainConfig, from_dict
        from vpa_drake.rl.train import load_checkpoint

        path = self.work / "teacher" / "latest.pt"
        return from_dict(TrainConfig, json.loads(load_checkpoint(path)["config"]), str(path))

    def _train_config(self, kind: str):
        """The round's TrainConfig: the recipe's env, PPO and distillation; this learn's clips, shares and runs."""
        from vpa_drake.rl.config import load_config

        s, cfg = self.state, self.cfg
        recipe = self._teacher_config()
        env = recipe.env
        clip_pattern = glob.escape(str((self.work / "clips").resolve())) + "/*.npz"
        shares = {clip_pattern: cfg.clip_share}
        if s.library:
            shares.update(dict.fromkeys(cfg.replay, cfg.replay_share / len(cfg.replay)))
        env = dataclasses.replace(
            env,
            reward_weights=dataclasses.replace(env.reward_weights, **cfg.teacher_reward_weights),
            motions=list(cfg.replay),
            library=s.library,
            shares=shares,
            num_envs=cfg.teacher_envs if kind == "teacher" else cfg.student_envs,
        )
        if kind == "teacher":
            return dataclasses.replace(
                recipe, env=env, seed=cfg.seed, max_iterations=10**9, run_dir=str(self.work / "teacher")
            )
        student = load_config(systems_dir() / cfg.student_recipe)
        previous = self._round_dir(s.rounds) / "latest.pt" if s.rounds else self.work / "base_student.pt"
        distill = dataclasses.replace(
            student.distill, teacher_checkpoint=str(self.work / "teacher" / "latest.pt"), student_init=str(previous)
        )
        return dataclasses.replace(
            student,
            env=env,
            distill=distill,
            seed=cfg.seed + s.rounds + 1,
            max_iterations=10**9,
            run_dir=str(self._round_dir()),
        )

    # ----- verification -----
    def _verify_round(self) -> None:
        """Verify the round's student on the clip (and, when it passes, the regression set); record the round."""
        from vpa_drake.pipeline import skeleton_decorator
        from vpa_drake.sim.verify import verify_motions

        s = self.state
        policy = self._round_dir() / "student_policy.onnx"
        out = self.work / "evals" / f"round_{s.rounds + 1:03d}"
        started = time.monotonic()
        report = verify_motions(
            policy,
            self.clips,
            title=f"{', '.join(s.clips)}: round {s.rounds + 1}",
            simulators=("drake",),
            output_dir=out,
            decorate=skeleton_decorator(self.humans),
            gate=self.gate,
        )
        s.clip_verify_s = max(s.clip_verify_s, time.monotonic() - started)
        self._tick()
        entry = {
            "round": s.rounds + 1,
            "elapsed_s": round(s.total_s, 1),
            "samples": s.samples,
            "teacher_samples": s.teacher_samples,
            "student_samples": s.student_samples,
            "policy": str(policy.relative_to(self.out)),
            "verification": str(out.relative_to(self.out)),
            "clip": {n: clip_figures(a) for n, a in report["actions"].items()},
            "clip_passed": report["summary"]["passed"] == report["summary"]["actions"],
            "regression": None,
        }
        if entry["clip_passed"]:
            self._regression(entry)
        entry["passed"] = entry["clip_passed"] and entry["regression"]["passed"] >= s.regression_needed
        s.history.append(entry)
        s.rounds += 1
        s.phase = "teacher"
        self.save()
        self._show(s.samples)

    def _regression(self, entry: dict) -> None:
        """Verify the entry's student on the regression set; record its passes in the entry."""
        from vpa_drake.sim.verify import verify_motions

        started = time.monotonic()
        report = verify_motions(
            self.out / entry["policy"],
            self.regression,
            title="regression set",
            simulators=("drake",),
            output_dir=self.out / entry["verification"] / "regression",
            record=False,
            gate=self.gate,
        )
        self.state.regression_verify_s = max(self.state.regression_verify_s, time.monotonic() - started)
        entry["regression"] = regression_figures(report, self.state.regression_needed)


def full_run_estimate(report: dict) -> float:
    """Wall time (s) a verification of the report's actions takes when every run lasts its whole clip: what each took
    beside its simulation (diagram, log, recording), and its whole clip at the simulation's measured pace."""
    total = 0.0
    for a in report["actions"].values():
        d = a["drake"]
        pace = d["wall_time_s"] / max(d["duration_s"], 0.1)
        total += a["drake_verification_s"] - d["wall_time_s"] + pace * a["clip_duration_s"]
    return total


def clip_figures(action: dict) -> dict:
    """A verified action's verdict and the figures a report compares before vs after."""
    d = action["drake"]
    return {
        "verdict": action["verdict"],
        "failures": action["failures"],
        "at_s": action["at_s"],
        "mpjpe_mm": d["mpjpe_mm"],
        "mpjpe_root_relative_mm": d["mpjpe_root_relative_mm"],
        "stance_slip_mm_p95": d["stance_slip_mm_p95"],
        "touchdown_peak_body_weights_p99": d["touchdown_peak_body_weights_p99"],
        "torque_saturation_fraction": d["torque_saturation_fraction"],
        "self_collision_s": d["self_collision_s"],
    }


def regression_figures(report: dict, needed: int) -> dict:
    """Passes of a regression-set verification and each action's verdict."""
    return {
        "passed": report["summary"]["passed"],
        "of": report["summary"]["actions"],
        "needed": needed,
        "actions": {
            n: {"verdict": a["verdict"], "failures": a["failures"], "mpjpe_mm": a["drake"]["mpjpe_mm"]}
            for n, a in report["actions"].items()
        },
    }


def _read_state(output: Path) -> LearnState | None:
    path = output / "learn" / "state.json"
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise InputError(f"{path}: not a learn state ({err})") from None
    if not isinstance(data, dict) or data.get("format") != STATE_FORMAT:
        raise InputError(f"{path}: not a {STATE_FORMAT} learn state")
    return from_data(LearnState, data, str(path))


def _copy_atomic(source: Path, target: Path) -> None:
    with atomic_path(target) as tmp:
        shutil.copyfile(source, tmp)


def learn(
    input_path: str | Path,
    output_dir: str | Path,
    *,
    budget_min: float | None = None,
    policy: str | Path | None = None,
    config: LearnConfig | None = None,
    resume: bool = False,
    library: str | Path | None = None,
    kind: str | None = None,
    fov_deg: float | None = None,
    retargeter: str | None = None,
    gate: Gate | None = None,
    console: Console | None = None,
) -> dict:
    """Learn the motion in `input_path` (video, image folder, BVH, C3D, npz) into `output_dir`; return the report.

    `budget_min` (default: the config's) bounds the adaptation; `library`: a motion library folder whose train split
    joins the replay (None: the one the base's teacher trained on, where it is here; "": none); `retargeter`: network
    or ik (None: the G1's default, resolved before it is recorded, so that a learn begun by `vpa run --learn` is the
    same learn for `vpa learn`). Raises `Interrupted` when SIGINT/SIGTERM stopped it, everything saved (`resume=True`
    continues). A second run on the same clip goes on from the adapted policy with a new budget, or, when it passed
    already, returns its report.
    """
    from vpa_drake.pipeline import default_retargeter, resolve_policy
    from vpa_drake.robots import G1

    console = console or Console()
    cfg = config or load_learn_config()
    gate = gate or load_gate()
    input_path, output = Path(input_path), Path(output_dir)
    policy = resolve_policy(policy)
    if not input_path.exists():
        raise InputError(f"input not found: {input_path}")
    if budget_min is not None:
        check_number(budget_min, "--budget-min", 0.0, MAX_BUDGET_MIN, lo_open=True)
    budget_s = 60.0 * (budget_min if budget_min is not None else cfg.budget_min)
    options = {"retargeter": retargeter or default_retargeter(G1), "kind": kind, "fov_deg": fov_deg}
    clip_hash = content_hash(input_path)
    state = _read_state(output)
    if state is None:
        if resume:
            raise InputError(f"--resume: no learn to resume in {output}")
        if output.is_dir() and any(
            p.name not in ("before", "learn") and STAGING not in p.name and REPLACED not in p.name
            for p in output.iterdir()
        ):
            raise InputError(f"{output} holds files of something other than a learn; choose another --output")
    else:
        _check_same_learn(state, output, clip_hash, options, policy, resume)
    old = {s: signal.signal(s, _raise_interrupted) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        if state is None:
            state = _start(input_path, output, clip_hash, options, policy, cfg, gate, library, console)
        elif state.status in ("base passes", "passed") and (output / "report.json").is_file():
            console.print(f"{output} already holds this clip's learn ({state.status}); reusing it")
            return json.loads((output / "report.json").read_text())
        elif state.status == "budget":
            console.print(f"{output}: going on from the student adapted to this clip, with a new budget")
            state.spent_s, state.budget_s = 0.0, budget_s
        if budget_min is not None or state.budget_s == 0:
            state.budget_s = budget_s
        if state.status not in ("base passes", "passed"):
            Learner(output, state, cfg, gate, console).run()
        return _finish(output, state, gate, console)
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


def _check_same_learn(
    state: LearnState, output: Path, clip_hash: str, options: dict, policy: Path, resume: bool
) -> None:
    """Refuse to continue a learn of another clip, retargeting or base policy; an interrupted one needs --resume."""
    if state.clip_sha256 != clip_hash:
        raise InputError(f"{output} holds a learn of another clip ({state.input}); choose another --output")
    if state.options != options:
        raise InputError(f"{output} holds a learn of this clip made with {state.options}, not {options}")
    if state.base_sha256 != content_hash(policy):
        raise InputError(f"{output} holds a learn from the base policy {state.base_policy}, not {policy}")
    if state.status in ("learning", "interrupted") and not resume:
        raise InputError(f"{output} holds an interrupted learn of this clip; pass --resume to continue it")


def _start(
    input_path: Path,
    output: Path,
    clip_hash: str,
    options: dict,
    policy: Path,
    cfg: LearnConfig,
    gate: Gate,
    library: str | Path | None,
    console: Console,
) -> LearnState:
    """Step 1: pose, retarget, verify the base on the clip; when it fails, on the regression set too, and set up the
    training state (the base's checkpoints copied into DIR/learn)."""
    from vpa_drake.pipeline import run_pipeline
    from vpa_drake.retarget.motion import RobotMotion
    from vpa_drake.rl.clips import resolve_clip_paths
    from vpa_drake.rl.train import load_checkpoint
    from vpa_drake.sim.verify import verify_motions

    checkpoints = base_checkpoints(policy)
    teacher = load_checkpoint(checkpoints["teacher"])
    if library is None:  # replay what the base was trained on
        library = json.loads(teacher["config"])["env"].get("library") or ""
        if library and not (Path(library) / "manifest.json").is_file():
            console.print(
                f"the base policy trained on the motion library {library}, which is not here: the replay "
                "has the eight actions only (pass --library DIR)"
            )
            library = ""
    elif library and not (Path(library) / "manifest.json").is_file():
        raise InputError(f"--library {library}: no motion library there (build one with `vpa library build`)")
    before, work = output / "before", output / "learn"
    with staged_dir(before) as stage:
        report = run_pipeline(
            input_path,
            stage,
            policy=policy,
            kind=options["kind"],
            fov_deg=options["fov_deg"],
            retargeter=options["retargeter"],
            console=console,
            gate=gate,
        )
    state = LearnState(
        input=str(input_path),
        clip_sha256=clip_hash,
        options=options,
        base_policy=str(policy),
        base_sha256=content_hash(policy),
        clips=list(report["actions"]),
        library=str(library),
        before={n: clip_figures(a) for n, a in report["actions"].items()},
        regression_before={},
        regression_needed=0,
        clip_verify_s=full_run_estimate(report),
    )
    for name in state.clips:
        RobotMotion.load(before / f"{name}_robot_motion.npz").save(work / "clips" / f"{name}.npz")
    if report["summary"]["passed"] == report["summary"]["actions"]:
        console.print(f"[green]the base policy already passes {input_path.name} in Drake[/green]: nothing to learn")
        state.status = "base passes"
        write_json_atomic(work / "state.json", dataclasses.asdict(state))
        return state
    regression = {p.stem: RobotMotion.load(p) for p in resolve_clip_paths(list(cfg.regression))}
    with staged_dir(before / "regression") as stage:
        base_regression = verify_motions(
            policy,
            regression,
            title="regression set, base policy",
            simulators=("drake",),
            output_dir=stage,
            record=False,
            gate=gate,
        )
    state.regression_verify_s = full_run_estimate(base_regression)
    state.regression_needed = min(cfg.regression_min_passes, base_regression["summary"]["passed"])
    state.regression_before = regression_figures(base_regression, state.regression_needed)
    console.print(
        f"the base policy passes {base_regression['summary']['passed']} of {len(regression)} regression "
        f"actions; an adapted student must keep {state.regression_needed}"
    )
    _copy_atomic(checkpoints["teacher"], work / "teacher" / "latest.pt")
    _copy_atomic(checkpoints["student"], work / "base_student.pt")
    state.teacher_base_samples = int(teacher["samples"])
    write_json_atomic(work / "state.json", dataclasses.asdict(state))
    return state


def _finish(output: Path, state: LearnState, gate: Gate, console: Console) -> dict:
    """The outputs: the adapted student (last of all but the report), DIR/after, report.json/report.md, progress.png;
    then the state with its final status, so that a learn stopped before its report is resumed, not taken for done."""
    from vpa_drake.evaluation import RunLog
    from vpa_drake.learn_report import learn_report, plot_progress, report_markdown
    from vpa_drake.plots import write_run_plots
    from vpa_drake.rl.export import relabel_policy

    last = state.history[-1] if state.history else None
    if last is not None:
        with staged_dir(output / "after") as after:
            shutil.copytree(output / last["verification"], after, dirs_exist_ok=True)
            for name in state.clips:
                evaluation = json.loads((after / "report.json").read_text())["actions"][name]
                write_run_plots(
                    RunLog.load(after / f"{name}_drake_log.npz"),
                    after / f"{name}_plots.png",
                    title=f"{name} in Drake after vpa learn: {evaluation['verdict']}",
                    evaluation=evaluation["drake"],
                )
        with staged_dir(output / POLICY.parent) as stage:  # the policy and its checkpoints appear at once
            (stage / CHECKPOINTS).mkdir()
            shutil.copyfile(output / "learn" / "teacher" / "latest.pt", stage / CHECKPOINTS / "teacher_latest.pt")
            for suffix in (".onnx", ".json"):  # the teacher the student was distilled from (exported with latest.pt)
                shutil.copyfile(
                    output / "learn" / "teacher" / f"teacher_policy{suffix}",
                    stage / Path(TEACHER_POLICY).with_suffix(suffix),
                )
            shutil.copyfile((output / last["policy"]).parent / "latest.pt", stage / CHECKPOINTS / "student_latest.pt")
            relabel_policy(output / last["policy"], stage / POLICY.name, training=learn_metadata(state, last, gate))
    report = learn_report(state, gate, policy=None if last is None else str(POLICY))
    plot_progress(report, output / "progress.png")
    write_text_atomic(output / "report.md", report_markdown(report))
    write_json_atomic(output / "report.json", report)
    write_json_atomic(output / "learn" / "state.json", dataclasses.asdict(state))
    console.print(report["summary"])
    return report


def learn_metadata(state: LearnState, entry: dict, gate: Gate) -> dict:
    """The adapted student's `training` metadata: what it was adapted from and to, how long, and what it passed."""
    from vpa_drake.rl.export import load_policy

    return {
        "made_by": "vpa learn",
        "base_policy": state.base_policy,
        "base_policy_sha256": state.base_sha256,
        "base_training": load_policy(state.base_policy).meta.get("training"),
        "input": state.input,
        "clip_sha256": state.clip_sha256,
        "clips": state.clips,
        "options": state.options,
        "library": state.library,
        "samples": entry["samples"],
        "teacher_samples": entry["teacher_samples"],
        "student_samples": entry["student_samples"],
        "wall_s": entry["elapsed_s"],
        "rounds": entry["round"],
        "gate_passed": entry["passed"],
        "gate": dataclasses.asdict(gate),
        "clip_verdicts": {n: c["verdict"] for n, c in entry["clip"].items()},
        "regression": None
        if entry["regression"] is None
        else {k: entry["regression"][k] for k in ("passed", "of", "needed")},
    }
