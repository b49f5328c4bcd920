"""`vpa verify`: run a policy on every action of a suite in Drake (and MuJoCo), and give a verdict per action.

Drake is the verification simulator: an action passes when its Drake run succeeds: no fall, mean keypoint
deviation < 0.5 m throughout (the paper's criterion) and every check of the gate (`systems/verify.yaml`: tracking
error, stance slip, touchdown impacts, torque saturation, self-collision). MuJoCo, the training simulator, runs
the same policy on the same clip, is judged by the same gate, and gives the sim-to-sim gap. Outputs in DIR:
report.json, report.md, <action>_drake.html (Meshcat recording), <action>_<simulator>_log.npz (time series for
the notebooks).
"""

from __future__ import annotations

import dataclasses
import html
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from tqdm import tqdm

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.evaluation import MAX_MEAN_KEYPOINT_DEVIATION_M, evaluate_run
from vpa_drake.falls import FALL_DROP_M, FALL_TILT_RAD
from vpa_drake.fileio import write_json_atomic, write_text_atomic
from vpa_drake.gate import Gate, load_gate
from vpa_drake.paths import models_dir
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.sim.scenario import Scenario

SIMULATORS = ("drake", "mujoco")
# Suites: the eight actions (models/motions/eight), or a split of the motion library (its original clips that pass
# the library's checks; `vpa library build`): "train" (seen in training) and "heldout" (never seen by any stage).
SUITES = ("eight", "train", "heldout")
DEFAULT_LIBRARY = Path("out/library")


def suite_motions(suite: str, library: str | Path = DEFAULT_LIBRARY) -> dict[str, RobotMotion]:
    """The suite's reference clips by name."""
    if suite not in SUITES:
        raise InputError(f"unknown suite {suite!r}; known: {list(SUITES)}")
    if suite == "eight":
        folder = models_dir() / "motions/eight"
        paths = {p.stem: p for p in sorted(folder.glob("*.npz"))}
    else:
        from vpa_drake.library.build import library_clips, read_manifest

        files = {e["file"]: name for name, e in read_manifest(Path(library))["clips"].items()}
        paths = {files[p.name]: p for p in library_clips(library, suite, originals=True)}
    if not paths:
        raise InputError(f"suite {suite!r} has no clips")
    return {name: RobotMotion.load(p) for name, p in paths.items()}


def run_drake(
    policy_path: str | Path,
    motion: RobotMotion,
    scenario: Scenario,
    html_path: Path | None,
    decorate: Callable[[object], None] | None = None,
    gate: Gate | None = None,
):
    """Drake run of the policy on one clip: (evaluation against `gate`, RunLog)."""
    from vpa_drake.sim.policy_system import StudentPolicySystem
    from vpa_drake.sim.tracking import run_drake_tracking

    return run_drake_tracking(
        motion,
        lambda g1: StudentPolicySystem(policy_path, g1.plant, g1.model),
        scenario,
        html_path=html_path,
        decorate=decorate,
        gate=gate,
    )


def run_mujoco(policy_path: str | Path, motion: RobotMotion, gate: Gate | None = None):
    """MuJoCo run of the policy on one clip: (evaluation against `gate`, RunLog with self-collision)."""
    from vpa_drake.rl.export import load_policy
    from vpa_drake.rl.track import rollout_policy
    from vpa_drake.sim.self_collision import with_self_collision

    _, extra = rollout_policy(load_policy(policy_path), motion, through_terminations=True)
    log = with_self_collision(extra["log"])
    return evaluate_run(log, gate), log


def verdict(drake: dict) -> dict:
    """Pass/fail of an action from its Drake run, with the failures named (and, for a fall or a breakdown, timed)."""
    if drake["success"]:
        return {"verdict": "pass", "failure": None, "failures": [], "at_s": None}
    at = drake["fell_at_s"] if drake["fell_at_s"] is not None else drake["tracking_breakdown_at_s"]
    return {"verdict": "fail", "failure": drake["failure_mode"], "failures": drake["gate_failures"], "at_s": at}


def verify(
    policy_path: str | Path,
    *,
    suite: str = "eight",
    simulators: tuple[str, ...] = SIMULATORS,
    output_dir: str | Path,
    scenario: Scenario | None = None,
    actions: list[str] | None = None,
    record: bool = True,
    gate: Gate | None = None,
    library: str | Path = DEFAULT_LIBRARY,
) -> dict:
    """Run every action of the suite in the chosen simulators; write report.json/report.md; return the report."""
    motions = suite_motions(suite, library)
    if actions:
        missing = set(actions) - set(motions)
        if missing:
            raise InputError(f"actions not in suite {suite!r}: {sorted(missing)}")
        motions = {k: v for k, v in motions.items() if k in actions}
    return verify_motions(
        policy_path,
        motions,
        title=f"{suite} suite",
        simulators=simulators,
        output_dir=output_dir,
        scenario=scenario,
        record=record,
        gate=gate,
    )


