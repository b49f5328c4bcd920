"""Hostile input, interrupts and output paths (issue #29): the project's own corpus of broken files, bad options and
bad output paths, generated here, against every command that reads them.

Every bad input must give exit status 2 and exactly one line on stderr that names the problem (no traceback, no
library's advice on loading files unsafely), write nothing and lose nothing already there; no run may pass that did
not simulate its whole clip cleanly; malicious payloads never run. Cases that once crashed or hung the process run in
a subprocess with a timeout.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time
import typing
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from hostile import corpus as C
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sim.test_policy_system import ZeroPolicy, write_policy

from vpa_drake import robot, run_checks, validation
from vpa_drake.cli import LOG_DIR_ENV, main
from vpa_drake.errors import InputError
from vpa_drake.fileio import staged_dir
from vpa_drake.paths import models_dir
from vpa_drake.pose.motion import HUMAN_JOINTS, HumanMotion
from vpa_drake.pose.readers import read_motion
from vpa_drake.retarget.motion import RobotMotion

UNSAFE_ADVICE = ("allow_pickle", "weights_only", "unsafe", "trust the source", "Traceback")
PROPERTY = settings(
    max_examples=30,
    deadline=None,
    database=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


# ---------------------------------------------------------------- the corpus and how a case is judged


@pytest.fixture(scope="module")
def good(tmp_path_factory) -> dict[str, Path]:
    """One good file of every kind (each is read fine: the broken ones below are made from these)."""
    from pose.test_bvh import write_tiny_bvh

    d = tmp_path_factory.mktemp("good")
    human = C.human_motion()
    human.save(d / "human.npz")
    C.robot_motion().save(d / "robot.npz")
    C.save_named_arrays(d / "named.npz", human.joints)
    C.peer_reference(d / "peer.npz", C.robot_motion())
    C.write_c3d(d / "walk.c3d", human)
    (d / "image.png").write_bytes(C.png_bytes(64, 48))
    (d / "training.yaml").write_text(C.TRAINING_YAML)
    (d / "scenario.yaml").write_text(C.SCENARIO_YAML)
    files = {p.stem: p for p in d.iterdir()}
    files["bvh"] = write_tiny_bvh(d / "tiny.bvh")
    files["policy"] = Path(write_policy(d / "zero.onnx", module=ZeroPolicy()))
    return files


def vpa(capsys, *argv) -> tuple[int, str, str]:
    """`vpa ARGV` in this process: (exit status, stdout, stderr)."""
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def error_lines(err: str) -> list[str]:
    """stderr's lines as a terminal shows them (a progress bar redrawn with carriage returns is its last state)."""
    return [shown for line in err.splitlines() if (shown := line.split("\r")[-1]).strip()]


def assert_bad_input(rc: int, err: str, *mentions: str) -> str:
    """Exit status 2 with one line `vpa ...: error: ...` naming `mentions`; no traceback, no unsafe advice."""
    lines = error_lines(err)
    assert rc == 2, err
    assert len(lines) == 1 and lines[0].startswith("vpa ") and ": error: " in lines[0], err
    for word in UNSAFE_ADVICE:
        assert word not in err, err
    for word in mentions:
        assert word in lines[0], lines[0]
    return lines[0]


def bad(capsys, *argv, mentions: tuple[str, ...] = ()) -> str:
    rc, _, err = vpa(capsys, *argv)
    return assert_bad_input(rc, err, *mentions)


