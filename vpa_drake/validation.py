"""The one validation layer at the boundary of every command: numbers, files, arrays, YAML and output paths.

Everything a user hands the project (options, files, YAML) is checked here before any work: type, range,
finiteness and plausibility (body size, frame rate, frame count, the memory a file would need). A problem is an
`InputError` whose one-line message names the file and the field; no library's traceback or advice reaches the
user. Files are untrusted: npz members are read without pickles after their headers are checked, torch files
with weights_only, YAML with the safe loader after aliases, tags and deep nesting are refused, and C3D files are
parsed in a child process so a crash in the parser becomes an error.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import re
import zipfile
import zlib
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from vpa_drake.errors import InputError

if TYPE_CHECKING:
    from vpa_drake.robots import RobotSpec

# Frame rates (fps) a motion file may state: below 1 fps nothing moves, above 2 kHz no mocap records.
MIN_FPS, MAX_FPS = 1.0, 2000.0
# The longest clip (s) and the most frames a motion may hold (an hour of 2 kHz mocap is far beyond real use).
MAX_CLIP_S = 3600.0
MAX_FRAMES = 1_000_000
# A clip shorter than this (s) cannot show tracking or balance; simulating commands refuse it.
MIN_SIMULATED_CLIP_S = 1.0
# Ankle-to-head height (m) of a person: a small child to a very tall adult.
MIN_BODY_HEIGHT_M, MAX_BODY_HEIGHT_M = 0.6, 2.6
# No joint of a person is farther than this from the hips (m) in any frame.
MAX_JOINT_FROM_HIPS_M = 2.0
# Where a clip's hips may be (m): horizontally within a kilometre, vertically between these heights.
MAX_HORIZONTAL_M = 1000.0
MIN_HIPS_Z_M, MAX_HIPS_Z_M = -1.0, 5.0
# A robot reference: pelvis height (m) and how far a joint angle may lie outside the G1's limits (rad).
MIN_PELVIS_Z_M, MAX_PELVIS_Z_M = -0.5, 3.0
JOINT_LIMIT_SLACK_RAD = 0.5
# Memory a file may ask for (bytes, all its arrays together), the largest input file (config files: config.py).
MAX_ARRAY_BYTES = 4 << 30
MAX_INPUT_BYTES = 16 << 30
MAX_YAML_DEPTH = 32
MAX_JSON_BYTES = 16 << 20
MAX_NPZ_MEMBERS = 256
# The most pixels an image or video frame may have (a 16K x 8K panorama), and the widest side.
MAX_IMAGE_PIXELS = 16384 * 8192
# Seeds: what numpy's and torch's generators accept everywhere.
MAX_SEED = 2**32 - 1
# Places that are never outputs: kernel and device files.
SPECIAL_ROOTS = ("/proc", "/sys", "/dev")
# Files a previous run leaves at the top of its output folder: such a folder may be replaced by a new run.
RESULT_MARKERS = ("report.json", "metrics.json", "summary.json", "sweep.json")


# ---------------------------------------------------------------- numbers


def check_number(
    value: Any,
    what: str,
    lo: float | None = None,
    hi: float | None = None,
    *,
    integer: bool = False,
    lo_open: bool = False,
) -> float | int:
    """`value` as a finite number (int when `integer`) within [lo, hi] ((lo, hi] when `lo_open`); else InputError."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(
            f"{what}: must be {'an integer' if integer else 'a number'}, got {type(value).__name__} {value!r}"
        )
    if integer and not float(value).is_integer():
        raise InputError(f"{what}: must be an integer, got {value!r}")
    if not math.isfinite(float(value)):
        raise InputError(f"{what}: must be finite, got {value}")
    too_low = lo is not None and (value <= lo if lo_open else value < lo)
    if too_low or (hi is not None and value > hi):
        left = "(" if lo_open else "["
        raise InputError(
            f"{what}: must be within {left}{'-inf' if lo is None else _fmt(lo)}, {_fmt(hi)}], got {_fmt(value)}"
        )
    return int(value) if integer else float(value)


def _fmt(bound: float | None) -> str:
    if bound is None:
        return "inf"
    return str(int(bound)) if float(bound).is_integer() and abs(bound) < 1e12 else f"{bound:g}"


