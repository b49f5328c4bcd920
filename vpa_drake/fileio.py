"""Atomic output writing: a crash never leaves a half-written file that looks complete.

`atomic_path` writes one file through a temporary beside it; `staged_dir` writes a whole run's results into a
visible `<name>.incomplete-<pid>` folder beside the output folder and moves it into place in one rename at the
end, so a run's results appear all at once or not at all (an interrupt removes the staging folder; one a
killed process left is removed by the next run).
"""

from __future__ import annotations

import contextlib
import glob
import json
import os
import shutil
import signal
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from vpa_drake.errors import InputError


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside `path`; rename it onto `path` only if the block succeeds.

    `suffix` keeps the extension that some writers insist on (np.savez appends ".npz"). A target that exists
    and is not a regular file (a folder, a device such as /dev/full) is refused: a rename would replace it.
    """
    path = Path(path)
    _refuse_non_regular(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix or path.suffix)
    os.close(fd)
    os.chmod(tmp, 0o644)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        _refuse_non_regular(path)
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def _refuse_non_regular(path: Path) -> None:
    if path.exists() and not path.is_file():
        raise InputError(f"{path}: exists and is not a regular file; refusing to replace it")


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """Write a text file atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_json_atomic(path: str | os.PathLike, data: Any) -> None:
    """Write JSON atomically (indented, keys in insertion order)."""
    write_text_atomic(path, json.dumps(data, indent=2) + "\n")


def save_npz_atomic(path: str | os.PathLike, **arrays: np.ndarray) -> None:
    """np.savez_compressed, atomically."""
    with atomic_path(path, suffix=".npz") as tmp:
        np.savez_compressed(tmp, **arrays)


STAGING = ".incomplete-"
REPLACED = ".replaced-"


@contextlib.contextmanager
def staged_dir(path: str | os.PathLike) -> Iterator[Path]:
    """Yield an empty staging folder beside the folder `path`; when the block succeeds, the staging folder
    becomes `path` in one rename (a previous result there is removed after); when it fails or is interrupted
    (SIGINT, SIGTERM), the staging folder is removed and `path` stays as it was.

    Check `path` first (validation.check_output_dir): the whole folder is replaced.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_staging(path)
    stage = path.with_name(f"{path.name}{STAGING}{os.getpid()}")
    shutil.rmtree(stage, ignore_errors=True)
    stage.mkdir()
    keep = False
    try:
        yield stage
        with _signals_deferred():
            if path.exists():
                old = path.with_name(f"{path.name}{REPLACED}{os.getpid()}")
                try:
                    os.rename(path, old)
                except OSError as err:
                    keep = True
                    raise InputError(
                        f"cannot replace {path} ({err.strerror}); the new results are in {stage}"
                    ) from None
                os.rename(stage, path)
                shutil.rmtree(old, ignore_errors=True)
            else:
                os.rename(stage, path)
    finally:
        if not keep:
            shutil.rmtree(stage, ignore_errors=True)


def remove_stale_staging(path: Path) -> None:
    """Remove the staging folders of `path` that processes no longer running left (killed mid-run)."""
    for marker in (STAGING, REPLACED):
        for stale in path.parent.glob(f"{glob.escape(path.name)}{marker}*"):
            pid = stale.name.rsplit("-", 1)[-1]
            if pid.isdigit() and not _alive(int(pid)) and (marker == STAGING or path.exists()):
                shutil.rmtree(stale, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """SIGINT and SIGTERM wait until the block is done (the renames that put a result in place)."""
    signals = {signal.SIGINT, signal.SIGTERM}
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, signals)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)