def vpa_subprocess(*argv, cwd: Path, timeout: float = 300.0) -> subprocess.CompletedProcess:
    """`vpa ARGV` in a child process (a crash or hang cannot take the tests with it). The timeout bounds a hang;
    it is generous because a loaded 2-core machine takes tens of seconds to start the interpreter and its imports."""
    env = {**os.environ, LOG_DIR_ENV: str(cwd / "logs")}
    return subprocess.run(
        [sys.executable, "-m", "vpa_drake.cli", *map(str, argv)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def hidden_or_partial(folder: Path) -> list[Path]:
    """Temporary files and staging folders left anywhere under `folder`."""
    return [
        p for p in folder.rglob("*") if p.name.startswith(".") or ".incomplete-" in p.name or ".replaced-" in p.name
    ]


def broken_variants(data: bytes) -> dict[str, bytes]:
    """The ways a file breaks: empty, cut, bit-flipped inside its first kilobytes (the compressed arrays), zeros,
    text."""
    return {
        "empty": b"",
        "one byte": data[:1],
        "cut in half": C.truncated(data, 0.5),
        "last byte cut": data[:-1],
        "bit flips": C.bit_flipped(data, seed=1, flips=3, start=80),
        "zeros": bytes(len(data)),
        "text": b"this is not the file you are looking for\n" * 4,
    }


# ---------------------------------------------------------------- corrupt npz in every command that reads one


@pytest.mark.parametrize("variant", ["empty", "one byte", "cut in half", "last byte cut", "bit flips", "zeros", "text"])
def test_corrupt_npz_is_one_line_in_every_command(good, tmp_path, capsys, variant):
    """BadZipFile, zlib.error, EOFError ... never reach the user; nothing is written."""
    for kind in ("human", "robot"):
        data = broken_variants(good[kind].read_bytes())[variant]
        path = tmp_path / f"{kind}.npz"
        path.write_bytes(data)
        with pytest.raises(InputError):
            (HumanMotion if kind == "human" else RobotMotion).load(path)
    human, robot = tmp_path / "human.npz", tmp_path / "robot.npz"
    bad(capsys, "pose", human, "-o", tmp_path / "pose.npz", "--no-progress", mentions=(str(human),))
    bad(capsys, "retarget", human, "-o", tmp_path / "retarget.npz", mentions=(str(human),))
    bad(capsys, "run", human, "--policy", good["policy"], "--output", tmp_path / "run", mentions=(str(human),))
    bad(
        capsys,
        "track",
        "--policy",
        good["policy"],
        "--motion",
        robot,
        "--output",
        tmp_path / "track",
        mentions=(str(robot),),
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["human.npz", "robot.npz"]


def test_npy_header_declaring_1e9_frames_is_refused_without_allocating(good, tmp_path, capsys):
    human = HumanMotion.load(good["human"])
    path = C.npz_with_header(
        tmp_path / "huge.npz",
        {
            "joints": human.joints,
            "joint_names": np.array(HUMAN_JOINTS),
            "fps": np.array(human.fps),
            "confidence": human.confidence,
        },
        {"joints": (10**9, 21, 3)},
    )
    message = bad(capsys, "retarget", path, "-o", tmp_path / "out.npz", mentions=(str(path), "joints"))
    assert "declares shape (1000000000, 21, 3)" in message
    motion = RobotMotion.load(good["robot"])
    arrays = {
        "qpos": motion.qpos,
        "qvel": motion.qvel,
        "keypoints": motion.keypoints,
        "fps": np.array(motion.fps),
        "keypoint_names": np.array(robot.KEYPOINT_NAMES),
        "joint_names": np.array(robot.JOINT_NAMES),
    }
    path = C.npz_with_header(tmp_path / "huge_robot.npz", arrays, {"qpos": (4 * 10**9, 30)})
    bad(capsys, "track", "--policy", good["policy"], "--motion", path, "--output", tmp_path / "t", mentions=("qpos",))


def test_pickled_arrays_are_never_loaded(good, tmp_path, capsys):
    path = tmp_path / "pickled.npz"
    np.savez(
        path,
        joints=np.array([{"x": 1}], dtype=object),
        joint_names=np.array(HUMAN_JOINTS),
        fps=np.array(30.0),
        confidence=np.zeros((1, 21)),
    )
    bad(capsys, "pose", path, "-o", tmp_path / "out.npz", mentions=("Python objects",))


@pytest.mark.parametrize(
    "array, mentions",
    [
        (np.ones((45, 21, 3), dtype=bool), "real numbers"),
        (np.ones((45, 21, 3), dtype=complex), "real numbers"),
    ],
)
def test_bool_or_complex_joint_arrays_are_refused(tmp_path, capsys, array, mentions):
    path = C.save_named_arrays(tmp_path / "odd.npz", array)
    bad(capsys, "pose", path, "-o", tmp_path / "out.npz", mentions=(mentions,))


def test_integer_millimetres_are_not_read_as_metres(good, tmp_path, capsys):
    """A named-array npz in integer mm: read as metres it is a 1.6 km person, refused with a hint on --units."""
    human = HumanMotion.load(good["human"])
    path = C.save_named_arrays(tmp_path / "mm.npz", np.round(1000 * human.joints).astype(np.int32))
    bad(capsys, "pose", path, "-o", tmp_path / "out.npz", mentions=("from ankle to head", "--units"))
    assert vpa(capsys, "pose", path, "-o", tmp_path / "out.npz", "--units", "mm", "--no-progress")[0] == 0


def test_nan_and_odd_human_motions_name_the_file(good, tmp_path, capsys):
    human = HumanMotion.load(good["human"])
    arrays = {
        "joints": human.joints,
        "joint_names": np.array(HUMAN_JOINTS),
        "fps": np.array(human.fps),
        "confidence": human.confidence,
        "source": np.array("INTERNAL-SOURCE-TEXT"),
    }
    cases = {
        "nan": {"joints": np.where(np.arange(45)[:, None, None] == 7, np.nan, human.joints)},
        "far_joint": {
            "joints": np.where(
                (np.arange(21) == 8)[None, :, None] & (np.arange(45) == 5)[:, None, None],
                np.float32(1e30),
                human.joints,
            )
        },
        "fps_1e9": {"fps": np.array(1e9)},
        "fps_text": {"fps": np.array("fast")},
    }
    for name, change in cases.items():
        path = tmp_path / f"{name}.npz"
        np.savez(path, **(arrays | change))
        message = bad(
            capsys, "run", path, "--policy", good["policy"], "--output", tmp_path / "out", mentions=(str(path),)
        )
        assert "INTERNAL-SOURCE-TEXT" not in message
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("seconds, frames", [(0.9, None), (None, 1)])
def test_too_short_clips_are_refused_before_verification(good, tmp_path, capsys, seconds, frames):
    """A 0.9 s mocap clip or a one-frame motion is named as too short (never 'no stretch shows a person')."""
    human = HumanMotion.load(good["human"])
    short = human.frames(0, frames or int(seconds * human.fps))
    short.save(tmp_path / "short.npz")
    bad(
        capsys,
        "run",
        tmp_path / "short.npz",
        "--policy",
        good["policy"],
        "--output",
        tmp_path / "out",
        mentions=("short.npz", "a simulated clip needs at least 1 s"),
    )
    robot = RobotMotion.load(good["robot"])
    n = frames or int(seconds * robot.fps)
    RobotMotion(robot.qpos[:n], robot.qvel[:n], robot.keypoints[:n], robot.fps).save(tmp_path / "short_robot.npz")
    bad(
        capsys,
        "track",
        "--policy",
        good["policy"],
        "--motion",
        tmp_path / "short_robot.npz",
        "--output",
        tmp_path / "t",
        mentions=("short_robot.npz", "at least 1 s"),
    )


def test_bvh_frame_time_1e300_is_not_1e300_fps(tmp_path, capsys):
    from pose.test_bvh import tiny_bvh_text, tiny_frames

    path = tmp_path / "fast.bvh"
    path.write_text(tiny_bvh_text(tiny_frames()).replace("Frame Time: 0.0333333", "Frame Time: 1e-300"))
    bad(capsys, "pose", path, "-o", tmp_path / "out.npz", "--no-progress", mentions=("fast.bvh", "fps"))


# ---------------------------------------------------------------- C3D: validated header, parsed in a child process


def test_c3d_cut_in_half_is_truncated_not_a_shorter_clip(good, tmp_path, capsys):
    path = tmp_path / "half.c3d"
    path.write_bytes(C.truncated(good["walk"].read_bytes(), 0.5))
    bad(capsys, "pose", path, "-o", tmp_path / "out.npz", "--no-progress", mentions=("truncated",))


def test_damaged_c3d_never_kills_the_process(good, tmp_path):
    """Flipped bytes after the header once crashed `pose`, `run` and `eval-retarget` inside ezc3d."""
    data = good["walk"].read_bytes()
    variants = {
        f"flip{seed}.c3d": C.bit_flipped(data, seed=seed, flips=flips, start=512)
        for seed, flips in ((0, 1), (1, 8), (2, 64), (3, 512))
    }
    variants["header.c3d"] = C.bit_flipped(data, seed=4, flips=8, start=0)[:512] + data[512:]
    mocap = tmp_path / "mocap"
    mocap.mkdir()
    for name, blob in variants.items():
        (mocap / name).write_bytes(blob)
    for name in variants:
        result = vpa_subprocess("pose", mocap / name, "-o", tmp_path / f"{name}.npz", "--no-progress", cwd=tmp_path)
        assert result.returncode in (0, 2), result.stderr  # never a signal (negative) or an internal error
        if result.returncode == 2:
            assert_bad_input(result.returncode, result.stderr)
        else:
            assert HumanMotion.load(tmp_path / f"{name}.npz").num_frames > 0
    policy = good["policy"]
    result = vpa_subprocess("run", mocap / "flip2.c3d", "--policy", policy, "--output", tmp_path / "run", cwd=tmp_path)
    assert result.returncode in (1, 2) and "Traceback" not in result.stderr, result.stderr
    result = vpa_subprocess(
        "eval-retarget",
        "--mocap",
        mocap,
        "--suite",
        "",
        "--trial-subjects",
        "0",
        "-o",
        tmp_path / "eval.json",
        cwd=tmp_path,
    )
    assert_bad_input(result.returncode, result.stderr)


def _segfault() -> None:
    os.kill(os.getpid(), signal.SIGSEGV)


def test_a_parser_crash_or_hang_in_the_child_is_an_error():
    with pytest.raises(InputError, match="the parser crashed on it"):
        validation.call_isolated(_segfault, what="crash.c3d")
    start = time.perf_counter()
    with pytest.raises(InputError, match="took more than 1 s"):
        validation.call_isolated(time.sleep, 60, what="hang.c3d", timeout_s=1.0)
    assert time.perf_counter() - start < 10
    assert validation.call_isolated(sum, [1, 2], what="fine") == 3


# ---------------------------------------------------------------- images and videos


def test_png_declaring_100000_squared_pixels_is_refused_before_decoding(good, tmp_path, capsys):
    path = tmp_path / "bomb.png"
    path.write_bytes(C.png_bytes(100_000, 100_000, idat=b"x" * 64))
    bad(capsys, "pose", path, "-o", tmp_path / "out.npz", "--no-progress", mentions=("bomb.png", "pixels"))
    bad(capsys, "run", path, "--policy", good["policy"], "--output", tmp_path / "run", mentions=("bomb.png",))


@pytest.mark.parametrize("variant", ["empty", "cut in half", "bit flips", "text"])
def test_broken_images_and_videos_are_one_line(good, tmp_path, capsys, variant):
    data = broken_variants(good["image"].read_bytes())[variant]
    (tmp_path / "broken.png").write_bytes(data)
    (tmp_path / "broken.mp4").write_bytes(data)
    for name in ("broken.png", "broken.mp4"):
        bad(capsys, "pose", tmp_path / name, "-o", tmp_path / "out.npz", "--no-progress", mentions=(name,))
    assert not (tmp_path / "out.npz").exists()


# ---------------------------------------------------------------- policies, metadata and checkpoints


def test_bad_policy_files_are_refused_before_any_run(good, tmp_path, capsys):
    """Not a model, a teacher's network with a student's metadata, metadata of the wrong type or making actions NaN."""
    from vpa_drake.rl import obs as O

    meta = C.policy_meta(good["policy"])
    teacher_net = tmp_path / "teacher_net.pt"  # an older TorchScript file: its network takes the teacher's inputs
    torch.jit.script(torch.nn.Linear(sum(O.group_size(g) for g in O.TEACHER_GROUPS), 23)).save(str(teacher_net))
    onnx_bytes = good["policy"].read_bytes()
    cases = {
        "not a model": ("p.onnx", b"\x08\x01 not a model" * 10, meta),
        "teacher network, student JSON": ("p.pt", teacher_net.read_bytes(), meta),
        "JSON disagrees with the model": ("p.onnx", onnx_bytes, meta | {"action_scale": 0.5}),
        "action_scale text": ("p.onnx", onnx_bytes, meta | {"action_scale": "big"}),
        "action_scale NaN": ("p.onnx", onnx_bytes, meta | {"action_scale": float("nan")}),
        "action_scale 1e30": ("p.onnx", onnx_bytes, meta | {"action_scale": 1e30}),
        "input_groups number": ("p.onnx", onnx_bytes, meta | {"input_groups": 5}),
        "unknown group": ("p.onnx", onnx_bytes, meta | {"input_groups": ["telepathy"]}),
        "kind number": ("p.onnx", onnx_bytes, meta | {"kind": 7}),
        "not an object": ("p.onnx", onnx_bytes, [1, 2, 3]),
        "cut JSON": ("p.onnx", onnx_bytes, None),
    }
    for name, (file_name, model, metadata) in cases.items():
        policy = tmp_path / file_name
        policy.write_bytes(model)
        text = json.dumps(meta)[:100] if metadata is None else json.dumps(metadata)
        policy.with_suffix(".json").write_text(text)
        bad(
            capsys, "track", "--policy", policy, "--motion", good["robot"], "--output", tmp_path / "t", mentions=("p.",)
        )
        if name == "teacher network, student JSON":
            bad(capsys, "verify", "--policy", policy, "--output", tmp_path / "v", mentions=("observation values",))
            bad(
                capsys,
                "run",
                good["bvh"],
                "--policy",
                policy,
                "--output",
                tmp_path / "r",
                mentions=("observation values",),
            )
        for leftover in (policy, policy.with_suffix(".json")):
            leftover.unlink()
    assert [p.name for p in tmp_path.iterdir()] == ["teacher_net.pt"]


def test_wrong_checkpoints_are_refused(good, tmp_path, capsys):
    """`--lifter` given the retargeting network's checkpoint, or a random file; a training checkpoint that is not
    one."""
    retarget_net = models_dir() / "retarget" / "retarget_net.pt"
    bad(
        capsys,
        "pose",
        good["image"],
        "-o",
        tmp_path / "o.npz",
        "--lifter",
        retarget_net,
        "--no-progress",
        mentions=("not a lifter checkpoint",),
    )
    junk = tmp_path / "junk.pt"
    junk.write_bytes(os.urandom(2048))
    bad(
        capsys,
        "pose",
        good["image"],
        "-o",
        tmp_path / "o.npz",
        "--lifter",
        junk,
        "--no-progress",
        mentions=("junk.pt",),
    )
    bad(
        capsys,
        "retarget",
        good["human"],
        "-o",
        tmp_path / "o.npz",
        "--method",
        "net",
        "--weights",
        junk,
        mentions=("junk.pt",),
    )


def test_malicious_payloads_never_run(good, tmp_path, capsys):
    marker = tmp_path / "PWNED"

    class Payload:
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    torch.save({"config": Payload()}, tmp_path / "evil.pt")
    bad(
        capsys,
        "pose",
        good["image"],
        "-o",
        tmp_path / "o.npz",
        "--lifter",
        tmp_path / "evil.pt",
        "--no-progress",
        mentions=("never loaded",),
    )
    (tmp_path / "evil.yaml").write_text(f'run_dir: !!python/object/apply:os.system ["touch {marker}"]\n')
    bad(capsys, "train", "teacher", "--config", tmp_path / "evil.yaml", mentions=("tag",))
    (tmp_path / "evil_scenario.yaml").write_text(f'output_dir: !!python/object/apply:os.system ["touch {marker}"]\n')
    bad(capsys, "stand", "--scenario", tmp_path / "evil_scenario.yaml", "--output", tmp_path / "s", mentions=("tag",))
    with open(tmp_path / "evil.npz", "wb") as f:
        np.savez(f, joints=np.array([Payload()], dtype=object))
    bad(capsys, "pose", tmp_path / "evil.npz", "-o", tmp_path / "o.npz", mentions=("never loaded",))
    assert not marker.exists()


# ---------------------------------------------------------------- YAML: training config and scenario


BILLION_LAUGHS = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{n}: &{n} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n"
    for p, n in zip("abcdefgh", "bcdefghi", strict=False)
)


@pytest.mark.parametrize(
    "text, mentions",
    [
        ("env:\n  num_envs: many\n", ("env.num_envs", "integer")),
        ("ppo:\n  learning_rate: fast\n", ("ppo.learning_rate", "number")),
        ("ppo:\n  learning_rate: .nan\n", ("ppo.learning_rate", "finite")),
        ("env:\n  num_envs: 0\n", ("env.num_envs: must be within [1, 65536]",)),
        ("env:\n  num_envs: true\n", ("env.num_envs",)),
        ("seed: -1\n", ("seed",)),
        ("checkpoint_every_s: 0\n", ("checkpoint_every_s",)),
        ("env:\n  randomization:\n    friction: [2.0, 1.0]\n", ("low <= high",)),
        ("env:\n  motions: models/x.npz\n", ("env.motions", "list")),
        ("env:\n  physics:\n    time_step: -0.005\n", ("mujoco.time_step",)),
        ("env: [unclosed\n", ("YAML",)),
        ("env:\n  x: " + "[" * 200 + "]" * 200 + "\n", ("nested deeper",)),
        ("run_dir: !!python/name:os.system\n", ("tag",)),
        ("- 1\n- 2\n", ("expected a mapping",)),
        ("\x00\xff binary", ("train.yaml",)),
    ],
)
def test_training_yaml_is_typed(tmp_path, capsys, text, mentions):
    path = tmp_path / "train.yaml"
    path.write_bytes(text.encode("latin1"))
    bad(capsys, "train", "teacher", "--config", path, mentions=mentions)
    assert not (tmp_path / "runs").exists()


def test_yaml_alias_bomb_as_checkpoint_every_s_is_refused_at_once(tmp_path):
    """Once ran past 90 s and wrote a 353 MB checkpoint."""
    path = tmp_path / "bomb.yaml"
    path.write_text(BILLION_LAUGHS + "checkpoint_every_s: *i\n")
    result = vpa_subprocess("train", "teacher", "--config", path, cwd=tmp_path)
    assert_bad_input(result.returncode, result.stderr, "aliases")
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize(
    "change, mentions",
    [
        ("duration_s: .nan", "duration_s"),
        ("kp_scale: .nan", "kp_scale"),
        ("friction: .nan", "friction"),
        ("friction: -1", "friction"),
        ("mujoco:\n  time_step: 0.0", "mujoco.time_step"),
        ("mujoco:\n  time_step: -0.005", "mujoco.time_step"),
        ("mujoco:\n  time_step: 0.003", "does not divide"),
        ("mujoco:\n  contact_time_constant_s: 0.005", "mujoco.contact_time_constant_s"),
        ("drop_height_m: 1.0e9", "drop_height_m"),
        ("random_seed: -1", "random_seed"),
        ("push:\n  force_n: .inf", "push.force_n"),
        ("contact_model: soap", "contact_model"),
        ("time_step: [1, 2]", "scenario"),
        ("a: &a 1\nfriction: *a", "aliases"),
    ],
)
def test_scenario_yaml_is_finite_and_bounded(good, tmp_path, capsys, change, mentions):
    path = tmp_path / "scenario.yaml"
    path.write_text(change + "\n")
    bad(capsys, "stand", "--scenario", path, "--output", tmp_path / "out", mentions=(mentions, str(path)))
    bad(capsys, "verify", "--policy", good["policy"], "--scenario", path, "--output", tmp_path / "v")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scenario.yaml"]


@pytest.mark.parametrize(
    "change, mentions",
    [
        ("time_step: .nan", "time_step"),  # once a raw Drake assertion (multibody_plant.cc 'time_step >= 0')
        ("recording_fps: 1.0e9", "recording_fps"),  # once a hang
    ],
)
def test_scenarios_that_crashed_or_hung_drake(tmp_path, change, mentions):
    path = tmp_path / "scenario.yaml"
    path.write_text(change + "\n")
    result = vpa_subprocess("stand", "--scenario", path, "--output", tmp_path / "out", cwd=tmp_path)
    assert_bad_input(result.returncode, result.stderr, mentions)


# ---------------------------------------------------------------- options: numbers and names


@pytest.mark.parametrize(
    "argv, mentions",
    [
        (["retarget", "{human}", "-o", "{tmp}/o.npz", "--fps", "nan"], "--fps"),
        (["retarget", "{human}", "-o", "{tmp}/o.npz", "--fps", "inf"], "--fps"),
        (["retarget", "{human}", "-o", "{tmp}/o.npz", "--fps", "1e9"], "--fps"),
        (["retarget", "{human}", "-o", "{tmp}/o.npz", "--fps", "-5"], "--fps"),
        (["actions", "make", "pipe_carry", "--seed", "-1", "-o", "{tmp}/o.npz"], "--seed"),
        (["demo", "--seed", "99999999999", "--output", "{tmp}/o"], "--seed"),
        (["pose", "{bvh}", "-o", "{tmp}/o.npz", "--fps", "0"], "--fps"),
        (["run", "{bvh}", "--fov-deg", "500", "--output", "{tmp}/o"], "--fov-deg"),
        (["stand", "--duration", "nan", "--output", "{tmp}/o"], "--duration"),
        (["train", "teacher", "--config", "{training}", "--max-iterations", "-3"], "--max-iterations"),
        (["run", "{bvh}", "--simulators", "gazebo", "--policy", "{policy}", "--output", "{tmp}/o"], "--simulators"),
        (
            ["run", "{bvh}", "--simulators", "mujoco", "--policy", "{policy}", "--output", "{tmp}/o"],
            "must include drake",
        ),
        (["run", "{bvh}", "--policy", "{tmp}/none.pt", "--output", "{tmp}/o"], "none.pt"),
        (["verify", "--policy", "{policy}", "--simulators", "drake,drake", "--output", "{tmp}/o"], "--simulators"),
    ],
)
def test_bad_options_are_refused_before_any_work(good, tmp_path, capsys, argv, mentions):
    """--fps -5 is named as --fps (never 'the motion has no frames'); --simulators and --policy before pose."""
    names = {
        "human": good["human"],
        "bvh": good["bvh"],
        "policy": good["policy"],
        "training": good["training"],
        "tmp": tmp_path,
    }
    message = bad(capsys, *(a.format(**names) for a in argv), mentions=(mentions,))
    assert "no frames" not in message
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- output paths


def test_bad_output_paths_are_refused_first(good, tmp_path, capsys):
    (tmp_path / "folder").mkdir()
    (tmp_path / "afile").write_text("mine")
    human = tmp_path / "human.npz"
    human.write_bytes(good["human"].read_bytes())
    for output, mentions in (
        (tmp_path / "folder", "is a folder"),
        (tmp_path / "afile" / "x.npz", "is a file"),
        ("/proc/self/x.npz", "/proc"),
        ("/dev/full", "/dev"),
        ("/dev/null", "/dev"),
    ):
        bad(capsys, "pose", human, "-o", output, mentions=(mentions,))
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode) and stat.S_ISCHR(os.stat("/dev/null").st_mode)
    before = human.read_bytes()
    bad(capsys, "retarget", human, "-o", human, mentions=("is also an input",))
    bad(capsys, "retarget", human, "-o", tmp_path / "r.npz", "--report", human, mentions=("must end in .json",))
    assert human.read_bytes() == before
    for output, mentions in (
        (tmp_path / "afile", "not a folder"),
        (tmp_path, "holds"),
        ("/proc/vpa", "/proc"),
        (tmp_path / "afile" / "run", "is a file"),
    ):
        bad(capsys, "run", human, "--policy", good["policy"], "--output", output, mentions=(mentions,))
        bad(
            capsys,
            "track",
            "--policy",
            good["policy"],
            "--motion",
            good["robot"],
            "--output",
            output,
            mentions=(mentions,),
        )
    bad(capsys, "actions", "make", "pipe_carry", "-o", tmp_path / "folder", mentions=("is a folder",))
    bad(capsys, "eval-retarget", "-o", "/proc/eval.json", mentions=("/proc",))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "folder", "human.npz"]
    assert (tmp_path / "afile").read_text() == "mine" and not any((tmp_path / "folder").iterdir())


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_output_folder_is_refused(good, tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        bad(capsys, "pose", good["bvh"], "-o", locked / "o.npz", mentions=("cannot write",))
        bad(
            capsys,
            "run",
            good["bvh"],
            "--policy",
            good["policy"],
            "--output",
            locked / "run",
            mentions=("cannot write",),
        )
    finally:
        locked.chmod(0o755)


def test_safe_and_unique_names():
    assert validation.safe_name("...") == "clip" and validation.safe_name("..") == "clip"
    assert validation.safe_name("<b>walk</b>") == "_b_walk_b_"
    assert validation.safe_name(".hidden") == "hidden" and validation.safe_name("a/../b") == "a_.._b"
    assert validation.unique_names(["a/walk.npz", "b/walk.npz", "c/Walk.npz", "...npz"]) == [
        "walk",
        "walk_2",
        "Walk_3",
        "clip",
    ]


def test_track_keeps_every_clip_inside_its_output(good, tmp_path, capsys, monkeypatch):
    """Two clips of one file name in different folders and a clip named '...npz' each get their own folder."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT into the current folder on a warning
    clips = [tmp_path / "a" / "walk.npz", tmp_path / "b" / "walk.npz", tmp_path / "c" / "...npz"]
    for clip in clips:
        clip.parent.mkdir()
        clip.write_bytes(good["robot"].read_bytes())
    out = tmp_path / "sub" / "out"
    rc, stdout, _ = vpa(capsys, "track", "--policy", good["policy"], "--motion", *clips, "--output", out)
    summary = json.loads((out / "summary.json").read_text())
    assert rc == (0 if summary["completed"] == 3 else 1)
    assert sorted(summary["per_clip"]) == ["clip", "walk", "walk_2"]
    assert sorted(p.name for p in out.iterdir()) == ["clip", "summary.json", "walk", "walk_2"]
    assert sorted(p.name for p in out.parent.iterdir()) == ["out"]
    assert all((out / n / "metrics.json").is_file() for n in summary["per_clip"])


# ---------------------------------------------------------------- no false pass


class Glitch(torch.nn.Module):
    """A policy that outputs NaN at one call (MuJoCo then zeroes the controls for that step and warns)."""

    def __init__(self, inner: torch.jit.ScriptModule, at: int):
        super().__init__()
        self.inner = inner
        self.calls = 0
        self.at = at

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        self.calls += 1
        y = self.inner(x)
        if self.calls == self.at:
            y = y * float("nan")
        return y


def test_a_simulator_warning_is_never_a_pass(good, torchscript_student, tmp_path, capsys, monkeypatch):
    """The student tracks the clip, but one NaN action near the end made MuJoCo warn: once "success": true.
    (The glitch needs a stateful network: TorchScript, which older policies still are.)"""
    monkeypatch.chdir(tmp_path)
    student = torchscript_student
    frames = RobotMotion.load(good["robot"]).num_frames
    for name, at in (("glitchy", frames - 2), ("steady", -1)):
        torch.jit.script(Glitch(torch.jit.load(str(student)), at=at)).save(str(tmp_path / f"{name}.pt"))
        (tmp_path / f"{name}.json").write_text(student.with_suffix(".json").read_text())
    rc, _, _ = vpa(
        capsys, "track", "--policy", tmp_path / "glitchy.pt", "--motion", good["robot"], "--output", tmp_path / "out"
    )
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert rc == 1 and metrics["success"] is False and metrics["run_check"] == run_checks.SIMULATOR_WARNING
    assert metrics["failure_mode"] == run_checks.SIMULATOR_WARNING and metrics["fell_at_s"] is None
    rc, _, _ = vpa(
        capsys, "track", "--policy", tmp_path / "steady.pt", "--motion", good["robot"], "--output", tmp_path / "steady"
    )
    steady = json.loads((tmp_path / "steady" / "metrics.json").read_text())
    assert steady["run_check"] is None and steady["fell_at_s"] is None and rc == (0 if steady["success"] else 1)


def test_run_checks():
    times = np.arange(0.0, 6.0, 0.02)
    assert run_checks.run_failure(simulated_s=6.0, clip_s=6.0, tolerance_s=0.01, times=times, state=[times]) is None
    assert run_checks.incomplete(1.5, 6.0, 0.01) == run_checks.INCOMPLETE
    assert run_checks.incomplete(float("nan"), 6.0, 0.01) == run_checks.INCOMPLETE
    restarted = np.concatenate([times[:200], times[:75]])  # MuJoCo reset the state (and its clock) at 4 s
    assert run_checks.reset(restarted) == run_checks.SIMULATOR_RESET
    assert run_checks.non_finite([times, np.array([0.0, np.nan])]) == run_checks.NON_FINITE_STATE
    assert run_checks.warned(1) == run_checks.SIMULATOR_WARNING and run_checks.warned(0) is None
    fell = {"success": False, "failure_mode": "loss of balance"}
    assert run_checks.apply_run_failure(dict(fell), run_checks.INCOMPLETE)["failure_mode"] == "loss of balance"
    assert run_checks.apply_run_failure(dict(fell), run_checks.SIMULATOR_RESET)["failure_mode"] == "simulator reset"
    passed = run_checks.apply_run_failure({"success": True, "failure_mode": None}, run_checks.INCOMPLETE)
    assert passed["success"] is False and passed["run_check"] == run_checks.INCOMPLETE


def test_robot_motion_at_1e_9_fps_is_refused_not_tracked_forever(good, tmp_path):
    path = tmp_path / "slow.npz"
    with np.load(good["robot"]) as data:
        np.savez(path, **{k: data[k] for k in data.files} | {"fps": np.array(1e-9)})
    result = vpa_subprocess(
        "track", "--policy", good["policy"], "--motion", path, "--output", tmp_path / "t", cwd=tmp_path
    )
    assert_bad_input(result.returncode, result.stderr, "fps")


# ---------------------------------------------------------------- nothing lost, nothing mixed, interrupts


def earlier_result(folder: Path) -> dict[str, bytes]:
    """A folder holding an earlier run's result; its files and bytes."""
    folder.mkdir(parents=True)
    for name, text in (
        ("report.json", "{}"),
        ("report.md", "# earlier"),
        ("earlier_plots.png", "png"),
        ("earlier_human_motion.npz", "npz"),
    ):
        (folder / name).write_text(text)
    return snapshot(folder)


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_a_failed_command_loses_nothing(good, tmp_path, capsys):
    out = tmp_path / "out.npz"
    out.write_bytes(good["human"].read_bytes())
    broken = tmp_path / "broken.bvh"
    broken.write_text("HIERARCHY\nROOT")
    bad(capsys, "pose", broken, "-o", out)
    assert out.read_bytes() == good["human"].read_bytes()
    before = earlier_result(tmp_path / "result")
    bad(capsys, "run", broken, "--policy", good["policy"], "--output", tmp_path / "result")
    assert snapshot(tmp_path / "result") == before and not hidden_or_partial(tmp_path)


def start_run(good: dict, out: Path, cwd: Path) -> subprocess.Popen:
    """`vpa run` on the generated person, with the zero policy, into `out`, in a child process."""
    env = {**os.environ, LOG_DIR_ENV: str(cwd / "logs")}
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "vpa_drake.cli",
            "run",
            str(good["human"]),
            "--policy",
            str(good["policy"]),
            "--output",
            str(out),
        ],
        cwd=cwd,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def wait_for_staging(child: subprocess.Popen, out: Path, timeout_s: float = 90.0) -> None:
    """Until the run has started writing (its staging folder exists)."""
    deadline = time.monotonic() + timeout_s
    while not list(out.parent.glob(f"{out.name}.incomplete-*")):
        assert child.poll() is None and time.monotonic() < deadline, "the run ended before it wrote anything"
        time.sleep(0.05)


