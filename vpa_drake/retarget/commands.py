"""`vpa retarget`, `vpa retarget-all`, `vpa train-retargeter`, `vpa eval-retarget`."""

from __future__ import annotations

import argparse
from pathlib import Path

from vpa_drake.robots import ROBOTS
from vpa_drake.validation import COUNT, MAX_FPS, NONNEGATIVE_COUNT, SEED, number

RETARGET_FPS = number(1.0, MAX_FPS, zero=True)  # 0 = as is


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the retargeting commands."""
    p = subparsers.add_parser("retarget", help="HumanMotion .npz -> robot RobotMotion .npz (IK or the network)")
    p.add_argument("input", type=Path, help="HumanMotion .npz (or any file `vpa pose` reads: BVH, C3D, npz)")
    p.add_argument("-o", "--output", type=Path, required=True, help="RobotMotion .npz to write")
    _add_robot_arg(p)
    p.add_argument("--method", choices=("ik", "net"), default="ik")
    p.add_argument(
        "--fps", type=RETARGET_FPS, default=50.0, help="output rate (the human motion is resampled); 0 = as is"
    )
    p.add_argument(
        "--weights",
        type=Path,
        default=None,
        help="network checkpoint (default: the robot's committed one under models/retarget/)",
    )
    p.add_argument(
        "--limb-stage",
        action="store_true",
        help="net: align the legs and arms to the human bone directions after the network (slower)",
    )
    p.add_argument("--preview", type=Path, default=None, help="write a Meshcat HTML of robot beside human")
    p.add_argument("--report", type=Path, default=None, help="write the run's report as JSON")
    p.set_defaults(func=_retarget)

    p = subparsers.add_parser("retarget-all", help="IK-retarget every available clip into RobotMotion files")
    p.add_argument(
        "-o", "--output", type=Path, required=True, help="folder; files go to <suite>/<action>.npz, mocap/<stem>.npz"
    )
    _add_robot_arg(p)
    p.add_argument("--mocap", type=Path, default=None, help="mocap folder (default ../shared/data/mocap if present)")
    p.add_argument("--suite", default="eight", help="action suite of vpa_drake.actions ('' = none)")
    p.add_argument("--no-mocap", action="store_true", help="only the action suite")
    p.add_argument("--seed", type=SEED, default=0, help="seed of the action suite")
    p.add_argument(
        "--trial-subjects", type=NONNEGATIVE_COUNT, default=0, help="also this many sampled bodies per action"
    )
    p.add_argument("--fps", type=RETARGET_FPS, default=50.0)
    p.add_argument("--skip-existing", action="store_true", help="keep the clips this version of the IK has solved")
    p.set_defaults(func=_retarget_all)

    p = subparsers.add_parser(
        "train-retargeter",
        help="train the paper's retargeting network on IK pairs",
        description="Train the retargeting network on (human, IK robot) pose pairs of every available clip. The "
        "settings are a recipe (--config, by default the committed network's); the flags below replace its values.",
    )
    p.add_argument(
        "--config",
        type=Path,
        default=None,
        metavar="FILE",
        help="retargeter recipe YAML (default: the committed network's, systems/training/retargeter.yaml; keys: "
        "vpa_drake/retarget/train.py, TrainRecipe)",
    )
    _add_data_args(p, recipe=True)
    p.add_argument("--steps", type=COUNT, default=None, help="optimiser steps (default: the recipe's train.steps)")
    p.add_argument(
        "--run",
        type=Path,
        default=None,
        help="TensorBoard logs and checkpoints (default: the recipe's; its null = runs/retarget, runs/retarget_<robot> "
        "for another robot)",
    )
    p.add_argument(
        "--output",
        type=Path,
        default=None,
        help="weights (default: the recipe's; its null = the robot's, models/retarget/retarget_net.pt for the G1)",
    )
    p.add_argument("--resume", action="store_true", help="continue from the run's checkpoint")
    p.add_argument(
        "--cv-steps",
        type=NONNEGATIVE_COUNT,
        default=None,
        help="5-fold cross-validation with this many steps per fold (default: the recipe's)",
    )
    p.add_argument(
        "--ablation-steps",
        type=NONNEGATIVE_COUNT,
        default=None,
        help="train the L1/L2/L3-removed variants this long (default: the recipe's)",
    )
    p.set_defaults(func=_train)

    p = subparsers.add_parser("eval-retarget", help="network vs IK on the held-out clips: MPJPE, ablation, speed")
    _add_data_args(p, recipe=False)
    p.add_argument("--weights", type=Path, default=None, help="network checkpoint (default: the robot's committed one)")
    p.add_argument(
        "--run", type=Path, default=None, help="run folder with the ablation variants (default as train-retargeter's)"
    )
    p.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        help="report (default out/eval_retarget.json, out/eval_retarget_<robot>.json for another)",
    )
    p.set_defaults(func=_eval)


def _add_robot_arg(p: argparse.ArgumentParser, default: str | None = "g1") -> None:
    p.add_argument(
        "--robot",
        choices=sorted(ROBOTS),
        default=default,
        help="the robot to retarget to (default: " + ("the G1)" if default == "g1" else "the recipe's)"),
    )


def _robot_path(robot: str, given: Path | None, g1_default: str, suffix: str = "") -> Path:
    """An output path: the given one, else `g1_default` for the G1 and `<g1_default>_<robot><suffix>` for another."""
    if given is not None:
        return given
    return Path(g1_default + suffix) if robot == "g1" else Path(f"{g1_default}_{robot}{suffix}")


def _add_data_args(p: argparse.ArgumentParser, *, recipe: bool) -> None:
    """The robot and clip options; `recipe`: their defaults are the recipe's (train-retargeter), else the committed
    network's (eval-retarget)."""
    given = "the recipe's; its null = " if recipe else ""
    _add_robot_arg(p, None if recipe else "g1")
    p.add_argument(
        "--motions",
        type=Path,
        default=None,
        help="IK ground-truth cache (RobotMotion per clip, from retarget-all; missing ones are solved); "
        f"default: {given}out/robot_motions, out/robot_motions_<robot> for another robot",
    )
    p.add_argument(
        "--mocap", type=Path, default=None, help=f"mocap folder (default: {given}../shared/data/mocap if present)"
    )
    p.add_argument(
        "--suite",
        default=None if recipe else "eight",
        help="action suite ('' = none; default: " + ("the recipe's)" if recipe else "%(default)s)"),
    )
    p.add_argument(
        "--trial-subjects",
        type=NONNEGATIVE_COUNT,
        default=None if recipe else 3,
        help="sampled bodies per action as extra clips (default: " + ("the recipe's)" if recipe else "%(default)s)"),
    )
    p.add_argument(
        "--seed",
        type=SEED,
        default=None if recipe else 0,
        help="seeds the clip split, the suite and training (default: "
        + ("the recipe's train.seed)" if recipe else "%(default)s)"),
    )