def number(
    lo: float | None = None,
    hi: float | None = None,
    *,
    integer: bool = False,
    lo_open: bool = False,
    zero: bool = False,
) -> Callable[[str], float | int]:
    """An argparse `type`: a finite number within the bounds (`zero`: 0 is also allowed, e.g. "0 = as is")."""

    def parse(text: str) -> float | int:
        try:
            value = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not {'an integer' if integer else 'a number'}: {text!r}") from None
        if zero and value == 0:
            return value
        try:
            return check_number(value, "value", lo, hi, integer=integer, lo_open=lo_open)
        except InputError as err:
            raise argparse.ArgumentTypeError(str(err).removeprefix("value: ")) from None

    parse.__name__ = "integer" if integer else "number"  # argparse names the type in its message
    return parse


SEED = number(0, MAX_SEED, integer=True)
COUNT = number(1, 10**9, integer=True)
NONNEGATIVE_COUNT = number(0, 10**9, integer=True)
FPS = number(MIN_FPS, MAX_FPS)
FOV_DEG = number(1.0, 178.0, lo_open=True)
THREADS = number(1, 256, integer=True)


def check_fps(fps: Any, what: str) -> float:
    """A frame rate within [MIN_FPS, MAX_FPS]."""
    return check_number(fps, f"{what}: fps", MIN_FPS, MAX_FPS)


def check_frames(frames: int, fps: float, what: str) -> None:
    """A motion's frame count: at least one, at most MAX_FRAMES and MAX_CLIP_S long."""
    if frames < 1:
        raise InputError(f"{what}: the motion has no frames")
    if frames > MAX_FRAMES or frames / fps > MAX_CLIP_S:
        raise InputError(
            f"{what}: {frames} frames at {fps:g} fps ({frames / fps:.0f} s) is longer than a clip may be "
            f"({MAX_FRAMES} frames, {MAX_CLIP_S:.0f} s)"
        )


def check_simulated_clip(duration_s: float, frames: int, what: str) -> None:
    """A clip long enough to simulate and judge (MIN_SIMULATED_CLIP_S, two frames)."""
    if frames < 2 or duration_s < MIN_SIMULATED_CLIP_S:
        raise InputError(
            f"{what}: lasts {duration_s:.2f} s ({frames} frame(s)); a simulated clip needs at least "
            f"{MIN_SIMULATED_CLIP_S:g} s"
        )


# ---------------------------------------------------------------- typed config values

# Joint targets move at most this many radians per unit of policy output (beyond it every output saturates).
MAX_ACTION_SCALE = 10.0
# Bounds (low, high, low excluded) of the training recipes' counts and rates (vpa_drake.config.load_recipe: the
# teacher/student, lifter and retargeter recipes), by key (any section); every other number need only be finite.
# A count or rate a file sets is always bounded: nothing it sets can hang a run.
CONFIG_BOUNDS: dict[str, tuple[float, float, bool]] = {
    "num_envs": (1, 65536, False),
    "nthread": (1, 256, False),
    "torch_threads": (1, 256, False),
    "episode_length_s": (0.0, MAX_CLIP_S, True),
    "action_scale": (0.0, MAX_ACTION_SCALE, True),
    "action_clip": (0.0, 1000.0, True),
    "num_steps_per_env": (1, 100_000, False),
    "num_learning_epochs": (1, 10_000, False),
    "num_mini_batches": (1, 100_000, False),
    "gradient_length": (1, 100_000, False),
    "learning_rate": (0.0, 1.0, True),
    "gamma": (0.0, 1.0, False),
    "lam": (0.0, 1.0, False),
    "max_iterations": (0, 10**9, False),
    "checkpoint_every_s": (1.0, 1e10, False),
    "seed": (0, MAX_SEED, False),
    "latent_dim": (1, 4096, False),
    "push_interval_s": (0.0, 1e6, True),
    "init_noise_std": (0.0, 100.0, True),
    "friction": (0.0, 10.0, True),
    "link_mass_scale": (0.0, 10.0, True),
    "kp_scale": (0.0, 10.0, True),
    "kd_scale": (0.0, 10.0, True),
    # the lifter's and the retargeting network's training (TrainLifterConfig, retarget.train.TrainRecipe)
    "steps": (1, 10**9, False),
    "batch_size": (1, 65536, False),
    "batch": (1, 65536, False),
    "lr": (0.0, 1.0, True),
    "threads": (1, 256, False),
    "checkpoint_every": (1, 10**9, False),
    "eval_every": (1, 10**9, False),
    "validation_fraction": (0.0, 1.0, True),
    "channels": (1, 4096, False),
    "hidden": (1, 4096, False),
    "layers": (1, 256, False),
    "action_subjects": (0, 1000, False),
    "donors_per_clip": (1, 100_000, False),
    "trial_subjects": (0, 1000, False),
    "cv_steps": (0, 10**9, False),
    "ablation_steps": (0, 10**9, False),
}