def verify_motions(
    policy_path: str | Path,
    motions: dict[str, RobotMotion],
    *,
    title: str,
    simulators: tuple[str, ...] = SIMULATORS,
    output_dir: str | Path,
    scenario: Scenario | None = None,
    record: bool = True,
    decorate: Callable[[str, object], None] | None = None,
    gate: Gate | None = None,
) -> dict:
    """Verify named reference motions against `gate` (default systems/verify.yaml); write report.json/report.md
    in output_dir; return the report.

    `decorate(name, meshcat)`, if given, adds to each Drake recording before it is saved (e.g. the human).
    """
    unknown = set(simulators) - set(SIMULATORS)
    if unknown or "drake" not in simulators:
        raise InputError(f"--simulators must include drake and be among {SIMULATORS}, got {list(simulators)}")
    from vpa_drake.rl.export import load_policy

    policy = load_policy(policy_path)  # refuse a bad file before any work
    gate = gate or load_gate()
    output_dir = Path(output_dir)
    scenario = dataclasses.replace(scenario or Scenario(), record_meshcat=record)
    results = {}
    for name, motion in tqdm(motions.items(), desc=f"verify {title}", unit="action"):
        entry = {"clip_duration_s": motion.duration_s}
        html = output_dir / f"{name}_drake.html" if record else None
        hook = None if decorate is None else (lambda meshcat, name=name: decorate(name, meshcat))
        started = time.perf_counter()
        entry["drake"], log = run_drake(policy_path, motion, scenario, html, hook, gate)
        log.save(output_dir / f"{name}_drake_log.npz")
        if html is not None:
            entry["drake"]["meshcat_html"] = html.name
        # Wall time of the whole Drake verification: diagram, simulation, log and recording (the RTF is the
        # simulation's).
        entry["drake_verification_s"] = time.perf_counter() - started
        if "mujoco" in simulators:
            entry["mujoco"], mj_log = run_mujoco(policy_path, motion, gate)
            mj_log.save(output_dir / f"{name}_mujoco_log.npz")
            entry["drake_minus_mujoco_mpjpe_mm"] = entry["drake"]["mpjpe_mm"] - entry["mujoco"]["mpjpe_mm"]
        entry.update(verdict(entry["drake"]))
        results[name] = entry
    report = {
        "title": title,
        "policy": str(policy_path),
        "policy_kind": policy.meta.get("kind"),
        "policy_training": policy.meta.get("training", {}),
        "simulators": list(simulators),
        "scenario": dataclasses.asdict(scenario),
        "gate": dataclasses.asdict(gate),
        "created": time.strftime("%Y-%m-%d %H:%M:%S"),
        "actions": results,
        "summary": summarize(results, simulators),
    }
    write_json_atomic(output_dir / "report.json", report)
    write_text_atomic(output_dir / "report.md", report_markdown(report))
    return report


def summarize(results: dict, simulators: tuple[str, ...]) -> dict:
    """Suite-level figures: passes (the verdict: Drake's), and per simulator its passes of the gate, completions
    (no fall or breakdown) and mean MPJPE."""
    summary = {"actions": len(results), "passed": sum(r["verdict"] == "pass" for r in results.values())}
    for sim in simulators:
        runs = [r[sim] for r in results.values()]
        summary[f"{sim}_mean_mpjpe_mm"] = float(np.mean([r["mpjpe_mm"] for r in runs]))
        summary[f"{sim}_mean_mpjpe_root_relative_mm"] = float(np.mean([r["mpjpe_root_relative_mm"] for r in runs]))
        summary[f"{sim}_passed"] = sum(bool(r["success"]) for r in runs)
        summary[f"{sim}_completed"] = sum(bool(r["completed"]) for r in runs)
    summary["drake_realtime_factor_mean"] = float(np.mean([r["drake"]["realtime_factor"] for r in results.values()]))
    return summary


def _fmt(value, digits: int = 1, scale: float = 1.0) -> str:
    return "–" if value is None else f"{scale * value:.{digits}f}"


# report.md's figure columns: (header, evaluation key, digits, scale).
FIGURE_COLUMNS = (
    ("MPJPE mm", "mpjpe_mm", 1, 1.0),
    ("root-rel. mm", "mpjpe_root_relative_mm", 1, 1.0),
    ("stance slip mm p95 / max", ("stance_slip_mm_p95", "stance_slip_mm_max"), 0, 1.0),
    ("touchdown peak BW p99", "touchdown_peak_body_weights_p99", 2, 1.0),
    ("torque sat. %", "torque_saturation_fraction", 1, 100.0),
    ("self-coll. s", "self_collision_s", 2, 1.0),
    ("CoP margin mm p5 (edge support %)", ("support_margin_p5_m", "edge_or_point_support_fraction"), 0, None),
    ("ZMP outside %", "zmp_outside_fraction", 0, 100.0),
    ("RTF", "realtime_factor", 1, 1.0),
)


def _cell(run: dict, key, digits: int, scale: float | None) -> str:
    if key == ("support_margin_p5_m", "edge_or_point_support_fraction"):
        return f"{_fmt(run[key[0]], 0, 1000.0)} ({_fmt(run[key[1]], 0, 100.0)})"
    if isinstance(key, tuple):
        return " / ".join(_fmt(run[k], digits, scale) for k in key)
    return _fmt(run[key], digits, scale)