@pytest.mark.parametrize("sig, delay_s", [(signal.SIGINT, 0.0), (signal.SIGINT, 2.5), (signal.SIGTERM, 1.0)])
def test_an_interrupted_run_leaves_the_earlier_result_whole(good, tmp_path, sig, delay_s):
    """SIGINT/SIGTERM at some moment of `vpa run` (this long after it starts writing) over an earlier result: the
    earlier result stays as it was (never new motions beside the old report), or the new one is complete; no
    temporary files either way."""
    out = tmp_path / "out"
    before = earlier_result(out)
    child = start_run(good, out, tmp_path)
    wait_for_staging(child, out)
    time.sleep(delay_s)
    child.send_signal(sig)
    _, err = child.communicate(timeout=300)

    def new_result_whole() -> bool:
        after = snapshot(out)
        return "earlier_plots.png" not in after and bool(json.loads(after["report.json"])["actions"])

    if child.returncode in (0, 1):  # it finished first: then the new result is whole
        assert new_result_whole()
    else:  # 128 + signal as a shell shows it: exit(130), or the signal itself where Python re-raises it at exit
        assert child.returncode in {signal.SIGINT: (130, -2), signal.SIGTERM: (143, -15)}[sig], err
        assert "Traceback" not in err and (child.returncode < 0 or "nothing half-written" in error_lines(err)[-1]), err
        # the earlier result, or (the signal came after the result's one rename, on a loaded machine) the new one
        assert snapshot(out) == before or new_result_whole()
    assert not hidden_or_partial(tmp_path)