def check_config_bounds(config: Any, where: str) -> None:
    """Every number of a typed config (a dataclass, nested ones included) whose key is in CONFIG_BOUNDS within its
    bounds; a two-number tuple is a (low, high) range with low <= high. Types are the loader's (vpa_drake.config)."""
    import dataclasses

    for field in dataclasses.fields(config):
        value, name = getattr(config, field.name), f"{where}.{field.name}"
        if dataclasses.is_dataclass(value):
            check_config_bounds(value, name)
            continue
        values = value if isinstance(value, tuple) else (value,)
        if field.name in CONFIG_BOUNDS and all(isinstance(v, (int, float)) for v in values):
            lo, hi, lo_open = CONFIG_BOUNDS[field.name]
            for i, v in enumerate(values):
                check_number(
                    v,
                    f"{name}[{i}]" if isinstance(value, tuple) else name,
                    lo,
                    hi,
                    lo_open=lo_open,
                    integer=isinstance(v, int) and not isinstance(v, bool),
                )
        if (
            isinstance(value, tuple)
            and len(value) == 2
            and all(isinstance(v, float) for v in value)
            and value[0] > value[1]
        ):
            raise InputError(f"{name}: a (low, high) range needs low <= high, got {list(value)}")


# ---------------------------------------------------------------- arrays and plausibility


def check_real_array(array: np.ndarray, what: str, *, ndim: int | None = None) -> np.ndarray:
    """`array` as float64 if it holds real numbers (not bool, complex, text or objects) of `ndim` dimensions."""
    array = np.asarray(array)
    if array.dtype.kind not in "iuf":
        raise InputError(f"{what}: must hold real numbers, got dtype {array.dtype}")
    if ndim is not None and array.ndim != ndim:
        raise InputError(f"{what}: must have {ndim} dimension(s), got shape {array.shape}")
    return array.astype(np.float64)


def check_scalar(array: np.ndarray, what: str) -> float:
    """A one-element real array as a float."""
    array = check_real_array(array, what)
    if array.size != 1:
        raise InputError(f"{what}: must be one number, got shape {array.shape}")
    return float(array.reshape(()))


def check_text(array: np.ndarray, what: str) -> tuple[str, ...]:
    """A text array as a tuple of strings."""
    array = np.asarray(array)
    if array.dtype.kind not in "US":
        raise InputError(f"{what}: must hold text, got dtype {array.dtype}")
    return tuple(str(v) for v in array.reshape(-1))


