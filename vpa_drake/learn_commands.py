"""`vpa learn` (one video or mocap file: adapt the policy until Drake passes it); `vpa run --learn` chains it."""

from __future__ import annotations

import argparse
import sys


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `learn` command."""
    p = sub.add_parser("learn", help="learn a new action from one video or mocap file until it passes in Drake",
                       description="Pose -> retarget -> verify the base policy in Drake; if the clip fails, fine-tune "
                                   "the base's teacher (PPO) and student (DAgger) on it beside a replay of the training "
                                   "motions, verifying the student in Drake every round, until it passes with the "
                                   "eight actions still passing, or the budget is spent. SIGINT/SIGTERM save; "
                                   "--resume continues; a second run on the same clip goes on from the adapted policy.")
    p.add_argument("input", help="video (.mp4 ...), image or image folder, .bvh, .c3d or .npz")
    add_learn_arguments(p)
    p.add_argument("--policy", default=None, help="base student policy with checkpoints/ beside it "
                                                  "(default: the committed student)")
    p.add_argument("--kind", default=None, help="input type (bvh, c3d, npz, video) when the extension misleads")
    p.add_argument("--fov-deg", type=float, default=None, help="camera field of view across the long side (video)")
    p.add_argument("--retargeter", choices=("network", "ik"), default="network",
                   help="human -> G1: the learned network with its limb stage (default) or the Drake IK ground truth")
    p.add_argument("--gate", default=None, help="verification gate YAML (default: systems/verify.yaml)")
    p.add_argument("--output", required=True, help="output folder (a learn's own: before/, learn/, after/, policy/)")
    p.set_defaults(func=run_learn)


def add_learn_arguments(p: argparse.ArgumentParser) -> None:
    """The options `vpa learn` and `vpa run --learn` share."""
    p.add_argument("--budget-min", type=float, default=None,
                   help="wall time of the adaptation in minutes (default: systems/learn.yaml's, 20)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted learn in --output")
    p.add_argument("--library", default=None, help="motion library whose train split joins the replay (default: the "
                                                   "one the base policy's teacher trained on, where it is here)")
    p.add_argument("--no-library", action="store_true", help="replay the eight actions only")
    p.add_argument("--learn-config", default=None, help="learn settings YAML (default: systems/learn.yaml)")


def run_learn(args: argparse.Namespace) -> int:
    """`vpa learn` / `vpa run --learn` on parsed arguments: 0 on success, 128 + the signal's number when SIGINT or
    SIGTERM stopped it (state saved)."""
    from vpa_drake.gate import load_gate
    from vpa_drake.learn import Interrupted, learn, load_learn_config

    try:
        report = learn(args.input, args.output, budget_min=args.budget_min, policy=args.policy,
                       config=load_learn_config(args.learn_config), resume=args.resume,
                       library="" if args.no_library else args.library, kind=args.kind, fov_deg=args.fov_deg,
                       retargeter=args.retargeter, gate=load_gate(args.gate))
    except Interrupted as stop:
        print(f"vpa learn: {stop}: stopped with its state saved in {args.output}/learn; "
              f"`vpa learn {args.input} --output {args.output} --resume` continues", file=sys.stderr)
        return 128 + stop.signum
    print(f"report: {args.output}/report.md" + (f"; adapted student: {args.output}/{report['policy']}"
                                                 if report["policy"] else ""))
    return 0
