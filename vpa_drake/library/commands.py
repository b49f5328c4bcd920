"""`vpa library build` (the motion library) and `vpa library list` (what is in one, by source and split)."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `library` command."""
    p = sub.add_parser("library", help="the motion library: every motion here retargeted by IK, checked, split")
    verbs = p.add_subparsers(dest="verb", metavar="VERB", required=True)
    b = verbs.add_parser("build", help="build or resume the library (deterministic from the seed)")
    b.add_argument("--output", type=Path, required=True, help="library folder (clips/ and manifest.json)")
    b.add_argument(
        "--data", type=Path, default=Path("../shared/data"), help="shared data folder (default ../shared/data)"
    )
    b.add_argument("--seed", type=int, default=0, help="first seed of the catalogue trials")
    b.add_argument("--catalogue-seeds", type=int, default=4, help="trials per catalogue action")
    b.add_argument("--no-videos", action="store_true", help="leave the shared videos out")
    b.add_argument(
        "--source",
        action="append",
        default=[],
        metavar="PATTERN",
        help='build only the sources whose name matches (shell pattern, e.g. "mocap/*"); repeatable',
    )
    b.add_argument("--no-progress", action="store_true")
    b.set_defaults(func=_build)
    ls = verbs.add_parser("list", help="the clips of a library by source kind and split")
    ls.add_argument("folder", type=Path)
    ls.set_defaults(func=_list)


def _build(args: argparse.Namespace) -> int:
    from vpa_drake.library.build import LibraryConfig, build_library

    config = LibraryConfig(
        data_dir=args.data,
        catalogue_seeds=args.catalogue_seeds,
        seed=args.seed,
        videos=not args.no_videos,
        sources=tuple(args.source),
    )
    manifest = build_library(args.output, config, progress=not args.no_progress)
    _print_summary(manifest)
    print(f"wrote {args.output}/manifest.json")
    return 0


def _list(args: argparse.Namespace) -> int:
    from vpa_drake.library.build import read_manifest

    _print_summary(read_manifest(args.folder))
    return 0


def _print_summary(manifest: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table("kind", "split", "clips", "of them original", "failing checks", "minutes")
    rows: dict = {}
    for e in manifest["clips"].values():
        row = rows.setdefault((e["kind"], e["split"]), [0, 0, 0, 0.0])
        row[0] += 1
        row[1] += e["variant"] == "original"
        row[2] += not e["ok"]
        row[3] += e["duration_s"] / 60
    for (kind, split), (n, originals, failing, minutes) in sorted(rows.items()):
        table.add_row(kind, split, str(n), str(originals), str(failing), f"{minutes:.1f}")
    Console().print(table)
    for name, why in manifest.get("skipped", {}).items():
        print(f"skipped {name}: {why}")
