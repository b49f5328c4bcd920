"""`vpa verify --sweep`: where each action starts to fail in Drake as friction, payload, pushes and step change.

Each parameter is varied alone from the nominal scenario, from easy to hard; for every action the report
gives the first value at which the Drake run fails (and how), or "holds" if it passes the whole range.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from vpa_drake.fileio import write_json_atomic, write_text_atomic
from vpa_drake.gate import Gate
from vpa_drake.sim.scenario import Scenario
from vpa_drake.sim.verify import run_drake, suite_motions


@dataclass(frozen=True)
class SweepAxis:
    """One swept parameter: its name, the Scenario field it sets (dotted for nested), unit, values easy to hard."""

    name: str
    field: str
    unit: str
    values: tuple[float, ...]

    def apply(self, scenario, value: float):
        """The scenario (or nested config) with this parameter set to `value`."""
        head, _, rest = self.field.partition(".")
        if not rest:
            return dataclasses.replace(scenario, **{head: value})
        nested = dataclasses.replace(self, field=rest).apply(getattr(scenario, head), value)
        return dataclasses.replace(scenario, **{head: nested})


# The paper caps loads at 2 kg carried and 10 kg pushed; pushes are 0.1 s on the pelvis, 2 s into the clip.
AXES = (
    SweepAxis("friction", "friction", "", (1.0, 0.7, 0.5, 0.3, 0.2)),
    SweepAxis("hand_payload", "hand_payload_kg", "kg", (0.0, 1.0, 2.0, 5.0, 10.0)),
    SweepAxis("push_force", "push.force_n", "N", (50.0, 100.0, 150.0, 200.0, 300.0)),
    SweepAxis("time_step", "time_step", "s", (0.001, 0.002, 0.004, 0.005)),
)


def sweep(
    policy_path: str | Path,
    *,
    suite: str = "eight",
    output_dir: str | Path,
    scenario: Scenario | None = None,
    actions: list[str] | None = None,
    axes: tuple[SweepAxis, ...] = AXES,
    gate: Gate | None = None,
) -> dict:
    """Run the sweep (each run judged by `gate`, default systems/verify.yaml); write sweep.json and sweep.md in
    output_dir; return the report."""
    base = dataclasses.replace(
        scenario or Scenario(),
        record_meshcat=False,
        push=dataclasses.replace((scenario or Scenario()).push, start_s=2.0, duration_s=0.1),
    )
    motions = suite_motions(suite)
    if actions:
        motions = {k: v for k, v in motions.items() if k in actions}
    results: dict = {}
    jobs = [(name, axis) for name in motions for axis in axes]
    for name, axis in tqdm(jobs, desc="sweep", unit="axis"):
        runs = []
        for value in axis.values:
            evaluation, _ = run_drake(policy_path, motions[name], axis.apply(base, value), None, gate=gate)
            runs.append(
                {
                    "value": value,
                    "success": evaluation["success"],
                    "failure": evaluation["failure_mode"],
                    "mpjpe_mm": evaluation["mpjpe_mm"],
                }
            )
            if not evaluation["success"]:
                break  # harder values are not run: the threshold is found
        first_fail = next((r for r in runs if not r["success"]), None)
        results.setdefault(name, {})[axis.name] = {
            "unit": axis.unit,
            "runs": runs,
            "fails_at": None if first_fail is None else first_fail["value"],
            "failure": None if first_fail is None else first_fail["failure"],
        }
    report = {
        "policy": str(policy_path),
        "suite": suite,
        "axes": [dataclasses.asdict(a) for a in axes],
        "actions": results,
    }
    output_dir = Path(output_dir)
    write_json_atomic(output_dir / "sweep.json", report)
    write_text_atomic(output_dir / "sweep.md", sweep_markdown(report, axes))
    return report


def sweep_markdown(report: dict, axes: tuple[SweepAxis, ...]) -> str:
    """Where each action starts to fail, one column per swept parameter."""
    lines = [
        f"# Robustness sweep: {report['suite']} suite, policy `{report['policy']}`",
        "",
        "Each cell: the first value (easy to hard) at which the Drake run fails, and how; *holds* if it passes "
        "the whole range. Ranges: " + "; ".join(f"{a.name} {list(a.values)} {a.unit}" for a in axes),
        "",
        "| action | " + " | ".join(a.name for a in axes) + " |",
        "|---|" + "---|" * len(axes),
    ]
    for name, per_axis in report["actions"].items():
        cells = []
        for axis in axes:
            r = per_axis[axis.name]
            cells.append("holds" if r["fails_at"] is None else f"{r['fails_at']:g} {axis.unit} ({r['failure']})")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
