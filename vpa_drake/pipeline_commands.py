"""`vpa run` (one video or mocap file, end to end; `--learn` goes on into `vpa learn`), `vpa batch` (a folder of
them, as Ray tasks) and `vpa demo` (the eight construction actions)."""

from __future__ import annotations

import argparse

from vpa_drake.errors import InputError
from vpa_drake.learn_commands import add_learn_arguments, run_learn
from vpa_drake.robots import ROBOTS, RobotSpec
from vpa_drake.validation import COUNT, FOV_DEG, SEED


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `run`, `batch` and `demo` commands."""
    run = sub.add_parser(
        "run",
        help="video/BVH/C3D/npz -> human motion -> G1 -> policy verified in Drake -> report",
        description="The whole pipeline on one input; writes motions, report, Meshcat and plots. "
        "Exit status 0 when every action passes in Drake, 1 when one fails, 2 bad input.",
    )
    run.add_argument("input", help="video (.mp4 ...), image or image folder, .bvh, .c3d or .npz")
    run.add_argument("--kind", default=None, help="input type (bvh, c3d, npz, video) when the extension misleads")
    run.add_argument("--fov-deg", type=FOV_DEG, default=None, help="camera field of view across the long side (video)")
    run.add_argument(
        "--retargeter",
        choices=("network", "ik"),
        default=None,  # pipeline.RETARGETERS (a test keeps them equal)
        help="human -> robot: the learned network with its limb stage (default where the robot has "
        "one committed: the G1) or the Drake IK ground truth (the default for the H1)",
    )
    run.add_argument(
        "--robot",
        choices=sorted(ROBOTS),
        default="g1",
        help="the robot (default g1); another is retargeted and shown in Meshcat, not tracked",
    )
    _common(run)
    run.add_argument("--learn", action="store_true", help="if the policy fails the clip, learn it (`vpa learn`)")
    add_learn_arguments(run)
    run.set_defaults(func=_run)
    batch = sub.add_parser(
        "batch",
        help="`vpa run` on every file of a folder as Ray tasks (local Ray or a cluster)",
        description="Run the pipeline on each input file of INPUT_DIR in its own Ray task; a bad "
        "file is a failed row, finished files are skipped on a rerun; writes "
        "OUTPUT/summary.md and OUTPUT/summary.json, and each file's outputs in "
        "OUTPUT/<file>/. Needs the batch extra (pip install -e .[batch]). Exit status "
        "0 when every file passes in Drake, 1 when one fails or errors, 2 bad input.",
    )
    batch.add_argument("input_dir", help="folder of inputs (.bvh, .c3d, .npz, DeepMimic .txt, videos, images)")
    batch.add_argument(
        "--address",
        default=None,
        help="a running Ray cluster (auto, HOST:PORT or ray://HOST:PORT); default: a local Ray on 127.0.0.1",
    )
    batch.add_argument("--num-cpus", type=COUNT, default=None, help="CPUs of the local Ray (default: all)")
    batch.add_argument(
        "--retargeter",
        choices=("network", "ik"),
        default="network",  # pipeline.RETARGETERS
        help="human -> G1: the network with its limb stage (default) or the Drake IK ground truth",
    )
    _common(batch)
    batch.set_defaults(func=_batch)
    demo = sub.add_parser(
        "demo",
        help="the eight construction actions end to end, on a fresh machine (no data needed)",
        description="Generate the eight evaluated construction actions, retarget them with the "
        "network and verify the committed student policy on each in Drake.",
    )
    demo.add_argument("--seed", type=SEED, default=0, help="seed of the generated human motions")
    _common(demo)
    demo.set_defaults(func=_demo)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policy", default=None, help="exported policy (default: the committed student)")
    p.add_argument("--simulators", default="drake", help="comma-separated: drake (default) or mujoco,drake")
    p.add_argument("--gate", default=None, help="verification gate YAML (default: systems/verify.yaml)")
    p.add_argument("--output", required=True, help="output folder (replaced as a whole when the run completes)")


def _checked(args: argparse.Namespace, inputs: tuple, robot: RobotSpec | None = None) -> tuple:
    """(policy path, simulators, gate) after every check that needs no work: the policy loads and fits `robot` (a
    vpa_drake.robots spec, the G1 by default; for another robot a policy is optional, and one given must be its),
    the simulators are known, the gate loads, the output folder can take the result."""
    from vpa_drake.gate import load_gate
    from vpa_drake.pipeline import resolve_policy
    from vpa_drake.rl.export import load_policy
    from vpa_drake.robots import G1
    from vpa_drake.sim.verify import SIMULATORS
    from vpa_drake.validation import check_output_dir, parse_simulators

    robot = robot or G1
    simulators = parse_simulators(args.simulators, SIMULATORS, required="drake")
    policy = resolve_policy(args.policy) if robot is G1 or args.policy is not None else None
    if policy is not None:
        load_policy(policy, robot=robot)  # a G1 policy is refused on another robot, saying so
    gate = load_gate(args.gate)
    policy_files = (policy, policy.with_suffix(".json")) if policy is not None else ()
    check_output_dir(args.output, inputs=(*inputs, *policy_files, args.gate))
    return policy, simulators, gate


def _run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from vpa_drake.cli import verdict_exit
    from vpa_drake.fileio import staged_dir
    from vpa_drake.pipeline import default_retargeter, run_pipeline
    from vpa_drake.pose.readers import motion_kind
    from vpa_drake.retarget.network import load_net
    from vpa_drake.robots import G1, get_robot

    if args.learn:
        if args.robot != "g1":
            raise InputError(f"--learn trains G1 policies only; --robot {args.robot} is retargeted, not tracked")
        return run_learn(args)
    given = [
        o
        for o, v in (
            ("--budget-min", args.budget_min),
            ("--resume", args.resume),
            ("--library", args.library),
            ("--no-library", args.no_library),
            ("--learn-config", args.learn_config),
        )
        if v
    ]
    if given:
        raise InputError(f"{', '.join(given)} only go with --learn")
    if not Path(args.input).exists():
        raise InputError(f"input not found: {args.input}")
    motion_kind(args.input, args.kind)
    robot = get_robot(args.robot)
    retargeter = args.retargeter or default_retargeter(robot)
    if retargeter == "network":
        load_net(robot=robot)  # before any work: the robot has a network
    policy, simulators, gate = _checked(args, (args.input,), robot)
    with staged_dir(args.output) as out:
        report = run_pipeline(
            args.input,
            out,
            policy=policy,
            simulators=simulators,
            kind=args.kind,
            fov_deg=args.fov_deg,
            retargeter=retargeter,
            gate=gate,
            robot=robot,
        )
    if robot is not G1:  # retargeted and shown, not tracked: no verdict
        print(f"output: {args.output}/report.json")
        return 0
    print(f"report: {args.output}/report.md")
    return verdict_exit(report["summary"]["passed"], report["summary"]["actions"])


def _demo(args: argparse.Namespace) -> int:
    from vpa_drake.cli import verdict_exit
    from vpa_drake.fileio import staged_dir
    from vpa_drake.pipeline import run_demo

    policy, simulators, gate = _checked(args, ())
    with staged_dir(args.output) as out:
        report = run_demo(out, policy=policy, simulators=simulators, seed=args.seed, gate=gate)
    print(f"report: {args.output}/report.md")
    return verdict_exit(report["summary"]["passed"], report["summary"]["actions"])


def _batch(args: argparse.Namespace) -> int:
    from vpa_drake.batch import BatchOptions, run_batch
    from vpa_drake.cli import verdict_exit

    def show(row) -> None:
        extra = f" ({row.failure})" if row.failure else ""
        when = " [earlier run]" if row.skipped else f" [{row.wall_s:.0f} s]"
        print(f"{row.file}: {row.verdict or 'error'}{extra}{when}", flush=True)

    options = BatchOptions(policy=args.policy, simulators=args.simulators, retargeter=args.retargeter, gate=args.gate)
    rows = run_batch(
        args.input_dir, args.output, options=options, address=args.address, num_cpus=args.num_cpus, on_row=show
    )
    passed = sum(r.verdict == "pass" for r in rows)
    errors = sum(r.status == "error" for r in rows)
    print(
        f"{len(rows)} files: {passed} pass, {len(rows) - passed - errors} fail, {errors} errors; "
        f"summary: {args.output}/summary.md"
    )
    return verdict_exit(passed, len(rows))
