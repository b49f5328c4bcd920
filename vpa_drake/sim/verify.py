"""`vpa verify`: run a policy on every action of a suite in Drake (and MuJoCo), and give a verdict per action.

Drake is the verification simulator: an action passes when its Drake run succeeds (no fall, mean keypoint
deviation < 0.5 m throughout). MuJoCo, the training simulator, runs the same policy on the same clip for
the sim-to-sim gap. Outputs in DIR: report.json, report.md, <action>_drake.html (Meshcat recording),
<action>_<simulator>_log.npz (time series for the notebooks).
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Callable

import numpy as np
from tqdm import tqdm

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.fileio import write_json_atomic, write_text_atomic
from vpa_drake.paths import models_dir
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.sim.scenario import Scenario

SIMULATORS = ("drake", "mujoco")
SUITES = {"eight": "motions/eight"}  # suite name -> folder of RobotMotion clips under models/


def suite_motions(suite: str) -> dict[str, RobotMotion]:
    """The suite's reference clips by action name."""
    if suite not in SUITES:
        raise InputError(f"unknown suite {suite!r}; known: {sorted(SUITES)}")
    folder = models_dir() / SUITES[suite]
    paths = sorted(folder.glob("*.npz"))
    if not paths:
        raise InputError(f"suite {suite!r} has no clips in {folder}")
    return {p.stem: RobotMotion.load(p) for p in paths}


def run_drake(policy_path: str | Path, motion: RobotMotion, scenario: Scenario, html_path: Path | None,
              decorate: Callable[[object], None] | None = None):
    """Drake run of the policy on one clip: (evaluation, RunLog)."""
    from vpa_drake.sim.policy_system import StudentPolicySystem
    from vpa_drake.sim.tracking import run_drake_tracking

    return run_drake_tracking(motion, lambda g1: StudentPolicySystem(policy_path, g1.plant, g1.model), scenario,
                              html_path=html_path, decorate=decorate)


def run_mujoco(policy_path: str | Path, motion: RobotMotion):
    """MuJoCo run of the policy on one clip: (evaluation, RunLog)."""
    from vpa_drake.rl.export import load_policy
    from vpa_drake.rl.track import rollout_policy

    evaluation, extra = rollout_policy(load_policy(policy_path), motion, through_terminations=True)
    return evaluation, extra["log"]


def verdict(drake: dict) -> dict:
    """Pass/fail of an action from its Drake run, with the failure named and timed."""
    if drake["success"]:
        return {"verdict": "pass", "failure": None, "at_s": None}
    at = drake["fell_at_s"] if drake["fell_at_s"] is not None else drake["tracking_breakdown_at_s"]
    return {"verdict": "fail", "failure": drake["failure_mode"], "at_s": at}


def verify(
    policy_path: str | Path, *, suite: str = "eight", simulators: tuple[str, ...] = SIMULATORS,
    output_dir: str | Path, scenario: Scenario | None = None, actions: list[str] | None = None,
    record: bool = True,
) -> dict:
    """Run every action of the suite in the chosen simulators; write report.json/report.md; return the report."""
    motions = suite_motions(suite)
    if actions:
        missing = set(actions) - set(motions)
        if missing:
            raise InputError(f"actions not in suite {suite!r}: {sorted(missing)}")
        motions = {k: v for k, v in motions.items() if k in actions}
    return verify_motions(policy_path, motions, title=f"{suite} suite", simulators=simulators,
                          output_dir=output_dir, scenario=scenario, record=record)


def verify_motions(
    policy_path: str | Path, motions: dict[str, RobotMotion], *, title: str,
    simulators: tuple[str, ...] = SIMULATORS, output_dir: str | Path, scenario: Scenario | None = None,
    record: bool = True, decorate: Callable[[str, object], None] | None = None,
) -> dict:
    """Verify named reference motions; write report.json/report.md in output_dir; return the report.

    `decorate(name, meshcat)`, if given, adds to each Drake recording before it is saved (e.g. the human).
    """
    unknown = set(simulators) - set(SIMULATORS)
    if unknown or "drake" not in simulators:
        raise InputError(f"--simulators must include drake and be among {SIMULATORS}, got {list(simulators)}")
    from vpa_drake.rl.export import load_policy

    policy = load_policy(policy_path)  # refuse a bad file before any work
    output_dir = Path(output_dir)
    scenario = dataclasses.replace(scenario or Scenario(), record_meshcat=record)
    results = {}
    for name, motion in tqdm(motions.items(), desc=f"verify {title}", unit="action"):
        entry = {"clip_duration_s": motion.duration_s}
        html = output_dir / f"{name}_drake.html" if record else None
        hook = None if decorate is None else (lambda meshcat, name=name: decorate(name, meshcat))
        entry["drake"], log = run_drake(policy_path, motion, scenario, html, hook)
        log.save(output_dir / f"{name}_drake_log.npz")
        if html is not None:
            entry["drake"]["meshcat_html"] = html.name
        if "mujoco" in simulators:
            entry["mujoco"], mj_log = run_mujoco(policy_path, motion)
            if mj_log is not None:
                mj_log.save(output_dir / f"{name}_mujoco_log.npz")
            entry["drake_minus_mujoco_mpjpe_mm"] = entry["drake"]["mpjpe_mm"] - entry["mujoco"]["mpjpe_mm"]
        entry.update(verdict(entry["drake"]))
        results[name] = entry
    report = {
        "title": title,
        "policy": str(policy_path),
        "policy_kind": policy.meta.get("kind"),
        "simulators": list(simulators),
        "scenario": dataclasses.asdict(scenario),
        "created": time.strftime("%Y-%m-%d %H:%M:%S"),
        "actions": results,
        "summary": summarize(results, simulators),
    }
    write_json_atomic(output_dir / "report.json", report)
    write_text_atomic(output_dir / "report.md", report_markdown(report))
    return report


