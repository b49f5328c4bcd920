"""What `vpa learn` reports: report.json (before vs after, every round), report.md (the same for a person) and
progress.png (the clip's MPJPE and verdict, and the regression set's passes, over the adaptation's wall time)."""

from __future__ import annotations

import dataclasses
import os
import time
from pathlib import Path

from vpa_drake.fileio import atomic_path
from vpa_drake.gate import Gate

REPORT_FORMAT = "vpa-drake-learn-report/1"
# report.md's figure columns for the clip: (header, key, digits, scale).
CLIP_COLUMNS = (
    ("MPJPE mm", "mpjpe_mm", 1, 1.0),
    ("root-rel. mm", "mpjpe_root_relative_mm", 1, 1.0),
    ("stance slip mm p95", "stance_slip_mm_p95", 0, 1.0),
    ("touchdown BW p99", "touchdown_peak_body_weights_p99", 2, 1.0),
    ("torque sat. %", "torque_saturation_fraction", 1, 100.0),
    ("self-coll. s", "self_collision_s", 2, 1.0),
)


def learn_report(state, gate: Gate, *, policy: str | None) -> dict:
    """The report of a learn (`state`: a learn.LearnState) whose adapted student, if any, is `policy`."""
    last = state.history[-1] if state.history else None
    after = {} if last is None else last["clip"]
    report = {
        "format": REPORT_FORMAT,
        "title": f"vpa learn {Path(state.input).name}",
        "created": time.strftime("%Y-%m-%d %H:%M:%S"),
        "input": state.input,
        "clip_sha256": state.clip_sha256,
        "options": state.options,
        "base_policy": state.base_policy,
        "policy": policy,
        "result": state.status,
        "budget_s": state.budget_s,
        "spent_s": round(state.spent_s, 1),
        "adaptation_s": round(state.total_s, 1),
        "samples": state.samples,
        "teacher_samples": state.teacher_samples,
        "student_samples": state.student_samples,
        "rounds": state.rounds,
        "library": state.library,
        "gate": dataclasses.asdict(gate),
        "clips": {n: {"before": state.before[n], "after": after.get(n)} for n in state.clips},
        "regression": {
            "needed": state.regression_needed,
            "before": state.regression_before or None,
            "after": None if last is None else last["regression"],
        },
        "recordings": {
            "before": [f"before/{n}_drake.html" for n in state.clips],
            "after": [f"after/{n}_drake.html" for n in state.clips] if last is not None else [],
        },
        "history": [
            {k: e[k] for k in ("round", "elapsed_s", "samples", "clip_passed", "passed")}
            | {
                "clip": {n: {k: c[k] for k in ("verdict", "failures", "mpjpe_mm")} for n, c in e["clip"].items()},
                "regression": None if e["regression"] is None else {k: e["regression"][k] for k in ("passed", "of")},
            }
            for e in state.history
        ],
        "progress_plot": "progress.png",
    }
    report["summary"] = summary_line(report)
    return report


def _mpjpe(figures: dict) -> str:
    return " / ".join(f"{c['mpjpe_mm']:.0f}" for c in figures.values())


def summary_line(report: dict) -> str:
    """One sentence: what the learn achieved."""
    name = Path(report["input"]).name
    if report["result"] == "base passes":
        return f"The base policy already passes {name} in Drake; nothing was learned."
    before = {n: c["before"] for n, c in report["clips"].items()}
    if not report["rounds"]:
        return (
            f"The budget of {report['budget_s'] / 60:.1f} min left no time for a training round; {name} still "
            f"fails in Drake (MPJPE {_mpjpe(before)} mm)."
        )
    after = {n: c["after"] for n, c in report["clips"].items()}
    reg = report["regression"]["after"]
    regression = "" if reg is None else f"; regression set {reg['passed']} of {reg['of']} (needed {reg['needed']})"
    spent = f"{report['adaptation_s'] / 60:.1f} min, {report['samples'] / 1e6:.2f} M samples, {report['rounds']} rounds"
    change = f"MPJPE {_mpjpe(before)} -> {_mpjpe(after)} mm"
    if report["result"] == "passed":
        return f"After {spent}, the adapted student passes {name} in Drake ({change}{regression})."
    failures = sorted({f for c in after.values() for f in c["failures"]})
    clip = f"passes {name}" if not failures else f"still fails {name} ({', '.join(failures)})"
    return f"The budget ran out after {spent}: the adapted student {clip} in Drake ({change}{regression})."


def _fmt(value, digits: int, scale: float = 1.0) -> str:
    return "–" if value is None else f"{scale * value:.{digits}f}"


def _verdict(c: dict) -> str:
    if c["verdict"] == "pass":
        return "PASS"
    return ", ".join(c["failures"]) + ("" if c["at_s"] is None else f" ({c['at_s']:.2f} s)")


def _action_cell(r: dict | None) -> str:
    if r is None:
        return "–"
    return f"{'PASS' if r['verdict'] == 'pass' else ', '.join(r['failures'])} ({r['mpjpe_mm']:.0f} mm)"


