"""The `vpa` command line: each subpackage registers its own commands.

A command module exposes `register(subparsers)`, which adds its parsers and sets `func` (called with the
parsed args; its return value is the exit code). Heavy imports stay inside the command functions.

Where each command lives (registered in -> implemented by):
  demo, run            pipeline_commands -> pipeline.py (run_demo, run_pipeline)
  batch                pipeline_commands -> batch.py (run per file as Ray tasks)
  learn                learn_commands -> learn.py, learn_report.py
  pose                 pose/commands -> pose/readers.py (mocap), pose/video.py (video, images), pose/multiview.py
  eval-pose            pose/eval_commands -> pose/evaluation.py
  train-lifter, combine-lifters
                       pose/eval_commands -> pose/lifter_training.py, pose/lifter_ensembles.py
  actions list|make    actions/commands -> actions/generate.py
  retarget, retarget-all
                       retarget/commands -> retarget/ik.py (IK), retarget/network.py (the network)
  train-retargeter, eval-retarget
                       retarget/commands -> retarget/train.py, retarget/evaluate.py
  library build|list   library/commands -> library/build.py
  train teacher|student|curves|stages
                       rl/commands -> rl/train.py, rl/curves.py, rl/stages.py
  track, export-onnx   rl/commands -> rl/track.py, rl/export.py
  stand                sim/commands -> sim/stand.py (Drake), rl/stand_mujoco.py (MuJoCo)
  verify               sim/commands -> sim/verify.py

Exit status: 0 pass (or done), 1 a verdict failed (an action fails in Drake, a tracked clip or a stand run
failed), 2 bad input (options, files, output paths; one line naming the file and field), 3 an internal error
(one line and the path of a log file holding the traceback), 130 interrupted by Ctrl-C, 143 by SIGTERM. An
interrupted command leaves nothing half-written.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import tempfile
import threading
import time
import traceback
from pathlib import Path

from vpa_drake.errors import InputError, Terminated

EXIT_PASS, EXIT_FAIL, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
EXIT_SIGINT, EXIT_SIGTERM = 130, 143
MAX_MESSAGE_CHARS = 600
LOG_DIR_ENV = "VPA_LOG_DIR"  # where tracebacks of internal errors go (default: <tmp>/vpa-logs)

# Modules that contribute commands, in the order `vpa --help` lists them.
COMMAND_MODULES = (
    "vpa_drake.sim.commands",
    "vpa_drake.pose.commands",
    "vpa_drake.pose.eval_commands",
    "vpa_drake.rl.commands",
    "vpa_drake.pipeline_commands",
    "vpa_drake.learn_commands",
    "vpa_drake.actions.commands",
    "vpa_drake.retarget.commands",
    "vpa_drake.library.commands",
)


class OneLineParser(argparse.ArgumentParser):
    """argparse, with a usage error as one line (the usage itself is in --help)."""

    def error(self, message: str):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {one_line(message)} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The full `vpa` parser with every registered command."""
    parser = OneLineParser(
        prog="vpa",
        description="vpa-drake: teach a Unitree G1 construction actions from video, verify in Drake.",
        epilog="exit status: 0 pass, 1 verdict fail, 2 bad input, 3 internal error (see the log it names), "
        "130/143 interrupted",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def one_line(text: object) -> str:
    """A message on one line, at most MAX_MESSAGE_CHARS long."""
    text = " ".join(str(text).split())
    return text if len(text) <= MAX_MESSAGE_CHARS else text[: MAX_MESSAGE_CHARS - 3] + "..."


def verdict_exit(passed: int, total: int) -> int:
    """0 when every judged action passed, 1 otherwise."""
    return EXIT_PASS if total > 0 and passed == total else EXIT_FAIL


def write_crash_log(command: str, argv: list[str]) -> Path | None:
    """The current exception's traceback in a log file; its path, or None if no log can be written."""
    folder = Path(os.environ.get(LOG_DIR_ENV) or Path(tempfile.gettempdir()) / "vpa-logs")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"vpa-{command}-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.log"
        path.write_text(f"vpa {' '.join(argv)}\n\n{traceback.format_exc()}")
        return path
    except OSError:
        return None


def _interrupt_behind(err: BaseException) -> KeyboardInterrupt | None:
    """The Ctrl-C or SIGTERM that caused `err` (a library may turn it into its own error), if any."""
    seen = set()
    while err is not None and id(err) not in seen:
        if isinstance(err, KeyboardInterrupt):
            return err
        seen.add(id(err))
        err = err.__cause__ or err.__context__
    return None


def _raise_terminated(signum, frame) -> None:
    raise Terminated()


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `vpa` console script (see the module docstring for the exit status)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    command = "vpa"
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _raise_terminated) if in_main_thread else None
    try:
        try:
            args = build_parser().parse_args(argv)
        except SystemExit as done:  # --help, or a usage error already printed as one line
            return done.code if isinstance(done.code, int) else EXIT_BAD_INPUT
        command = f"vpa {args.command}"
        return int(args.func(args) or 0)
    except InputError as err:
        print(f"{command}: error: {one_line(err)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Terminated:
        print(f"{command}: terminated; nothing half-written was kept", file=sys.stderr)
        return EXIT_SIGTERM
    except KeyboardInterrupt:
        print(f"{command}: interrupted; nothing half-written was kept", file=sys.stderr)
        return EXIT_SIGINT
    except OSError as err:  # the file system refused (disk full, permissions): the environment, not the code
        log = write_crash_log(command.removeprefix("vpa "), argv)
        where = f" {err.filename}" if err.filename else ""
        print(
            f"{command}: error: {one_line(err.strerror or err)}:{where}" + (f" (details: {log})" if log else ""),
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    except Exception as err:  # noqa: BLE001 - the last resort: one line and a log, never a traceback
        interrupt = _interrupt_behind(err)
        if interrupt is not None:  # e.g. an extension module's import stopped by Ctrl-C: "initialization failed"
            print(
                f"{command}: {'terminated' if isinstance(interrupt, Terminated) else 'interrupted'}; nothing "
                "half-written was kept",
                file=sys.stderr,
            )
            return EXIT_SIGTERM if isinstance(interrupt, Terminated) else EXIT_SIGINT
        log = write_crash_log(command.removeprefix("vpa "), argv)
        print(
            f"{command}: internal error: {one_line(f'{type(err).__name__}: {err}')}"
            + (f"; details in {log}" if log else ""),
            file=sys.stderr,
        )
        return EXIT_INTERNAL
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
