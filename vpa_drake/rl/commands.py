"""`vpa train teacher|student|curves`, `vpa track` and `vpa export-onnx`: training, learning curves, tracking
evaluation, and the conversion of an older TorchScript policy to ONNX."""

from __future__ import annotations

import argparse

from vpa_drake.validation import NONNEGATIVE_COUNT


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `train`, `track` and `export-onnx` commands."""
    train = subparsers.add_parser("train", help="train the tracking teacher (PPO) or student (DAgger)")
    kinds = train.add_subparsers(dest="kind", metavar="KIND", required=True)
    for kind, text in (
        ("teacher", "PPO teacher with privileged observations"),
        ("student", "DAgger student distilled from a teacher checkpoint"),
    ):
        p = kinds.add_parser(kind, help=text)
        p.add_argument(
            "--config",
            required=True,
            help="training YAML (see vpa_drake/rl/config.py); several "
            "processes: torchrun --nproc-per-node N -m vpa_drake.cli train ...",
        )
        p.add_argument("--resume", action="store_true", help="continue from RUN_DIR/latest.pt")
        p.add_argument("--max-iterations", type=NONNEGATIVE_COUNT, help="override the config's total iterations")
        p.add_argument("--run-dir", help="override the config's run_dir")
        p.add_argument("--no-progress", action="store_true", help="no progress bar")
        p.set_defaults(func=_train)
    stages = kinds.add_parser("stages", help="the training stages of the committed policies (stages.yaml)")
    stages.add_argument("--replay", metavar="STAGE", help="print the commands that re-run this stage")
    stages.set_defaults(func=_stages)
    curves = kinds.add_parser("curves", help="plot a run's learning curves as PNG")
    curves.add_argument("run_dir", help="a run folder holding progress.jsonl")
    curves.add_argument("--output", required=True, help="PNG path (e.g. docs/training/teacher_curves.png)")
    curves.add_argument(
        "--heldout",
        nargs="+",
        default=None,
        help="instead: `vpa verify --suite heldout` output folders of the run's policies over time; "
        "plots pass rate and MPJPE against samples",
    )
    curves.set_defaults(func=_curves)

    track = subparsers.add_parser(
        "track",
        help="track a RobotMotion clip with a policy in a simulator",
        description="Exit status 0 when every clip is tracked to its end, 1 when one is not, 2 bad input.",
    )
    track.add_argument("--policy", required=True, help="policy file (.onnx, or an older .pt, with its .json metadata)")
    track.add_argument(
        "--motion",
        required=True,
        nargs="+",
        help="RobotMotion .npz (or peer G1 reference .npz); several: one folder each + summary.json",
    )
    track.add_argument("--simulator", choices=["mujoco"], default="mujoco")
    track.add_argument("--output", required=True, help="output folder for metrics.json (replaced as a whole when done)")
    track.set_defaults(func=_track)

    convert = subparsers.add_parser(
        "export-onnx",
        help="convert a TorchScript policy (.pt + .json) to ONNX",
        description="Convert an older TorchScript policy to ONNX (+ .json beside it): "
        "same weights, same metadata, also in the model's metadata_props.",
    )
    convert.add_argument("--policy", required=True, help="TorchScript policy file (.pt with its .json metadata)")
    convert.add_argument("-o", "--output", required=True, help="ONNX file to write (its .json is written beside it)")
    convert.set_defaults(func=_export_onnx)


def _train(args: argparse.Namespace) -> int:
    import os

    import torch

    from vpa_drake.rl.config import load_config
    from vpa_drake.rl.train import train
    from vpa_drake.validation import check_writable_dir

    cfg = load_config(args.config)
    if args.max_iterations is not None:
        cfg.max_iterations = args.max_iterations
    if args.run_dir:
        cfg.run_dir = args.run_dir
    check_writable_dir(cfg.run_dir, "run folder")
    torch.set_num_threads(cfg.torch_threads)
    progress = train(cfg, args.kind, resume=args.resume, show_progress=not args.no_progress)
    if os.environ.get("RANK", "0") == "0":  # under torchrun: one line, from the rank that wrote the checkpoint
        print(
            f"{args.kind}: iteration {progress['iteration']}, {progress['samples']} samples, "
            f"{progress['wall_s']:.0f} s; checkpoint {cfg.run_dir}/latest.pt"
        )
    return 0


def _stages(args: argparse.Namespace) -> int:
    from vpa_drake.rl.stages import load_stages, replay_commands

    stages = load_stages()
    if args.replay:
        print("\n".join(replay_commands(stages, args.replay)))
        return 0
    for history in stages.policies:
        print(f"models/{history.policy}:")
        for s in history.stages:
            print(
                f"  {s.name:26s} {s.kind:7s} {s.recipe:18s} iterations {s.first_iteration:>5}-{s.last_iteration:<5} "
                f"{s.samples / 1e6:6.1f} M  {s.commit}  {s.about}"
            )
    return 0


def _curves(args: argparse.Namespace) -> int:
    import json

    from vpa_drake.rl.curves import milestones, plot_curves, plot_heldout_curve
    from vpa_drake.validation import check_output_file

    check_output_file(args.output, suffixes=(".png",))
    if args.heldout:
        for point in plot_heldout_curve(args.heldout, args.output):
            print(json.dumps(point))
        print(f"wrote {args.output}")
        return 0
    plot_curves(args.run_dir, args.output)
    print(f"wrote {args.output}")
    for m in milestones(args.run_dir):
        print(json.dumps(m))
    return 0


def _track(args: argparse.Namespace) -> int:
    import json

    import torch

    from vpa_drake.cli import verdict_exit
    from vpa_drake.fileio import staged_dir
    from vpa_drake.rl.clips import load_clip
    from vpa_drake.rl.export import load_policy
    from vpa_drake.rl.track import track, track_many
    from vpa_drake.validation import check_input_file, check_output_dir, check_simulated_clip

    torch.set_num_threads(1)
    load_policy(check_input_file(args.policy, "policy"))
    for path in args.motion:  # every clip before any run
        clip = load_clip(check_input_file(path, "motion"))
        check_simulated_clip(clip.duration_s, clip.num_frames, path)
    check_output_dir(args.output, inputs=(args.policy, *args.motion))
    with staged_dir(args.output) as out:
        if len(args.motion) > 1:
            summary = track_many(args.policy, args.motion, out)
        else:
            metrics = track(args.policy, args.motion[0], out)
    if len(args.motion) > 1:
        print(json.dumps(summary, indent=1))
        return verdict_exit(summary["completed"], summary["clips"])
    print(
        json.dumps({k: metrics[k] for k in ("mpjpe_mm", "mpjpe_root_relative_mm", "success", "fell_at_s", "run_check")})
    )
    return verdict_exit(int(metrics["success"]), 1)


def _export_onnx(args: argparse.Namespace) -> int:
    from pathlib import Path

    from vpa_drake.rl.export import convert_policy
    from vpa_drake.validation import check_output_file

    check_output_file(args.output, inputs=(args.policy,), suffixes=(".onnx",))
    convert_policy(args.policy, args.output)
    print(f"wrote {args.output} and {Path(args.output).with_suffix('.json')}")
    return 0