def check_human_plausible(joints: np.ndarray, what: str) -> None:
    """A person's joints (T, 21, 3) in metres: a human size, no joint far from the hips, hips in a plausible place.

    Catches a wrong length unit (integer millimetres read as metres), a joint at 1e30 m and other nonsense before
    anything is retargeted or simulated.
    """
    from vpa_drake.pose.motion import HUMAN_JOINTS, JOINT_INDEX

    joints = np.asarray(joints, dtype=np.float64)
    hips = joints[:, JOINT_INDEX["hips"]]
    height = body_height(joints)
    if not MIN_BODY_HEIGHT_M <= height <= MAX_BODY_HEIGHT_M:
        raise InputError(
            f"{what}: the person is {height:.3g} m from ankle to head (plausible: {MIN_BODY_HEIGHT_M:g}-"
            f"{MAX_BODY_HEIGHT_M:g} m); wrong length units? (pass --units)"
        )
    reach = np.linalg.norm(joints - hips[:, None], axis=-1)
    if reach.max() > MAX_JOINT_FROM_HIPS_M:
        frame, joint = np.unravel_index(int(np.argmax(reach)), reach.shape)
        raise InputError(
            f"{what}: joint {HUMAN_JOINTS[joint]!r} is {reach[frame, joint]:.3g} m from the hips at frame "
            f"{frame} (a person reaches at most {MAX_JOINT_FROM_HIPS_M:g} m); wrong units or a corrupt joint"
        )
    if np.abs(hips[:, :2]).max() > MAX_HORIZONTAL_M or not (
        MIN_HIPS_Z_M <= hips[:, 2].min() and hips[:, 2].max() <= MAX_HIPS_Z_M
    ):
        raise InputError(
            f"{what}: the hips leave the plausible space (|x|, |y| <= {MAX_HORIZONTAL_M:g} m, "
            f"{MIN_HIPS_Z_M:g} <= z <= {MAX_HIPS_Z_M:g} m)"
        )


def body_height(joints: np.ndarray) -> float:
    """Ankle-to-head height (m): the median length of the left ankle-knee-hip-hips-spine-thorax-neck-head chain."""
    from vpa_drake.pose.motion import JOINT_INDEX

    chain = [
        JOINT_INDEX[n] for n in ("left_foot", "left_leg", "left_up_leg", "hips", "spine", "thorax", "neck", "head")
    ]
    segments = np.linalg.norm(np.diff(np.asarray(joints, dtype=np.float64)[:, chain], axis=1), axis=-1)
    return float(np.sum(np.median(segments, axis=0)))


def check_robot_plausible(qpos: np.ndarray, what: str, robot: RobotSpec | None = None) -> None:
    """A reference of `robot` (a vpa_drake.robots spec; the G1 by default), (T, 7 + J): pelvis at a plausible height
    and place, joint angles near the robot's limits."""
    from vpa_drake.robots import G1
    from vpa_drake.robots.spec import QPOS_ROOT_POS

    robot = robot or G1
    root = qpos[:, QPOS_ROOT_POS]
    if (
        np.abs(root[:, :2]).max() > MAX_HORIZONTAL_M
        or root[:, 2].min() < MIN_PELVIS_Z_M
        or root[:, 2].max() > MAX_PELVIS_Z_M
    ):
        raise InputError(
            f"{what}: the pelvis leaves the plausible space (|x|, |y| <= {MAX_HORIZONTAL_M:g} m, "
            f"{MIN_PELVIS_Z_M:g} <= z <= {MAX_PELVIS_Z_M:g} m)"
        )
    joints = qpos[:, robot.qpos_joints]
    outside = np.maximum(robot.position_lower - joints, joints - robot.position_upper)
    if outside.max() > JOINT_LIMIT_SLACK_RAD:
        frame, joint = np.unravel_index(int(np.argmax(outside)), outside.shape)
        raise InputError(
            f"{what}: {robot.joint_names[joint]} is {outside[frame, joint]:.3g} rad outside the "
            f"{robot.name}'s limits at frame {frame}"
        )


# ---------------------------------------------------------------- input files


