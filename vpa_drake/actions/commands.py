"""`vpa actions list` and `vpa actions make`: the construction action catalogue from the command line."""

from __future__ import annotations

import argparse

from vpa_drake.validation import SEED

DEFAULT_DATA_DIR = "../shared/data"


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `actions` command group."""
    parser = subparsers.add_parser("actions", help="construction action catalogue: list and generate motions")
    sub = parser.add_subparsers(dest="actions_command", metavar="ACTION_COMMAND", required=True)
    lst = sub.add_parser("list", help="table of the catalogue (name, source, duration)")
    lst.add_argument("--suite", help="only the actions of this suite (e.g. eight)")
    lst.set_defaults(func=_list)
    make = sub.add_parser("make", help="generate one action as a HumanMotion .npz")
    make.add_argument("name", help="catalogue action name (see `vpa actions list`)")
    make.add_argument("--seed", type=SEED, default=0, help="drives subject height, pace, duration, load side")
    make.add_argument("-o", "--output", required=True, help="output HumanMotion .npz")
    make.add_argument("--preview", help="also write a stick-figure preview (.png strip or .mp4)")
    src = make.add_mutually_exclusive_group()
    src.add_argument("--real", action="store_true", help="use the action's real recording (error if absent)")
    src.add_argument("--parametric", action="store_true", help="force the parametric stand-in")
    make.add_argument("--data-dir", default=DEFAULT_DATA_DIR, help="shared data folder holding mocap/")
    make.set_defaults(func=_make)


def _list(args: argparse.Namespace) -> int:
    from pathlib import Path

    from rich.console import Console
    from rich.table import Table

    from vpa_drake.actions.catalogue import catalogue

    cat = catalogue()
    names = cat.suite(args.suite) if args.suite else tuple(cat.actions)
    table = Table(title=f"construction actions ({len(names)})")
    table.add_column("name", no_wrap=True)
    for col in ("source", "duration (s)", "lower body", "posture", "recording (use)", "eval"):
        table.add_column(col)
    for name in names:
        a = cat.actions[name]
        rec = "" if a.recording is None else f"{Path(a.recording.file).name} ({a.recording.use})"
        table.add_row(
            name,
            a.source,
            f"{a.duration_s[0]:g}-{a.duration_s[1]:g}",
            a.lower.mode,
            a.posture,
            rec,
            "yes" if a.evaluated else "",
        )
    Console().print(table)
    return 0


def _make(args: argparse.Namespace) -> int:
    from pathlib import Path

    from rich.console import Console

    from vpa_drake.actions import checks
    from vpa_drake.actions.generate import make_action
    from vpa_drake.validation import check_output_file

    check_output_file(args.output, suffixes=(".npz",))
    if args.preview:
        check_output_file(args.preview, inputs=(args.output,), suffixes=(".png", ".mp4"), what="preview")
    real = True if args.real else False if args.parametric else None
    motion = make_action(args.name, args.seed, real=real, data_dir=Path(args.data_dir))
    motion.save(args.output)
    if args.preview:
        from vpa_drake.actions.preview import write_preview

        write_preview(motion, args.preview, title=f"{args.name} (seed {args.seed})")
    figures = ", ".join(f"{k} {v:.3f}" for k, v in checks.summary(motion).items())
    Console().print(f"wrote {args.output}: {motion.num_frames} frames at {motion.fps:g} fps; {figures}")
    return 0
