"""The `vpa` command line: each subpackage registers its own commands.

A command module exposes `register(subparsers)`, which adds its parsers and sets `func` (called with the
parsed args; its return value is the exit code). Heavy imports stay inside the command functions so
`vpa --help` is instant.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from vpa_drake.errors import InputError

# Modules that contribute commands, in the order `vpa --help` lists them.
COMMAND_MODULES = (
    "vpa_drake.sim.commands",
    "vpa_drake.pose.commands",
    "vpa_drake.pose.eval_commands",
    "vpa_drake.rl.commands",
    "vpa_drake.pipeline_commands",
    "vpa_drake.actions.commands",
    "vpa_drake.retarget.commands",
    "vpa_drake.library.commands",
)


def build_parser() -> argparse.ArgumentParser:
    """The full `vpa` parser with every registered command."""
    parser = argparse.ArgumentParser(
        prog="vpa", description="vpa-drake: teach a Unitree G1 construction actions from video, verify in Drake."
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `vpa` console script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except InputError as err:
        print(f"vpa {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