def check_input_file(path: str | os.PathLike, what: str = "file", max_bytes: int = MAX_INPUT_BYTES) -> Path:
    """An existing regular file of at most `max_bytes`."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such {what}")
    if not path.is_file():
        raise InputError(f"{path}: not a regular file (a folder, device or pipe)")
    size = path.stat().st_size
    if size > max_bytes:
        raise InputError(f"{path}: {size} bytes, more than a {what} may have ({max_bytes} bytes)")
    return path


def load_npz(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """All arrays of an `.npz`, after checking every member's header: no pickled objects, a size matching its
    bytes (truncation, bit flips and a header declaring 1e9 frames are errors, never MemoryError) and at most
    MAX_ARRAY_BYTES in all."""
    path = check_input_file(path, "file")
    arrays: dict[str, np.ndarray] = {}
    total = 0
    try:
        with zipfile.ZipFile(path) as archive:
            members = archive.infolist()
            if len(members) > MAX_NPZ_MEMBERS:
                raise InputError(f"{path}: {len(members)} arrays, more than an .npz may hold ({MAX_NPZ_MEMBERS})")
            for info in members:
                name = info.filename.removesuffix(".npy")
                with archive.open(info) as member:
                    shape, dtype = _npy_header(member, f"{path}: array {name!r}")
                    nbytes = math.prod(shape) * dtype.itemsize
                    if nbytes != info.file_size - member.tell():
                        raise InputError(
                            f"{path}: array {name!r} declares shape {shape} ({nbytes} bytes) but holds "
                            f"{info.file_size - member.tell()} bytes (corrupt or truncated)"
                        )
                    total += nbytes
                    if total > MAX_ARRAY_BYTES:
                        raise InputError(
                            f"{path}: its arrays would need {total} bytes of memory (at most {MAX_ARRAY_BYTES})"
                        )
                    member.seek(0)
                    arrays[name] = np.lib.format.read_array(member, allow_pickle=False)
    except InputError:
        raise
    except (
        zipfile.BadZipFile,
        zlib.error,
        EOFError,
        OSError,
        ValueError,
        KeyError,
        NotImplementedError,
        RuntimeError,
        OverflowError,
        UnicodeDecodeError,
    ) as err:
        raise InputError(f"{path}: cannot read as .npz ({short_error(err)})") from None
    return arrays


def _npy_header(member, what: str) -> tuple[tuple[int, ...], np.dtype]:
    """The shape and dtype an .npy member declares; object dtypes (pickles) are refused."""
    version = np.lib.format.read_magic(member)
    read = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
    shape, _, dtype = read(member)
    if dtype.hasobject:
        raise InputError(f"{what} holds Python objects, which are never loaded from a file")
    if any(n < 0 for n in shape):
        raise InputError(f"{what} declares a negative shape {shape}")
    return tuple(int(n) for n in shape), dtype


def short_error(err: BaseException, *, last_line: bool = False) -> str:
    """An exception as one short line (its last line: the cause, under an interpreter's traceback), without a
    library's advice on loading files unsafely."""
    lines = [line for line in str(err).splitlines() if line.strip()]
    text = " ".join(" ".join(lines[-1:] if last_line else lines).split()) or type(err).__name__
    if any(word in text for word in ("weights_only", "allow_pickle", "unsafe", "trust the source", "Traceback")):
        first = text.split(".")[0]
        text = (
            first
            if first != text and not any(w in first for w in ("weights_only", "allow_pickle", "unsafe", "Traceback"))
            else type(err).__name__
        )
    return text[:200]


def load_torch(path: str | os.PathLike, what: str) -> Any:
    """A torch file read with weights_only=True (tensors and plain types only)."""
    import pickle

    import torch

    path = check_input_file(path, what)
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError:
        raise InputError(
            f"{path}: not a {what}: it holds objects other than tensors and plain types, which are never loaded"
        ) from None
    except (
        RuntimeError,
        OSError,
        EOFError,
        ValueError,
        KeyError,
        TypeError,
        AttributeError,
        IndexError,
        zipfile.BadZipFile,
        UnicodeDecodeError,
        MemoryError,
        OverflowError,
    ) as err:
        raise InputError(f"{path}: not a readable {what} ({short_error(err)})") from None


def load_json(path: str | os.PathLike, what: str) -> Any:
    """A JSON file; NaN and Infinity are not JSON and are refused, as are deep nesting and huge files."""

    def refuse(constant: str) -> None:
        raise InputError(f"{path}: {constant} is not a JSON value")

    path = check_input_file(path, what, MAX_JSON_BYTES)
    try:
        return json.loads(path.read_text(encoding="utf-8"), parse_constant=refuse)
    except InputError:
        raise
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError, OSError) as err:
        raise InputError(f"{path}: not a valid JSON {what} ({short_error(err)})") from None


# The only tags a config may carry: YAML's own scalars and collections (`!!python/...` constructs objects).
YAML_PLAIN_TAGS = frozenset(f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "seq", "map"))


