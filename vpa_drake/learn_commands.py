"""`vpa learn` (one video or mocap file: adapt the policy until Drake passes it); `vpa run --learn` chains it.

Exit status as every command (vpa_drake/cli.py): 0 the clip passes (the base already did, or the adapted student),
1 the budget ran out with the clip still failing, 2 bad input (checked before any work), 130/143 SIGINT/SIGTERM
(the learn's state saved: `--resume` continues).
"""

from __future__ import annotations

import argparse
import sys

from vpa_drake.learn import MAX_BUDGET_MIN
from vpa_drake.validation import FOV_DEG, number

BUDGET_MIN = number(0.0, MAX_BUDGET_MIN, lo_open=True)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `learn` command."""
    p = sub.add_parser(
        "learn",
        help="learn a new action from one video or mocap file until it passes in Drake",
        description="Pose -> retarget -> verify the base policy in Drake; if the clip fails, fine-tune "
        "the base's teacher (PPO) and student (DAgger) on it beside a replay of the training "
        "motions, verifying the student in Drake every round, until it passes with the "
        "eight actions still passing, or the budget is spent. SIGINT/SIGTERM save; "
        "--resume continues; a second run on the same clip goes on from the adapted policy. "
        "Exit status 0 when the clip passes, 1 when the budget ran out first, 2 bad input.",
    )
    p.add_argument("input", help="video (.mp4 ...), image or image folder, .bvh, .c3d or .npz")
    add_learn_arguments(p)
    p.add_argument(
        "--policy",
        default=None,
        help="base student policy with checkpoints/ beside it (default: the committed student)",
    )
    p.add_argument("--kind", default=None, help="input type (bvh, c3d, npz, video) when the extension misleads")
    p.add_argument("--fov-deg", type=FOV_DEG, default=None, help="camera field of view across the long side (video)")
    p.add_argument(
        "--retargeter",
        choices=("network", "ik"),
        default="network",
        help="human -> G1: the learned network with its limb stage (default) or the Drake IK ground truth",
    )
    p.add_argument("--gate", default=None, help="verification gate YAML (default: systems/verify.yaml)")
    p.add_argument("--output", required=True, help="output folder (a learn's own: before/, learn/, after/, policy/)")
    p.set_defaults(func=run_learn)


def add_learn_arguments(p: argparse.ArgumentParser) -> None:
    """The options `vpa learn` and `vpa run --learn` share."""
    p.add_argument(
        "--budget-min",
        type=BUDGET_MIN,
        default=None,
        help="wall time of the adaptation in minutes (default: systems/learn.yaml's, 20)",
    )
    p.add_argument("--resume", action="store_true", help="continue an interrupted learn in --output")
    p.add_argument(
        "--library",
        default=None,
        help="motion library whose train split joins the replay (default: the "
        "one the base policy's teacher trained on, where it is here)",
    )
    p.add_argument("--no-library", action="store_true", help="replay the eight actions only")
    p.add_argument("--learn-config", default=None, help="learn settings YAML (default: systems/learn.yaml)")


def run_learn(args: argparse.Namespace) -> int:
    """`vpa learn` / `vpa run --learn` on parsed arguments (see the module docstring for the exit status)."""
    from pathlib import Path

    from vpa_drake.cli import EXIT_FAIL, EXIT_PASS
    from vpa_drake.errors import InputError
    from vpa_drake.gate import load_gate
    from vpa_drake.learn import Interrupted, learn, load_learn_config
    from vpa_drake.pipeline import resolve_policy
    from vpa_drake.pose.readers import motion_kind
    from vpa_drake.rl.export import load_policy
    from vpa_drake.validation import check_writable_dir

    if getattr(args, "simulators", "drake") != "drake":
        raise InputError("--learn verifies in Drake only; --simulators goes without --learn")
    if args.library is not None and args.no_library:
        raise InputError("--library and --no-library exclude each other")
    if not Path(args.input).exists():
        raise InputError(f"input not found: {args.input}")
    motion_kind(args.input, args.kind)
    policy = resolve_policy(args.policy)
    load_policy(policy)
    gate = load_gate(args.gate)
    config = load_learn_config(args.learn_config)
    output = check_writable_dir(args.output)
    for inside in (args.input, policy, args.gate, args.learn_config):
        if inside is not None and Path(inside).resolve().is_relative_to(output.resolve()):
            raise InputError(
                f"output folder {output}: holds {inside}, which the learn would overwrite; choose another folder"
            )
    try:
        report = learn(
            args.input,
            output,
            budget_min=args.budget_min,
            policy=policy,
            config=config,
            resume=args.resume,
            library="" if args.no_library else args.library,
            kind=args.kind,
            fov_deg=args.fov_deg,
            retargeter=args.retargeter,
            gate=gate,
        )
    except Interrupted as stop:
        if (output / "learn" / "state.json").is_file():
            print(
                f"vpa learn: {stop}: stopped with its state saved in {output}/learn; "
                f"`vpa learn {args.input} --output {output} --resume` continues",
                file=sys.stderr,
            )
        else:
            print(
                f"vpa learn: {stop}: stopped before the base policy's verification was done; nothing half-written "
                "was kept (run it again)",
                file=sys.stderr,
            )
        return 128 + stop.signum
    print(
        f"report: {output}/report.md" + (f"; adapted student: {output}/{report['policy']}" if report["policy"] else "")
    )
    return EXIT_PASS if report["result"] in ("passed", "base passes") else EXIT_FAIL