def test_a_killed_run_leaves_the_earlier_result_and_a_visible_staging_folder_the_next_run_removes(good, tmp_path):
    out = tmp_path / "out"
    before = earlier_result(out)
    child = start_run(good, out, tmp_path)
    wait_for_staging(child, out)
    time.sleep(1.5)
    child.kill()
    child.wait(timeout=60)
    assert snapshot(out) == before
    leftover = [p for p in tmp_path.iterdir() if p.name.startswith("out.incomplete-")]
    assert len(leftover) == 1 and not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # says what it is
    with staged_dir(out) as stage:  # the next run: the killed one's staging folder goes, the result replaces out
        (stage / "report.json").write_text("{}")
    assert snapshot(out) == {"report.json": b"{}"} and not hidden_or_partial(tmp_path)


def test_staged_dir_interrupted_or_failed_keeps_the_old_result(tmp_path):
    out = tmp_path / "out"
    before = earlier_result(out)
    for error in (KeyboardInterrupt, InputError):
        with pytest.raises(error):
            with staged_dir(out) as stage:
                (stage / "new_robot_motion.npz").write_text("half")
                raise error("stop")
        assert snapshot(out) == before and not hidden_or_partial(tmp_path)


# ---------------------------------------------------------------- property-based: the readers and YAML loaders