def _failures(run: dict) -> str:
    return ", ".join(run["gate_failures"]) if run["gate_failures"] else "pass"


def _md(text: str) -> str:
    """A name from a file (or a user) as literal text in markdown: HTML and table syntax escaped."""
    return html.escape(str(text)).replace("|", "&#124;").replace("`", "&#96;")


def _by_source(report: dict) -> dict[str, list[dict]]:
    """The report's actions grouped by the source kind in their name ("mocap/131_02" -> "mocap")."""
    out: dict[str, list[dict]] = {}
    for name, r in report["actions"].items():
        out.setdefault(name.split("/")[0] if "/" in name else "actions", []).append(r)
    return out


def report_markdown(report: dict) -> str:
    """The report as a page a person reads: verdicts first, then the figures against the gate."""
    s, sims, gate = report["summary"], report["simulators"], report["gate"]
    lines = [
        f"# Verification report: {_md(report['title'])}",
        "",
        f"Policy {_md(report['policy'])} ({report['policy_kind']}); simulators: {', '.join(sims)}; "
        f"{report['created']}.",
        "",
        f"**{s['passed']} of {s['actions']} actions pass in Drake**"
        + (
            "".join(
                f"; {s[f'{sim}_passed']} of {s['actions']} pass the gate in MuJoCo" for sim in sims if sim == "mujoco"
            )
        )
        + ". Mean MPJPE "
        + "; ".join(f"{sim} {s[f'{sim}_mean_mpjpe_mm']:.1f} mm" for sim in sims)
        + f" (paper: 82.45 mm). Drake runs at {s['drake_realtime_factor_mean']:.1f}x real time.",
        "",
        "| action | simulator | verdict: failures (time) | " + " | ".join(c[0] for c in FIGURE_COLUMNS) + " |",
        "|---|---|---|" + "---|" * len(FIGURE_COLUMNS),
    ]
    for name, r in report["actions"].items():
        for sim in sims:
            run = r[sim]
            failures = _failures(run).upper() if run["success"] else _failures(run)
            if run["fell_at_s"] is not None or run["tracking_breakdown_at_s"] is not None:
                at = run["fell_at_s"] if run["fell_at_s"] is not None else run["tracking_breakdown_at_s"]
                failures += f" ({at:.2f} s)"
            cells = [_cell(run, key, digits, scale) for _, key, digits, scale in FIGURE_COLUMNS]
            lines.append(f"| {_md(name)} | {sim} | {failures} | " + " | ".join(cells) + " |")
    sources = _by_source(report)
    if len(sources) > 1:
        lines += [
            "",
            "## By source",
            "",
            "| source | clips | pass in Drake | Drake MPJPE mm (mean) |",
            "|---|---|---|---|",
        ]
        for source, runs in sources.items():
            passed = sum(r["verdict"] == "pass" for r in runs)
            lines.append(
                f"| {source} | {len(runs)} | {passed} | {np.mean([r['drake']['mpjpe_mm'] for r in runs]):.1f} |"
            )
    lines += ["", "## The gate (`systems/verify.yaml`)", "", "| failure mode | figure | limit |", "|---|---|---|"]
    from vpa_drake.gate import CHECKS

    for mode, figure, field in CHECKS:
        lines.append(f"| {mode} | `{figure}` | ≤ {gate[field]:g} |")
    lines += [
        "",
        f"Besides: no fall (the pelvis {100 * FALL_DROP_M:.0f} cm below the reference's or its up axis "
        f"{FALL_TILT_RAD:g} rad from the reference's) and no tracking breakdown (mean keypoint "
        f"deviation over {MAX_MEAN_KEYPOINT_DEVIATION_M:g} m). Self-collision counts an arm deeper than "
        f"{1000 * gate['self_collision_depth_m']:.0f} mm in the trunk, head or legs.",
        "",
    ]
    groups = list(robot.KEYPOINT_GROUPS)
    lines += [
        "## MPJPE per joint group (mm), the paper's Table 4 columns",
        "",
        "| action | simulator | " + " | ".join(groups) + " |",
        "|---|---|" + "---|" * len(groups),
    ]
    for name, r in report["actions"].items():
        for sim in sims:
            by_group = r[sim]["mpjpe_by_group_mm"]
            lines.append(f"| {_md(name)} | {sim} | " + " | ".join(_fmt(by_group[g]) for g in groups) + " |")
    lines += [
        "",
        "Failure modes: the paper's *loss of balance* (a fall), *unstable recovery* (a fall after the robot "
        "was disturbed and recovered once), *tracking breakdown* (mean keypoint deviation over 0.5 m without a "
        "fall); the gate's *poor tracking*, *foot skating*, *stomping*, *torque saturation*, *self-collision*. "
        "CoP margin: 5th percentile over the samples whose loaded contacts span an area, with the share of "
        "support on an edge or a point in brackets. Recordings: `<action>_drake.html` (open offline in a "
        "browser).",
        "",
    ]
    return "\n".join(lines)
