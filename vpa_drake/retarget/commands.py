"""`vpa retarget`, `vpa retarget-all`, `vpa train-retargeter`, `vpa eval-retarget`."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the retargeting commands."""
    p = subparsers.add_parser("retarget", help="HumanMotion .npz -> G1 RobotMotion .npz (IK or the network)")
    p.add_argument("input", type=Path, help="HumanMotion .npz (or any file `vpa pose` reads: BVH, C3D, npz)")
    p.add_argument("-o", "--output", type=Path, required=True, help="RobotMotion .npz to write")
    p.add_argument("--method", choices=("ik", "net"), default="ik")
    p.add_argument("--fps", type=float, default=50.0, help="output rate (the human motion is resampled); 0 = as is")
    p.add_argument("--weights", type=Path, default=None, help="network checkpoint (default: models/retarget/)")
    p.add_argument("--preview", type=Path, default=None, help="write a Meshcat HTML of robot beside human")
    p.add_argument("--report", type=Path, default=None, help="write the run's report as JSON")
    p.set_defaults(func=_retarget)

    p = subparsers.add_parser("retarget-all", help="IK-retarget every available clip into RobotMotion files")
    p.add_argument("-o", "--output", type=Path, required=True, help="folder; files go to <suite>/<action>.npz, "
                   "mocap/<stem>.npz")
    p.add_argument("--mocap", type=Path, default=None, help="mocap folder (default ../shared/data/mocap if present)")
    p.add_argument("--suite", default="eight", help="action suite of vpa_drake.actions ('' = none)")
    p.add_argument("--no-mocap", action="store_true", help="only the action suite")
    p.add_argument("--seed", type=int, default=0, help="seed of the action suite")
    p.add_argument("--fps", type=float, default=50.0)
    p.set_defaults(func=_retarget_all)


def _read_human(path: Path):
    from vpa_drake.errors import InputError
    from vpa_drake.pose.motion import HumanMotion
    from vpa_drake.pose.readers import read_motion

    if not path.exists():
        raise InputError(f"{path}: no such file")
    if path.suffix.lower() == ".npz":
        try:
            return HumanMotion.load(path)
        except InputError as err:
            if "not a HumanMotion file" not in str(err):
                raise
    return read_motion(path)


def _retarget(args: argparse.Namespace) -> int:
    import json

    from vpa_drake.fileio import write_json_atomic

    human = _read_human(args.input)
    fps = args.fps or None
    if args.method == "ik":
        from vpa_drake.retarget.ik import IKConfig, retarget_ik

        motion, report = retarget_ik(human, IKConfig(fps=fps), progress=True)
        summary = report.to_dict()
    else:
        from vpa_drake.retarget.network import load_retargeter

        net = load_retargeter(args.weights)
        motion = net.retarget(human, fps=fps)
        summary = {"frames": motion.num_frames, "fps": motion.fps, "method": "net"}
    motion.save(args.output)
    if args.report:
        write_json_atomic(args.report, summary)
    if args.preview:
        from vpa_drake.retarget.preview import write_preview

        write_preview(motion, human, args.preview)
    print(json.dumps(summary, indent=2))
    print(f"wrote {args.output}" + (f" and {args.preview}" if args.preview else ""))
    return 0


def _retarget_all(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from vpa_drake.fileio import write_json_atomic
    from vpa_drake.retarget.clips import action_clips, load_clips, mocap_clips
    from vpa_drake.retarget.ik import IKConfig, IKRetargeter

    loaders = action_clips(args.suite, args.seed) if args.suite else {}
    if not args.no_mocap:
        loaders |= mocap_clips(args.mocap)
    motions, skipped = load_clips(loaders)
    retargeter = IKRetargeter(IKConfig(fps=args.fps or None))
    table = Table("clip", "frames", "ms/frame", "failed", "lowest sole mm", "stance slide mm/frame")
    reports = {}
    for name, human in motions.items():
        motion, report = retargeter.retarget(human, progress=True)
        motion.save(args.output / f"{name}.npz")
        reports[name] = report.to_dict()
        table.add_row(name, str(report.frames), f"{report.solve_ms_per_frame:.1f}", str(len(report.failed_frames)),
                      f"{report.feet.lowest_m * 1e3:.1f}", f"{report.feet.slide_mm_per_frame_mean:.2f}")
    write_json_atomic(args.output / "retarget_report.json", {"clips": reports, "skipped": skipped})
    console = Console()
    console.print(table)
    for name, why in skipped.items():
        console.print(f"skipped {name}: {why}")
    return 0