def _mutate(data: bytes, how: str, where: float, seed: int, count: int) -> bytes:
    if how == "truncate":
        return C.truncated(data, where)
    if how == "flip":
        return C.bit_flipped(data, seed, count, start=int(where * len(data)))
    start = int(where * len(data))
    return data[:start] + np.random.default_rng(seed).bytes(count) + data[start + count :]


MUTATIONS = st.tuples(
    st.sampled_from(["truncate", "flip", "splice"]), st.floats(0.0, 1.0), st.integers(0, 2**16), st.integers(1, 64)
)


def _accepts_or_refuses(read, path: Path) -> None:
    """`read(path)` returns or raises InputError (nothing else, no MemoryError, no other exception)."""
    try:
        read(path)
    except InputError as err:
        for word in UNSAFE_ADVICE:
            assert word not in str(err)


@PROPERTY
@given(kind=st.sampled_from(["human", "robot", "named", "peer"]), mutation=MUTATIONS)
def test_npz_readers_property(good, tmp_path, kind, mutation):
    from vpa_drake.rl.clips import load_clip

    path = tmp_path / f"{kind}.npz"
    path.write_bytes(_mutate(good[kind].read_bytes(), *mutation))
    readers = {"human": HumanMotion.load, "robot": RobotMotion.load, "named": read_motion, "peer": load_clip}
    _accepts_or_refuses(readers[kind], path)