def _read_human(path: Path):
    from vpa_drake.errors import InputError
    from vpa_drake.pose.motion import HumanMotion
    from vpa_drake.pose.readers import read_motion
    from vpa_drake.validation import check_input_file

    check_input_file(path, "motion file")
    if path.suffix.lower() == ".npz":
        try:
            return HumanMotion.load(path)
        except InputError as err:
            if "not a HumanMotion file" not in str(err):
                raise
    return read_motion(path)


_SUFFIXES = {"-o": (".npz",), "--report": (".json",), "--preview": (".html",)}


def _retarget(args: argparse.Namespace) -> int:
    import json

    from vpa_drake.fileio import write_json_atomic
    from vpa_drake.robots import get_robot
    from vpa_drake.validation import check_output_file

    for flag, path in {"-o": args.output, "--report": args.report, "--preview": args.preview}.items():
        if path is not None:  # their suffixes differ, so no two can be one file
            check_output_file(path, inputs=(args.input, args.weights), suffixes=_SUFFIXES[flag], what=flag)
    spec = get_robot(args.robot)
    human = _read_human(args.input)
    fps = args.fps or None
    if args.method == "ik":
        from vpa_drake.retarget.ik import IKConfig, retarget_ik

        motion, report = retarget_ik(human, IKConfig(fps=fps), progress=True, spec=spec)
        summary = {"robot": spec.name, **report.to_dict()}
    else:
        from vpa_drake.retarget.network import load_retargeter

        net = load_retargeter(args.weights, limb_stage=args.limb_stage, robot=spec)
        motion = net.retarget(human, fps=fps)
        summary = {
            "robot": spec.name,
            "frames": motion.num_frames,
            "fps": motion.fps,
            "method": "net",
            "limb_stage": args.limb_stage,
        }
    motion.save(args.output)
    if args.report:
        write_json_atomic(args.report, summary)
    if args.preview:
        from vpa_drake.retarget.preview import write_preview

        write_preview(motion, human, args.preview)
    print(json.dumps(summary, indent=2))
    print(f"wrote {args.output}" + (f" and {args.preview}" if args.preview else ""))
    return 0


def _solved(path: Path, spec) -> bool:
    """Whether `path` holds a RobotMotion that this version of the IK solved (`--skip-existing` keeps it)."""
    from vpa_drake.retarget.ik import is_current_ik
    from vpa_drake.retarget.motion import RobotMotion

    return path.is_file() and is_current_ik(RobotMotion.load(path, spec))