def report_markdown(report: dict) -> str:
    """The report as a page a person reads: the outcome, the clip and the regression set before vs after, the rounds."""
    lines = [
        f"# {report['title']}",
        "",
        report["summary"],
        "",
        f"Input `{report['input']}` (SHA-256 {report['clip_sha256'][:12]}…); base policy `{report['base_policy']}`"
        + (f"; adapted student `{report['policy']}`" if report["policy"] else "")
        + f". {report['created']}.",
        "",
        "## The clip in Drake, before and after",
        "",
        "| stretch | policy | verdict | " + " | ".join(c[0] for c in CLIP_COLUMNS) + " |",
        "|---|---|---|" + "---|" * len(CLIP_COLUMNS),
    ]
    for name, c in report["clips"].items():
        for when in ("before", "after"):
            if c[when] is not None:
                cells = [_fmt(c[when][key], digits, scale) for _, key, digits, scale in CLIP_COLUMNS]
                lines.append(f"| {name} | {when} | {_verdict(c[when])} | " + " | ".join(cells) + " |")
    reg = report["regression"]
    if reg["before"] is not None:
        lines += [
            "",
            f"## The regression set (needed: {reg['needed']} passes)",
            "",
            "| action | before | after |",
            "|---|---|---|",
        ]
        for name, b in reg["before"]["actions"].items():
            a = None if reg["after"] is None else reg["after"]["actions"][name]
            lines.append(f"| {name} | {_action_cell(b)} | {_action_cell(a)} |")
        after = "–" if reg["after"] is None else f"{reg['after']['passed']} of {reg['after']['of']}"
        lines.append(f"| **passes** | {reg['before']['passed']} of {reg['before']['of']} | {after} |")
    if report["history"]:
        lines += [
            "",
            "## Rounds (every round's student verified in Drake)",
            "",
            "| round | adaptation min | samples M | clip verdict | MPJPE mm | regression passes |",
            "|---|---|---|---|---|---|",
        ]
        for e in report["history"]:
            verdicts = "; ".join(
                f"{n}: {'pass' if c['verdict'] == 'pass' else ', '.join(c['failures'])}" for n, c in e["clip"].items()
            )
            regression = "–" if e["regression"] is None else f"{e['regression']['passed']} of {e['regression']['of']}"
            lines.append(
                f"| {e['round']} | {e['elapsed_s'] / 60:.1f} | {e['samples'] / 1e6:.2f} | {verdicts} | "
                f"{_mpjpe(e['clip'])} | {regression} |"
            )
    lines += [
        "",
        f"Budget {report['budget_s'] / 60:.1f} min (this run used {report['spent_s'] / 60:.1f}); "
        f"samples: teacher {report['teacher_samples'] / 1e6:.2f} M, student {report['student_samples'] / 1e6:.2f} M"
        + (f"; replay with the motion library `{report['library']}`" if report["library"] else "")
        + ".",
        "",
        "Recordings (open offline in a browser): "
        + ", ".join(f"`{p}`" for p in report["recordings"]["before"] + report["recordings"]["after"])
        + f"; progress over time: `{report['progress_plot']}`.",
        "",
    ]
    return "\n".join(lines)


def plot_progress(report: dict, path: str | os.PathLike) -> None:
    """progress.png: each stretch's MPJPE in Drake over the adaptation's wall time (before at 0), passes and fails
    marked, with the gate's limit; below, the regression set's passes where they were verified."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, height_ratios=(2, 1), constrained_layout=True)
    for name, c in report["clips"].items():
        points = [(0.0, c["before"])] + [(e["elapsed_s"] / 60, e["clip"][name]) for e in report["history"]]
        t = [p[0] for p in points]
        top.plot(t, [p[1]["mpjpe_mm"] for p in points], "-", label=name)
        for x, figures in points:
            passed = figures["verdict"] == "pass"
            top.plot(
                x, figures["mpjpe_mm"], "o" if passed else "x", color="tab:green" if passed else "tab:red", markersize=8
            )
    top.axhline(report["gate"]["max_mpjpe_mm"], color="grey", linestyle="--", label="gate: max MPJPE")
    top.set_ylabel("MPJPE in Drake (mm)")
    top.set_title(f"{report['title']}: {report['result']} (o pass, x fail)")
    top.legend(loc="best", fontsize=8)
    reg = report["regression"]
    if reg["before"] is not None:
        measured = [(0.0, reg["before"]["passed"])] + [
            (e["elapsed_s"] / 60, e["regression"]["passed"]) for e in report["history"] if e["regression"] is not None
        ]
        bottom.plot([m[0] for m in measured], [m[1] for m in measured], "s-", color="tab:blue")
        bottom.axhline(reg["needed"], color="grey", linestyle="--", label="needed")
        bottom.set_ylim(-0.5, reg["before"]["of"] + 0.5)
        bottom.legend(loc="best", fontsize=8)
    bottom.set_ylabel("regression passes")
    bottom.set_xlabel("adaptation wall time (min)")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