def summarize(results: dict, simulators: tuple[str, ...]) -> dict:
    """Suite-level figures: passes and mean MPJPE per simulator."""
    summary = {"actions": len(results), "passed": sum(r["verdict"] == "pass" for r in results.values())}
    for sim in simulators:
        runs = [r[sim] for r in results.values()]
        summary[f"{sim}_mean_mpjpe_mm"] = float(np.mean([r["mpjpe_mm"] for r in runs]))
        summary[f"{sim}_mean_mpjpe_root_relative_mm"] = float(np.mean([r["mpjpe_root_relative_mm"] for r in runs]))
        summary[f"{sim}_completed"] = sum(bool(r["success"]) for r in runs)
    summary["drake_realtime_factor_mean"] = float(np.mean([r["drake"]["realtime_factor"] for r in results.values()]))
    return summary


def _fmt(value, digits: int = 1) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def report_markdown(report: dict) -> str:
    """The report as a page a person reads: verdicts first, then the figures."""
    s, sims = report["summary"], report["simulators"]
    lines = [
        f"# Verification report: {report['title']}",
        "",
        f"Policy `{report['policy']}` ({report['policy_kind']}); simulators: {', '.join(sims)}; "
        f"{report['created']}.",
        "",
        f"**{s['passed']} of {s['actions']} actions pass in Drake.** Mean MPJPE "
        + "; ".join(f"{sim} {s[f'{sim}_mean_mpjpe_mm']:.1f} mm" for sim in sims)
        + f" (paper: 82.45 mm). Drake runs at {s['drake_realtime_factor_mean']:.1f}x real time.",
        "",
        "| action | verdict | failure (time) | Drake MPJPE mm | root-rel. mm | "
        + ("MuJoCo MPJPE mm | gap mm | " if "mujoco" in sims else "")
        + "CoP margin mm: min / 5th pct | foot slip m | peak force N | RTF |",
        "|---|---|---|---|---|" + ("---|---|" if "mujoco" in sims else "") + "---|---|---|---|",
    ]
    for name, r in report["actions"].items():
        d = r["drake"]
        failure = "" if r["failure"] is None else f"{r['failure']} ({_fmt(r['at_s'], 2)} s)"
        margin = "–" if d["min_support_margin_m"] is None else (
            f"{1000 * d['min_support_margin_m']:.1f} / {1000 * d['support_margin_p5_m']:.1f}")
        row = [name, r["verdict"].upper(), failure, _fmt(d["mpjpe_mm"]), _fmt(d["mpjpe_root_relative_mm"])]
        if "mujoco" in sims:
            row += [_fmt(r["mujoco"]["mpjpe_mm"]), _fmt(r["drake_minus_mujoco_mpjpe_mm"])]
        row += [margin, _fmt(d["foot_slip_m"], 3), _fmt(d["peak_contact_force_n"], 0), _fmt(d["realtime_factor"])]
        lines.append("| " + " | ".join(row) + " |")
    groups = list(robot.KEYPOINT_GROUPS)
    lines += ["", "## MPJPE per joint group (mm), the paper's Table 4 columns", "",
              "| action | simulator | " + " | ".join(groups) + " |", "|---|---|" + "---|" * len(groups)]
    for name, r in report["actions"].items():
        for sim in sims:
            by_group = r[sim]["mpjpe_by_group_mm"]
            lines.append(f"| {name} | {sim} | " + " | ".join(_fmt(by_group[g]) for g in groups) + " |")
    lines += ["", "Failure modes (the paper's): *loss of balance* (fell after the centre of pressure reached the "
              "support edge once), *unstable recovery* (fell after the CoP came back from the edge and reached it "
              "again), *tracking breakdown* (mean keypoint deviation over 0.5 m without a fall). Recordings: "
              "`<action>_drake.html` (open offline in a browser).", ""]
    return "\n".join(lines)