def _retarget_all(args: argparse.Namespace) -> int:
    import time

    from rich.console import Console
    from rich.table import Table

    from vpa_drake.fileio import write_json_atomic
    from vpa_drake.retarget.clips import action_clips, load_clips, mocap_clips, trial_clips
    from vpa_drake.retarget.ik import IKConfig, IKRetargeter
    from vpa_drake.robots import get_robot
    from vpa_drake.validation import check_writable_dir

    check_writable_dir(args.output)
    spec = get_robot(args.robot)
    loaders = action_clips(args.suite, args.seed) if args.suite else {}
    if args.suite and args.trial_subjects:
        loaders |= trial_clips(args.suite, args.trial_subjects, 1, args.seed)
    if not args.no_mocap:
        loaders |= mocap_clips(args.mocap)
    if args.skip_existing:
        loaders = {k: v for k, v in loaders.items() if not _solved(args.output / f"{k}.npz", spec)}
    motions, skipped = load_clips(loaders)
    retargeter = IKRetargeter(IKConfig(fps=args.fps or None), spec)
    table = Table("clip", "frames", "ms/frame", "failed", "lowest sole mm", "stance slide mm/frame")
    reports = {}
    for name, human in motions.items():
        motion, report = retargeter.retarget(human, progress=True)
        motion.save(args.output / f"{name}.npz")
        reports[name] = report.to_dict()
        table.add_row(
            name,
            str(report.frames),
            f"{report.solve_ms_per_frame:.1f}",
            str(len(report.failed_frames)),
            f"{report.feet.lowest_m * 1e3:.1f}",
            f"{report.feet.slide_mm_per_frame_mean:.2f}",
        )
    write_json_atomic(
        args.output / f"retarget_report_{time.strftime('%Y%m%d_%H%M%S')}.json", {"clips": reports, "skipped": skipped}
    )
    console = Console()
    console.print(table)
    for name, why in skipped.items():
        console.print(f"skipped {name}: {why}")
    return 0


def _recipe_overrides(args: argparse.Namespace) -> dict:
    """The recipe keys (TrainRecipe) that `train-retargeter`'s flags set: those given."""
    flags = ("robot", "motions", "mocap", "suite", "trial_subjects", "run", "output", "cv_steps", "ablation_steps")
    overrides = {key: getattr(args, key) for key in flags if getattr(args, key) is not None}
    train = {key: getattr(args, key) for key in ("steps", "seed") if getattr(args, key) is not None}
    return overrides | ({"train": train} if train else {})


def _train(args: argparse.Namespace) -> int:
    import dataclasses
    import json

    import torch

    from vpa_drake.fileio import write_json_atomic
    from vpa_drake.paths import models_dir
    from vpa_drake.retarget.dataset import add_mirrors, build_pairs, collect_clips, split_clips, with_mirrors
    from vpa_drake.retarget.network import save_checkpoint
    from vpa_drake.retarget.train import ablations, cross_validate, load_retargeter_recipe, train
    from vpa_drake.robots import get_robot
    from vpa_drake.validation import check_output_file, check_writable_dir

    recipe = load_retargeter_recipe(args.config, _recipe_overrides(args))
    spec = get_robot(recipe.robot)
    config, seed = recipe.train, recipe.train.seed
    output = recipe.output or models_dir() / spec.retarget_weights
    run = _robot_path(recipe.robot, recipe.run, "runs/retarget")
    check_output_file(output, suffixes=(".pt",))
    check_writable_dir(run, "--run folder")
    torch.set_num_threads(1)
    humans, robots, skipped = collect_clips(
        _robot_path(recipe.robot, recipe.motions, "out/robot_motions"),
        mocap=recipe.mocap,
        suite=recipe.suite,
        trial_subjects=recipe.trial_subjects,
        seed=seed,
        spec=spec,
    )
    split = split_clips(humans, seed)
    add_mirrors(humans, robots)
    pairs = build_pairs(humans, robots, 50.0)
    train_pairs = pairs.subset(with_mirrors(split.train))
    summary = {
        "robot": spec.name,
        "clips": len(split.test) + len(split.train),
        "train_pairs (with mirrors)": len(train_pairs),
        "test_clips": list(split.test),
        "skipped": skipped,
    }
    if recipe.cv_steps:
        summary["cross_validation"] = cross_validate(
            train_pairs, split.folds, dataclasses.replace(config, steps=recipe.cv_steps), run / "cv", spec=spec
        )
    net, history = train(train_pairs, None, config, run / "full", resume=args.resume, spec=spec)
    extra = {"split_test": list(split.test), "split_train": list(split.train), "seed": seed, "steps": config.steps}
    save_checkpoint(output, net, extra)
    if recipe.ablation_steps:
        for name, variant in ablations(dataclasses.replace(config, steps=recipe.ablation_steps)).items():
            small, _ = train(train_pairs, None, variant, run / "ablation" / name, spec=spec)
            save_checkpoint(run / "ablation" / f"{name}.pt", small, extra)
    write_json_atomic(Path(output).with_suffix(".json"), summary | {"config": dataclasses.asdict(config)})
    print(json.dumps({k: v for k, v in summary.items() if k != "skipped"}, indent=2))
    print(f"wrote {output}")
    return 0