def check_yaml_text(text: str, path: Path) -> None:
    """Refuse YAML that is malformed, uses aliases (alias bombs), tags (`!!python/...`) or nests deeper than
    MAX_YAML_DEPTH, without building it."""
    import yaml

    depth = 0
    try:
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(event, yaml.AliasEvent):
                raise InputError(f"{path}: YAML aliases (*{event.anchor}) are not allowed in a config")
            tag = getattr(event, "tag", None)
            if tag and not isinstance(event, yaml.DocumentStartEvent) and tag not in YAML_PLAIN_TAGS:
                raise InputError(f"{path}: YAML tag {tag!r} is not allowed in a config")
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_YAML_DEPTH:
                    raise InputError(f"{path}: YAML nested deeper than {MAX_YAML_DEPTH} levels")
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
    except yaml.YAMLError as err:
        raise InputError(f"{path}: invalid YAML ({short_error(err)})") from None


def check_image_size(path: str | os.PathLike) -> tuple[int, int]:
    """An image file's (width, height) from its header, before decoding; a missing, corrupt or enormous image is
    an error (a PNG declaring 100,000 x 100,000 pixels would need 30 GB)."""
    from PIL import Image

    path = check_input_file(path, "image")
    try:
        with Image.open(path) as image:
            width, height = image.size
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as err:
        raise InputError(f"{path}: cannot read the image ({short_error(err)})") from None
    check_frame_size(width, height, str(path))
    return width, height


def check_frame_size(width: float, height: float, what: str) -> None:
    """An image or video frame size: at least 16 pixels a side, at most MAX_IMAGE_PIXELS."""
    if not (16 <= width and 16 <= height and width * height <= MAX_IMAGE_PIXELS):
        raise InputError(
            f"{what}: {width:g} x {height:g} pixels (at least 16 a side, at most {MAX_IMAGE_PIXELS} in all)"
        )


# ---------------------------------------------------------------- parsing in a child process


def call_isolated(function: Callable, *args, what: str, timeout_s: float = 120.0) -> Any:
    """`function(*args)` in a forked child process: a crash (segfault) or hang of a native parser becomes an
    InputError naming `what`, never the end of this process. The result must pickle."""
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    child = context.Process(target=_child, args=(send, function, args), daemon=True)
    child.start()
    send.close()
    try:
        if not receive.poll(timeout_s):
            raise InputError(f"{what}: reading it took more than {timeout_s:.0f} s (stopped); the file is corrupt")
        try:
            ok, value = receive.recv()
        except (EOFError, OSError):
            child.join(5)
            raise InputError(
                f"{what}: the parser crashed on it (exit status {child.exitcode}); the file is corrupt"
            ) from None
    finally:
        receive.close()
        if child.is_alive():
            child.kill()
        child.join()
    if not ok:
        raise InputError(value)
    return value


def _child(send, function: Callable, args: tuple) -> None:
    """The child's side of `call_isolated`: one (ok, value or message) through the pipe."""
    try:
        result = (True, function(*args))
    except InputError as err:
        result = (False, str(err))
    except BaseException as err:  # noqa: BLE001 - the parent reports it as an error on the file
        result = (False, f"{args[0] if args else 'input'}: cannot parse ({short_error(err)})")
    try:
        send.send(result)
    finally:
        send.close()


# ---------------------------------------------------------------- output paths and names


def _special(path: Path) -> bool:
    """Under /proc, /sys or /dev: never a place to write results."""
    resolved = str(path.resolve())
    return any(resolved == root or resolved.startswith(root + "/") for root in SPECIAL_ROOTS)


def _check_parent_writable(path: Path) -> None:
    """The nearest existing folder above `path` is a folder this process may write in (and not a full disk)."""
    parent = path.parent
    while not parent.exists():
        if parent.is_symlink():
            raise InputError(f"{path}: {parent} is a broken link")
        parent = parent.parent
    if not parent.is_dir():
        raise InputError(f"{path}: {parent} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{path}: cannot write in {parent} (permission denied or read-only)")
    stats = os.statvfs(parent)
    if stats.f_bavail * stats.f_frsize < (1 << 20):
        raise InputError(f"{path}: the disk holding {parent} is full")


def _same(a: Path, b: Path) -> bool:
    """The same file: one path, or two names of one file (a link)."""
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except OSError:
        return False