@PROPERTY
@given(mutation=MUTATIONS)
def test_bvh_reader_property(good, tmp_path, mutation):
    path = tmp_path / "m.bvh"
    path.write_bytes(_mutate(good["bvh"].read_bytes(), *mutation))
    _accepts_or_refuses(read_motion, path)


@settings(
    max_examples=12,
    deadline=None,
    database=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(mutation=MUTATIONS)
def test_c3d_reader_property(good, tmp_path, monkeypatch, mutation):
    import vpa_drake.pose.c3d as c3d

    monkeypatch.setattr(c3d, "PARSE_TIMEOUT_S", 3.0)
    path = tmp_path / "m.c3d"
    path.write_bytes(_mutate(good["walk"].read_bytes(), *mutation))
    _accepts_or_refuses(read_motion, path)


@settings(
    max_examples=15,
    deadline=None,
    database=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(mutation=MUTATIONS, part=st.sampled_from(["onnx", "json"]))
def test_policy_loader_property(good, tmp_path, mutation, part):
    from vpa_drake.rl.export import load_policy

    for suffix in ("onnx", "json"):
        data = good["policy"].with_suffix(f".{suffix}").read_bytes()
        (tmp_path / f"p.{suffix}").write_bytes(_mutate(data, *mutation) if suffix == part else data)
    _accepts_or_refuses(load_policy, tmp_path / "p.onnx")


@PROPERTY
@given(mutation=MUTATIONS)
def test_image_reader_property(good, tmp_path, mutation):
    from vpa_drake.pose.video import open_source

    path = tmp_path / "m.png"
    path.write_bytes(_mutate(good["image"].read_bytes(), *mutation))
    _accepts_or_refuses(open_source, path)


YAML_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True),
    st.text(max_size=8),
    st.lists(st.integers(), max_size=3),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def _training_keys() -> list[tuple[str, ...]]:
    import dataclasses

    from vpa_drake.rl.config import TrainConfig

    def walk(cls, prefix):
        for f in dataclasses.fields(cls):
            hint = typing.get_type_hints(cls)[f.name]
            yield from walk(hint, (*prefix, f.name)) if dataclasses.is_dataclass(hint) else [(*prefix, f.name)]

    return list(walk(TrainConfig, ()))


@PROPERTY
@given(key=st.sampled_from(_training_keys()), value=YAML_VALUES)
def test_training_config_property(tmp_path, key, value):
    """Any value for any key: a TrainConfig whose field has the declared type, or an InputError naming the key."""
    from vpa_drake.rl.config import load_config

    data: dict = {}
    node = data
    for part in key[:-1]:
        node = node.setdefault(part, {})
    node[key[-1]] = value
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(data))
    try:
        config = load_config(path)
    except InputError as err:
        assert key[-1] in str(err) or "c.yaml" in str(err)
        return
    got = _owner(config, key)
    hint = typing.get_type_hints(type(got))[key[-1]]
    got = getattr(got, key[-1])
    expected = {float: float, int: int, bool: bool, str: str}.get(
        typing.get_origin(hint) or hint, typing.get_origin(hint)
    )
    assert isinstance(got, expected) and not (expected is int and isinstance(got, bool))
    if isinstance(got, float):
        assert np.isfinite(got)