def _eval(args: argparse.Namespace) -> int:
    import torch
    from rich.console import Console
    from rich.table import Table

    from vpa_drake.errors import InputError
    from vpa_drake.fileio import write_json_atomic
    from vpa_drake.retarget.dataset import clip_loaders, collect_clips
    from vpa_drake.retarget.evaluate import evaluate_clip, summarise
    from vpa_drake.retarget.ik import IKConfig, IKRetargeter
    from vpa_drake.retarget.network import NetRetargeter, load_net
    from vpa_drake.robot import KEYPOINT_GROUPS as GROUPS
    from vpa_drake.robots import get_robot
    from vpa_drake.validation import check_output_file

    spec = get_robot(args.robot)
    output = _robot_path(args.robot, args.output, "out/eval_retarget", ".json")
    check_output_file(output, inputs=(args.weights,), suffixes=(".json",))
    torch.set_num_threads(1)  # the machine is shared; throughput is per core
    net, payload = load_net(args.weights, robot=spec)
    test = list(payload.get("split_test", []))
    if not test:
        raise InputError("the checkpoint records no held-out clips (split_test); train it with vpa train-retargeter")
    clips = dict(mocap=args.mocap, suite=args.suite, trial_subjects=args.trial_subjects, seed=args.seed)
    missing = sorted(set(test) - set(clip_loaders(**clips)))
    if missing:  # before anything is read or solved
        raise InputError(f"held-out clips not available here: {missing}")
    humans, _, skipped = collect_clips(_robot_path(args.robot, args.motions, "out/robot_motions"), **clips, spec=spec)
    unreadable = sorted(set(test) - set(humans))
    if unreadable:
        raise InputError("held-out clips not readable here: " + "; ".join(skipped[n] for n in unreadable))
    retargeter, ik = NetRetargeter(net), IKRetargeter(IKConfig(fps=None), spec)
    results = {name: evaluate_clip(retargeter, ik, humans[name], 50.0) for name in test}
    run = _robot_path(args.robot, args.run, "runs/retarget")
    variants = {p.stem: NetRetargeter(load_net(p, robot=spec)[0]) for p in sorted((run / "ablation").glob("*.pt"))}
    report = {"robot": spec.name, **summarise(results, retargeter, variants)}
    write_json_atomic(output, report)

    console = Console()
    table = Table(
        "MPJPE (mm)", *GROUPS, "overall", title=f"{spec.name}, held-out: {len(test)} clips, {report['frames']} frames"
    )
    stage = "limb stage " + "+".join(report["limb_stage"]) if report["limb_stage"] else "raw network"
    for frame, label in (
        ("world", f"world ({stage})"),
        ("canonical", f"canonical ({stage})"),
        ("world_limb_stage", "world, with LIMB_STAGE"),
        ("canonical_limb_stage", "canonical, with LIMB_STAGE"),
    ):
        row = report[f"mpjpe_{frame}_mm"]
        table.add_row(label, *(f"{row[g]:.1f}" for g in (*GROUPS, "overall")))
    console.print(table)
    clips = Table("held-out clip", "frames", "world", "canonical", "worst group (world)", title="MPJPE (mm) per clip")
    for name, row in report["per_clip"].items():
        world = row["mpjpe_world_mm"]
        worst = max(GROUPS, key=world.get)
        clips.add_row(
            name,
            str(row["frames"]),
            f"{world['overall']:.1f}",
            f"{row['mpjpe_canonical_mm']['overall']:.1f}",
            f"{worst} {world[worst]:.1f}",
        )
    console.print(clips)
    if variants:
        ab = Table("ablation (canonical MPJPE mm)", *report["ablation_canonical_mpjpe_mm"])
        for label, key in (("raw network", ""), ("with LIMB_STAGE", "_limb_stage")):
            ab.add_row(label, *(f"{v:.1f}" for v in report[f"ablation_canonical_mpjpe{key}_mm"].values()))
        console.print(ab)
    console.print({k: report[k] for k in ("joint_limit_violations", "feet", "stance_drift_mm", "throughput_fps")})
    console.print(f"wrote {output}")
    return 0
