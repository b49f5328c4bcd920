"""`vpa run` (one video or mocap file, end to end) and `vpa demo` (the eight construction actions)."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `run` and `demo` commands."""
    run = sub.add_parser("run", help="video/BVH/C3D/npz -> human motion -> G1 -> policy verified in Drake -> report",
                         description="The whole pipeline on one input; writes motions, report, Meshcat and plots.")
    run.add_argument("input", help="video (.mp4 ...), image or image folder, .bvh, .c3d or .npz")
    run.add_argument("--kind", default=None, help="input type (bvh, c3d, npz, video) when the extension misleads")
    run.add_argument("--fov-deg", type=float, default=None, help="camera field of view across the long side (video)")
    run.add_argument("--retargeter", choices=("network", "ik"), default="network",  # pipeline.RETARGETERS (a test keeps them equal)
                     help="human -> G1: the learned network with its limb stage (default) or the Drake IK ground truth")
    _common(run)
    run.set_defaults(func=_run)
    demo = sub.add_parser("demo", help="the eight construction actions end to end, on a fresh machine (no data needed)",
                          description="Generate the eight evaluated construction actions, retarget them with the "
                                      "network and verify the committed student policy on each in Drake.")
    demo.add_argument("--seed", type=int, default=0, help="seed of the generated human motions")
    _common(demo)
    demo.set_defaults(func=_demo)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policy", default=None, help="exported policy (default: the committed student)")
    p.add_argument("--simulators", default="drake", help="comma-separated: drake (default) or mujoco,drake")
    p.add_argument("--gate", default=None, help="verification gate YAML (default: systems/verify.yaml)")
    p.add_argument("--output", required=True, help="output folder")


def _run(args: argparse.Namespace) -> int:
    from vpa_drake.pipeline import run_pipeline

    from vpa_drake.gate import load_gate

    run_pipeline(args.input, args.output, policy=args.policy, simulators=tuple(args.simulators.split(",")),
                 kind=args.kind, fov_deg=args.fov_deg, retargeter=args.retargeter, gate=load_gate(args.gate))
    return 0


def _demo(args: argparse.Namespace) -> int:
    from vpa_drake.pipeline import run_demo

    from vpa_drake.gate import load_gate

    run_demo(args.output, policy=args.policy, simulators=tuple(args.simulators.split(",")), seed=args.seed,
             gate=load_gate(args.gate))
    return 0
