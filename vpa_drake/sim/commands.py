"""Drake commands: `vpa stand` (hold the default pose after a small drop) and `vpa verify` (a policy on a suite)."""

from __future__ import annotations

import argparse
import json

from vpa_drake.robots import ROBOTS
from vpa_drake.validation import MAX_CLIP_S, number


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `stand` command."""
    p = sub.add_parser(
        "stand",
        help="hold the default pose after a small drop (Drake or MuJoCo); write metrics.json",
        description=__doc__,
    )
    p.add_argument("--simulator", choices=("drake", "mujoco"), default="drake")
    p.add_argument("--robot", choices=sorted(ROBOTS), default="g1", help="which robot stands (default: the G1)")
    p.add_argument("--scenario", default=None, help="scenario YAML (default: systems/stand.yaml)")
    p.add_argument(
        "--duration",
        type=number(0.0, MAX_CLIP_S, lo_open=True),
        default=None,
        help="simulated seconds (overrides the scenario)",
    )
    p.add_argument("--contact-model", choices=("point", "hydroelastic_feet"), default=None)
    p.add_argument(
        "--output",
        default=None,
        help="output folder (default: the scenario's output_dir; replaced as a whole when the run completes)",
    )
    p.set_defaults(func=_stand)

    v = sub.add_parser(
        "verify",
        help="run a policy on every action of a suite in Drake and MuJoCo; write a verdict report",
        description="Run a policy on every action of a suite in Drake (the verifier) and MuJoCo; "
        "write DIR/report.json, DIR/report.md and Meshcat recordings. Exit status 0 when "
        "every action passes in Drake, 1 when one fails, 2 bad input.",
    )
    v.add_argument(
        "--policy", required=True, help="exported policy file (.onnx, or an older .pt, with its .json metadata)"
    )
    v.add_argument(
        "--suite",
        default="eight",
        choices=("eight", "train", "heldout"),
        help="the eight actions, or the motion library's train / held-out clips",
    )
    v.add_argument("--library", default="out/library", help="motion library folder for --suite train|heldout")
    v.add_argument("--simulators", default="mujoco,drake", help="comma-separated; must include drake")
    v.add_argument("--actions", default=None, help="comma-separated subset of the suite's actions")
    v.add_argument("--scenario", default=None, help="scenario YAML for the Drake runs (default: systems/stand.yaml)")
    v.add_argument("--gate", default=None, help="verification gate YAML (default: systems/verify.yaml)")
    v.add_argument("--no-recording", action="store_true", help="skip the Meshcat HTML recordings")
    v.add_argument("--sweep", action="store_true", help="robustness sweep instead: friction, payload, push, time step")
    v.add_argument("--output", required=True, help="output folder (replaced as a whole when the run completes)")
    v.set_defaults(func=_verify)


def _stand(args: argparse.Namespace) -> int:
    from vpa_drake.fileio import staged_dir
    from vpa_drake.robots import get_robot
    from vpa_drake.sim.scenario import load_scenario
    from vpa_drake.validation import check_output_dir

    scenario = load_scenario(
        args.scenario, duration_s=args.duration, contact_model=args.contact_model, output_dir=args.output
    )
    check_output_dir(scenario.output_dir, inputs=(args.scenario,))
    if args.simulator == "drake":
        from vpa_drake.sim.stand import run_stand_drake as run
    else:
        from vpa_drake.rl.stand_mujoco import run_stand_mujoco as run
    spec = get_robot(args.robot)
    with staged_dir(scenario.output_dir) as out:
        metrics = run(scenario, out, spec)
    print(json.dumps(metrics, indent=2))
    print(
        f"the {spec.name} {'FELL' if metrics['fell'] else 'stood'} for {metrics['duration_s']:.1f} s in "
        f"{args.simulator}; wrote {scenario.output_dir}/metrics.json"
    )
    return 1 if metrics["fell"] else 0


def _verify(args: argparse.Namespace) -> int:
    from vpa_drake.cli import verdict_exit
    from vpa_drake.fileio import staged_dir
    from vpa_drake.gate import load_gate
    from vpa_drake.rl.export import load_policy
    from vpa_drake.sim.scenario import load_scenario
    from vpa_drake.sim.verify import SIMULATORS
    from vpa_drake.validation import check_input_file, check_output_dir, parse_simulators

    scenario = load_scenario(args.scenario)
    gate = load_gate(args.gate)
    simulators = parse_simulators(args.simulators, SIMULATORS, required="drake")
    actions = [a.strip() for a in args.actions.split(",")] if args.actions else None
    load_policy(check_input_file(args.policy, "policy"))
    check_output_dir(args.output, inputs=(args.policy, args.scenario, args.gate, args.library))
    if args.sweep:
        from vpa_drake.sim.sweep import sweep

        with staged_dir(args.output) as out:
            report = sweep(args.policy, suite=args.suite, output_dir=out, scenario=scenario, actions=actions, gate=gate)
        print(f"wrote {args.output}/sweep.md and sweep.json ({len(report['actions'])} actions)")
        return 0
    from vpa_drake.sim.verify import verify

    with staged_dir(args.output) as out:
        report = verify(
            args.policy,
            suite=args.suite,
            simulators=simulators,
            library=args.library,
            output_dir=out,
            scenario=scenario,
            actions=actions,
            record=not args.no_recording,
            gate=gate,
        )
    from vpa_drake.pipeline import verdict_line

    print(verdict_line(report))
    s = report["summary"]
    mujoco = f"; {s['mujoco_passed']}/{s['actions']} pass the gate in MuJoCo" if "mujoco_passed" in s else ""
    print(f"{s['passed']}/{s['actions']} pass in Drake{mujoco}; report: {args.output}/report.md")
    return verdict_exit(s["passed"], s["actions"])