def check_output_file(
    path: str | os.PathLike,
    *,
    inputs: Iterable[str | os.PathLike | None] = (),
    suffixes: Sequence[str] | None = None,
    what: str = "output",
) -> Path:
    """An output file path that can be written: not a folder, device or kernel file, not one of `inputs`, in a
    writable folder (checked before any work)."""
    path = Path(path)
    if not str(path) or path.name in ("", ".", ".."):
        raise InputError(f"{what} {str(path)!r}: not a file name")
    if _special(path):
        raise InputError(f"{what} {path}: refusing to write under {', '.join(SPECIAL_ROOTS)}")
    if path.is_dir():
        raise InputError(f"{what} {path}: is a folder; give a file name")
    if path.exists() and not path.is_file():
        raise InputError(f"{what} {path}: exists and is not a regular file (a device, pipe or socket)")
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise InputError(f"{what} {path}: must end in {' or '.join(suffixes)}")
    for source in inputs:
        if source is not None and _same(path, Path(source)):
            raise InputError(f"{what} {path}: is also an input; writing it would destroy the input")
    _check_parent_writable(path)
    return path


def check_writable_dir(path: str | os.PathLike, what: str = "output folder") -> Path:
    """A folder that is or can be made writable: not a file, not under /proc, /sys, /dev."""
    path = Path(path)
    if not str(path):
        raise InputError(f"{what} '': not a folder name")
    if _special(path):
        raise InputError(f"{what} {path}: refusing to write under {', '.join(SPECIAL_ROOTS)}")
    if path.exists() and not path.is_dir():
        raise InputError(f"{what} {path}: exists and is not a folder")
    if path.is_dir() and not os.access(path, os.W_OK | os.X_OK):
        raise InputError(f"{what} {path}: cannot write in it (permission denied or read-only)")
    _check_parent_writable(path)
    return path


def check_output_dir(path: str | os.PathLike, *, inputs: Iterable[str | os.PathLike | None] = ()) -> Path:
    """An output folder a run may fill and replace as a whole (`fileio.staged_dir`): absent, empty or a previous
    run's result (one of RESULT_MARKERS at its top); holding none of `inputs` nor the current folder."""
    path = check_writable_dir(path)
    resolved = path.resolve()
    for inside in [*(Path(p) for p in inputs if p is not None), Path.cwd()]:
        if inside.exists() and inside.resolve().is_relative_to(resolved):
            raise InputError(
                f"output folder {path}: holds {inside}, which a new result would replace; choose another folder"
            )
    if path.is_dir() and any(path.iterdir()) and not any((path / m).is_file() for m in RESULT_MARKERS):
        raise InputError(f"output folder {path}: holds files that are not a vpa result; choose a new or empty folder")
    return path


def safe_name(text: str, default: str = "clip") -> str:
    """A file-name stem safe inside an output folder: letters, digits, '.', '_' and '-' only, no leading dot
    (so never '..' or a hidden file), at most 100 characters; `default` when nothing is left."""
    name = re.sub(r"[^A-Za-z0-9._-]+", "_", str(text)).lstrip(".")[:100].rstrip(".")
    return name or default


def unique_names(paths: Iterable[str | os.PathLike]) -> list[str]:
    """`safe_name` of each path's stem, made distinct ("walk", "walk_2", ...) in the given order."""
    names: list[str] = []
    taken: set[str] = set()
    for path in paths:
        base = safe_name(Path(path).stem)
        name, k = base, 1
        while name.lower() in taken:
            k += 1
            name = f"{base}_{k}"
        taken.add(name.lower())
        names.append(name)
    return names


def parse_simulators(text: str, allowed: Sequence[str], *, required: str | None = None) -> tuple[str, ...]:
    """A comma-separated simulator list: known names, no repeats, including `required`."""
    names = tuple(s.strip() for s in str(text).split(","))
    unknown = [n for n in names if n not in allowed]
    if unknown or len(set(names)) != len(names) or (required is not None and required not in names):
        need = f" and must include {required}" if required else ""
        raise InputError(f"--simulators {text!r}: must be distinct names among {list(allowed)}{need}")
    return names