def _owner(config, key):
    for part in key[:-1]:
        config = getattr(config, part)
    return config


@PROPERTY
@given(
    key=st.sampled_from(
        [
            "time_step",
            "friction",
            "duration_s",
            "drop_height_m",
            "recording_fps",
            "kp_scale",
            "random_seed",
            "hand_payload_kg",
            "record_meshcat",
            "push",
            "mujoco",
        ]
    ),
    value=YAML_VALUES,
)
def test_scenario_loader_property(tmp_path, key, value):
    """Any value for a scenario key: a Scenario with finite, bounded numbers, or an InputError."""
    from vpa_drake.sim.scenario import SCENARIO_BOUNDS, load_scenario

    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({key: value}))
    try:
        scenario = load_scenario(path)
    except InputError:
        return
    for name, (lo, hi, _) in SCENARIO_BOUNDS.items():
        part, _, field = name.rpartition(".")
        number = getattr(getattr(scenario, part) if part else scenario, field)
        assert np.isfinite(number) and lo <= number <= hi


@PROPERTY
@given(mutation=MUTATIONS)
def test_yaml_text_property(good, tmp_path, mutation):
    """Mutated training and scenario YAML: loaded or an InputError, never a YAML, Drake or Python error."""
    from vpa_drake.rl.config import load_config
    from vpa_drake.sim.scenario import load_scenario

    for name, load in (("training", load_config), ("scenario", load_scenario)):
        path = tmp_path / f"{name}.yaml"
        path.write_bytes(_mutate(good[name].read_bytes(), *mutation))
        _accepts_or_refuses(load, path)
