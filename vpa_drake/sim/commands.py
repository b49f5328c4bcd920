"""`vpa stand`: hold the default pose after a small drop, in Drake or MuJoCo."""

from __future__ import annotations

import argparse
import json


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `stand` command."""
    p = sub.add_parser("stand", help="hold the default pose after a small drop (Drake or MuJoCo); write metrics.json",
                       description=__doc__)
    p.add_argument("--simulator", choices=("drake", "mujoco"), default="drake")
    p.add_argument("--scenario", default=None, help="scenario YAML (default: systems/stand.yaml)")
    p.add_argument("--duration", type=float, default=None, help="simulated seconds (overrides the scenario)")
    p.add_argument("--contact-model", choices=("point", "hydroelastic_feet"), default=None)
    p.add_argument("--output", default=None, help="output folder (default: the scenario's output_dir)")
    p.set_defaults(func=_stand)


def _stand(args: argparse.Namespace) -> int:
    from vpa_drake.sim.scenario import load_scenario

    scenario = load_scenario(args.scenario, duration_s=args.duration, contact_model=args.contact_model,
                             output_dir=args.output)
    if args.simulator == "drake":
        from vpa_drake.sim.stand import run_stand_drake as run
    else:
        from vpa_drake.rl.stand_mujoco import run_stand_mujoco as run
    metrics = run(scenario, scenario.output_dir)
    print(json.dumps(metrics, indent=2))
    print(f"{'FELL' if metrics['fell'] else 'stood'} for {metrics['duration_s']:.1f} s in {args.simulator}; "
          f"wrote {scenario.output_dir}/metrics.json")
    return 0
