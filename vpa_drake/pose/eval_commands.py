"""`vpa train-lifter`, `vpa combine-lifters` and `vpa eval-pose`: train the 2D->3D lifter on mocap, average
several into an ensemble, score video pose."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from vpa_drake.validation import COUNT, FOV_DEG, SEED, THREADS, number

SHARED_DATA = "../shared/data"


def mocap_dirs(given) -> tuple[Path, ...]:
    """The `--mocap` folders (or a recipe's `mocap_dirs`), by default (None or empty) those of the shared recordings
    (where they are beside the repo) and pybullet's DeepMimic clips."""
    from vpa_drake.pose.deepmimic import deepmimic_motions_dir

    if given:
        return tuple(Path(p) for p in given)
    defaults = (Path(SHARED_DATA) / "mocap", deepmimic_motions_dir())
    return tuple(d for d in defaults if d is not None and d.is_dir())


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `train-lifter`, `combine-lifters` and `eval-pose` commands."""
    t = subparsers.add_parser(
        "train-lifter",
        help="train the temporal 2D->3D pose lifter on mocap seen by random virtual cameras",
        description="Train the VideoPose3D-style lifter on 2D projections of every mocap file under "
        "--mocap (BVH, C3D, named-joint npz, DeepMimic .txt), the action catalogue's generated trials and composed "
        "poses "
        "(sitting, kneeling, ...) on mocap torsos. Logs to TensorBoard, writes a checkpoint atomically. The "
        "settings are a recipe (--config, by default the committed lifter's first member); the flags below replace "
        "its values.",
    )
    t.add_argument(
        "--config",
        default=None,
        metavar="FILE",
        help="lifter recipe YAML (default: the committed lifter's, systems/training/lifter.yaml; keys: "
        "vpa_drake/pose/lifter_training.py, TrainLifterConfig)",
    )
    t.add_argument(
        "--mocap",
        nargs="+",
        default=None,
        help="folders of mocap files, searched recursively (default: the recipe's; its [] = "
        f"{SHARED_DATA}/mocap and pybullet's DeepMimic clips, pybullet_data/data/motions, where present)",
    )
    t.add_argument("-o", "--output", default=None, help="checkpoint path (default: the recipe's out)")
    t.add_argument("--log-dir", default=None, help="TensorBoard log folder (default: the recipe's log_dir)")
    t.add_argument("--steps", type=COUNT, default=None, help="optimizer steps (default: the recipe's)")
    t.add_argument(
        "--learning-rate",
        dest="learning_rate",
        type=number(0.0, 1.0, lo_open=True),
        default=None,
        help="peak of the one-cycle schedule (default: the recipe's; lower, e.g. 1e-4, to fine-tune)",
    )
    t.add_argument(
        "--init",
        default=None,
        metavar="CHECKPOINT",
        help="start from this lifter (one network or an ensemble, "
        "e.g. the committed models/pose/lifter.pt) instead of random weights: to fine-tune",
    )
    t.add_argument(
        "--own",
        nargs="+",
        default=None,
        metavar="DIR",
        help="folders of your own recordings (any mocap format, e.g. "
        "`vpa pose --calibration` outputs) that get --own-fraction of every batch; their tails are scored apart",
    )
    t.add_argument(
        "--own-fraction",
        dest="own_fraction",
        type=number(0.0, 1.0),
        default=None,
        help="share of every batch drawn from --own (default: the recipe's mix.own_fraction)",
    )
    t.add_argument("--batch-size", type=number(1, 65536, integer=True), default=None)
    t.add_argument("--seed", type=SEED, default=None, help="one seed for sampling, init and dropout")
    t.add_argument("--threads", type=THREADS, default=None, help="torch CPU threads (the machine is shared)")
    t.add_argument(
        "--hold-out",
        dest="hold_out",
        nargs="+",
        default=None,
        metavar="PATTERN",
        help="file-name patterns "
        "(e.g. 'humanoid3d_*') of whole mocap clips never trained on and scored apart, to judge a data source blind",
    )
    t.add_argument("--resume", action="store_true", help="continue the run whose state is in --log-dir/latest.pt")
    t.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    t.set_defaults(func=run_train_lifter)

    c = subparsers.add_parser(
        "combine-lifters",
        help="average independently trained lifters into one ensemble checkpoint",
        description="Write one checkpoint holding every given lifter (each trained by `vpa train-lifter`, "
        "e.g. with different --seed); the ensemble averages their estimates. Prints the held-out MPJPE of "
        "every member and of the ensemble on the same held-out mocap windows.",
    )
    c.add_argument("lifters", nargs="+", help="lifter checkpoints (at least two)")
    c.add_argument(
        "--mocap",
        nargs="+",
        default=None,
        help="the training mocap folders, for the held-out tails (default: as train-lifter's)",
    )
    c.add_argument(
        "--hold-out", dest="hold_out", nargs="+", default=(), metavar="PATTERN", help="the members' --hold-out"
    )
    c.add_argument("-o", "--output", default="models/pose/lifter.pt", help="ensemble checkpoint path")
    c.set_defaults(func=run_combine_lifters)

    e = subparsers.add_parser(
        "eval-pose",
        help="MPJPE / PA-MPJPE on the Human3.6M frames and bone-length stability on videos",
        description="Score video pose (MediaPipe baseline and the lifter side by side): MPJPE and PA-MPJPE "
        "in mm on the H36M frames (13 shared joints, root-aligned), and each bone's coefficient of "
        "variation over every video in --videos.",
    )
    e.add_argument(
        "--h36m", default=f"{SHARED_DATA}/images/h36m", help="folder with test_h36m_body3d.npz and cameras.json"
    )
    e.add_argument(
        "--videos", default=f"{SHARED_DATA}/video", help="folder of .mp4 videos for bone stability ('' to skip)"
    )
    e.add_argument(
        "--pose2sim",
        default="",
        help="Pose2Sim folder (calibration/*.qca.txt or *.toml, videos/camNN.mp4): score the "
        "monocular estimate of --reference-view against the multi-view triangulation, e.g. "
        f"{SHARED_DATA}/video/pose2sim_single_person",
    )
    e.add_argument(
        "--reference-view", dest="reference_view", default="cam01", help="the Pose2Sim view scored monocularly"
    )
    e.add_argument("--lifter", help="lifter checkpoint (default: the committed models/pose/lifter.pt)")
    e.add_argument("--fov-deg", dest="fov_deg", type=FOV_DEG, default=60.0, help="camera field of view for the videos")
    e.add_argument(
        "-o",
        "--output",
        default="eval_pose.json",
        help="JSON report (written atomically); the H36M frames' skeletons go to the same name with .png",
    )
    e.set_defaults(func=run_eval_pose)


def lifter_overrides(args: argparse.Namespace) -> dict:
    """The recipe keys (TrainLifterConfig) that `train-lifter`'s flags set: those given."""
    flags = {
        "mocap": "mocap_dirs",
        "output": "out",
        "log_dir": "log_dir",
        "steps": "steps",
        "learning_rate": "learning_rate",
        "init": "init",
        "own": "own_dirs",
        "batch_size": "batch_size",
        "seed": "seed",
        "threads": "threads",
        "hold_out": "held_out_clips",
    }
    overrides = {key: getattr(args, flag) for flag, key in flags.items() if getattr(args, flag) is not None}
    if args.own_fraction is not None:
        overrides["mix"] = {"own_fraction": args.own_fraction}
    return overrides


def run_train_lifter(args: argparse.Namespace) -> int:
    """Train and report the held-out error."""
    from dataclasses import replace

    from vpa_drake.pose.lifter_training import load_lifter_recipe, train_lifter
    from vpa_drake.validation import check_output_file, check_writable_dir

    config = load_lifter_recipe(args.config, lifter_overrides(args))
    config = replace(config, mocap_dirs=mocap_dirs(config.mocap_dirs))
    check_output_file(config.out, inputs=(config.init,), suffixes=(".pt",))
    check_writable_dir(config.log_dir, "--log-dir folder")
    summary = train_lifter(config, progress=args.progress, resume=args.resume)
    whole = f", held-out clips {summary['held_out_clips_mpjpe_mm']} mm" if config.held_out_clips else ""
    own = summary["held_out_own_mpjpe_mm"]
    if config.own_dirs:
        whole += (
            ", own recordings too short to hold a tail out" if math.isnan(own) else f", own recordings' tails {own} mm"
        )
    print(
        f"wrote {config.out}: {len(summary['clips'])} clips, held-out MPJPE {summary['held_out_mpjpe_mm']} mm "
        f"(synthetic 2D){whole}, skipped {len(summary['skipped'])}"
    )
    for line in summary["skipped"]:
        print(f"  skipped {line}")
    return 0


def run_combine_lifters(args: argparse.Namespace) -> int:
    """Combine and print each member's and the ensemble's held-out MPJPE."""
    from vpa_drake.pose.lifter_ensembles import combine_lifters
    from vpa_drake.validation import check_output_file

    check_output_file(args.output, inputs=args.lifters, suffixes=(".pt",))
    scores = combine_lifters(
        [Path(p) for p in args.lifters], Path(args.output), mocap_dirs(args.mocap), held_out_clips=tuple(args.hold_out)
    )
    for name, per_set in scores.items():
        print(f"{name}: " + ", ".join(f"held-out {k} {v:.1f} mm" for k, v in per_set.items()))
    print(f"wrote {args.output}")
    return 0


def run_eval_pose(args: argparse.Namespace) -> int:
    """Evaluate, print the tables, write the JSON."""
    from rich.console import Console
    from rich.table import Table

    from vpa_drake.fileio import write_json_atomic
    from vpa_drake.pose.evaluation import EvalConfig, evaluate, write_h36m_figure
    from vpa_drake.validation import check_output_file

    check_output_file(args.output, suffixes=(".json",))
    config = EvalConfig(
        h36m_dir=Path(args.h36m),
        video_dir=Path(args.videos) if args.videos else None,
        lifter_path=Path(args.lifter) if args.lifter else None,
        fov_deg=args.fov_deg,
        pose2sim_dir=Path(args.pose2sim) if args.pose2sim else None,
        reference_view=args.reference_view,
    )
    report = evaluate(config)
    console = Console()
    titles = {"h36m": f"Human3.6M, {len(report['h36m']['frames'])} frames"}
    if "pose2sim" in report:
        p2s = report["pose2sim"]
        titles["pose2sim"] = (
            f"Pose2Sim {p2s['reference_view']} vs {len(p2s['views'])}-view triangulation, {p2s['scored_frames']} frames"
        )
    for section, title in titles.items():
        methods = report[section]["methods"]
        console.print(_error_table(methods, f"{title} (mm; MPJPE root-aligned | PA-MPJPE)"))
        console.print(_depth_order_line(methods), soft_wrap=True)
    if "bone_length_cv" in report:
        bones = Table(title="bone-length coefficient of variation over each video, per person (mean | max over bones)")
        bones.add_column("video")
        video_methods = list(next(iter(report["bone_length_cv"].values())))
        for method in video_methods:
            bones.add_column(f"{method} mean", justify="right")
            bones.add_column(f"{method} max", justify="right")
        for video, per in report["bone_length_cv"].items():
            bones.add_row(video, *[f"{per[m][k]:.1%}" for m in video_methods for k in ("mean_cv", "max_cv")])
        console.print(bones)
    write_json_atomic(args.output, report)
    figure = Path(args.output).with_suffix(".png")
    write_h36m_figure(report["h36m"], figure)
    console.print(f"wrote {args.output} and {figure} (the H36M frames' skeletons)")
    return 0


def _depth_order_line(methods: dict) -> str:
    """One line: each method's limb depth order agreement with the reference."""
    from vpa_drake.pose.evaluation import MIN_DEPTH_ORDER_M

    parts = []
    for method, result in methods.items():
        order = result["limb_depth_order"]
        share = "n/a" if order["agreement"] is None else f"{order['agreement']:.0%}"
        parts.append(f"{method} {share} of {order['bones']}")
    return (
        f"limb depth order as in the reference (limbs whose ends are > {100 * MIN_DEPTH_ORDER_M:.0f} cm apart in "
        "depth): " + ", ".join(parts)
    )


def _error_table(methods: dict, title: str):
    """Per-joint and overall MPJPE | PA-MPJPE of every method, side by side."""
    from rich.table import Table

    table = Table(title=title)
    table.add_column("joint")
    for method in methods:
        table.add_column(f"{method} MPJPE", justify="right")
        table.add_column(f"{method} PA", justify="right")
    for joint in next(iter(methods.values()))["per_joint_mpjpe_mm"]:
        table.add_row(
            joint,
            *[f"{m[k][joint]:.1f}" for m in methods.values() for k in ("per_joint_mpjpe_mm", "per_joint_pa_mpjpe_mm")],
        )
    table.add_row("[b]all", *[f"[b]{m[k]:.1f}" for m in methods.values() for k in ("mpjpe_mm", "pa_mpjpe_mm")])
    return table
