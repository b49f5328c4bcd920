"""Good files of every kind the project reads, written by the tests, and the ways a careless or hostile user
breaks them (truncated, bit-flipped, empty, huge-header, NaN, wrong-type)."""

from __future__ import annotations

import io
import json
import random
import struct
import zlib
from pathlib import Path

import numpy as np

from vpa_drake import robot
from vpa_drake.paths import models_dir
from vpa_drake.pose.motion import HUMAN_JOINTS, JOINT_INDEX, HumanMotion
from vpa_drake.retarget.motion import RobotMotion

TRAINING_YAML = """\
seed: 3
max_iterations: 2
checkpoint_every_s: 60.0
env:
  num_envs: 2
  episode_length_s: 4.0
ppo:
  learning_rate: 0.0001
"""
SCENARIO_YAML = """\
time_step: 0.002
friction: 1.0
duration_s: 1.0
drop_height_m: 0.01
recording_fps: 30.0
record_meshcat: false
mujoco:
  time_step: 0.005
"""


def human_motion(seconds: float = 1.5) -> HumanMotion:
    """A generated person (pipe carry) lasting `seconds`."""
    from vpa_drake.actions import make_action

    human = make_action("pipe_carry", seed=1, real=False)
    return human.frames(0, int(round(seconds * human.fps)))


def robot_motion(seconds: float = 1.2) -> RobotMotion:
    """The committed pipe-carry reference, its first `seconds`."""
    full = RobotMotion.load(models_dir() / "motions/eight/pipe_carry.npz")
    n = int(round(seconds * full.fps)) + 1
    return RobotMotion(full.qpos[:n], full.qvel[:n], full.keypoints[:n], full.fps, "pipe carry, cut")


def save_named_arrays(path: Path, positions: np.ndarray, names=HUMAN_JOINTS, fps: float = 30.0) -> Path:
    """A named joint-position npz (the OMOMO-style layout `vpa pose` reads)."""
    np.savez(path, joint_positions=positions, joint_names=np.array(names), fps=np.array(fps))
    return path


def peer_reference(path: Path, motion: RobotMotion) -> Path:
    """A peer's 29-DoF G1 reference file holding `motion` (wrist joints zero)."""
    names = list(robot.JOINT_NAMES) + [f"extra_wrist_{i}_joint" for i in range(6)]
    joint_pos = np.concatenate([motion.qpos, np.zeros((motion.num_frames, 6))], axis=1)
    np.savez(path, joint_pos=joint_pos, joint_names=np.array(names), fps=np.array(motion.fps))
    return path


# Plug-in-Gait markers placed around the joint centres (m): joint, offset along (forward, left, up).
_MARKERS = {
    "LASI": ("left_up_leg", (0.07, 0.03, 0.08)),
    "RASI": ("right_up_leg", (0.07, -0.03, 0.08)),
    "LPSI": ("left_up_leg", (-0.10, -0.03, 0.10)),
    "RPSI": ("right_up_leg", (-0.10, 0.03, 0.10)),
    "LKNE": ("left_leg", (0.0, 0.057, 0.0)),
    "RKNE": ("right_leg", (0.0, -0.057, 0.0)),
    "LANK": ("left_foot", (0.0, 0.042, 0.0)),
    "RANK": ("right_foot", (0.0, -0.042, 0.0)),
    "LTOE": ("left_toe_base", (0.0, 0.0, 0.0)),
    "RTOE": ("right_toe_base", (0.0, 0.0, 0.0)),
    "LSHO": ("left_arm", (0.0, 0.0, 0.05)),
    "RSHO": ("right_arm", (0.0, 0.0, 0.05)),
    "C7": ("neck", (-0.06, 0.0, 0.0)),
    "CLAV": ("neck", (0.06, 0.0, -0.05)),
    "LFHD": ("head", (0.08, 0.05, 0.05)),
    "RFHD": ("head", (0.08, -0.05, 0.05)),
    "LBHD": ("head", (-0.08, 0.05, 0.05)),
    "RBHD": ("head", (-0.08, -0.05, 0.05)),
    "LELB": ("left_forearm", (0.0, 0.03, 0.0)),
    "RELB": ("right_forearm", (0.0, -0.03, 0.0)),
    "LWRA": ("left_hand", (0.0, 0.02, 0.0)),
    "LWRB": ("left_hand", (0.0, -0.02, 0.0)),
    "RWRA": ("right_hand", (0.0, -0.02, 0.0)),
    "RWRB": ("right_hand", (0.0, 0.02, 0.0)),
}


def write_c3d(path: Path, human: HumanMotion, rate: float = 60.0) -> Path:
    """A Plug-in-Gait C3D (mm, float samples) of `human`'s joint centres, written by ezc3d."""
    import ezc3d

    joints = human.resample(rate).joints.astype(np.float64)
    forward = np.array([1.0, 0.0, 0.0])  # the generated pipe carry walks along +x
    frame = np.stack([forward, np.cross([0.0, 0.0, 1.0], forward), [0.0, 0.0, 1.0]])  # rows: forward, left, up
    points = np.stack([joints[:, JOINT_INDEX[j]] + np.asarray(o) @ frame for j, o in _MARKERS.values()], axis=1)
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(_MARKERS)
    c3d["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    data = np.ones((4, len(_MARKERS), len(joints)))
    data[:3] = 1000.0 * points.transpose(2, 1, 0)
    c3d["data"]["points"] = data
    c3d.write(str(path))
    return path


def png_bytes(width: int, height: int, *, idat: bytes | None = None) -> bytes:
    """A PNG whose header declares width x height RGB pixels (its data need not hold them)."""

    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    if idat is None:
        idat = zlib.compress(b"".join(b"\x00" + b"\x80" * 3 * width for _ in range(height)))
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
        + chunk(b"IDAT", idat)
        + chunk(b"IEND", b"")
    )


def npz_with_header(path: Path, arrays: dict[str, np.ndarray], lie: dict[str, tuple]) -> Path:
    """An npz whose members named in `lie` declare that shape in their .npy header but hold the real data."""
    import zipfile

    with zipfile.ZipFile(path, "w") as archive:
        for name, array in arrays.items():
            buffer = io.BytesIO()
            np.save(buffer, array)
            data = buffer.getvalue()
            if name in lie:
                header = np.lib.format.header_data_from_array_1_0(array) | {"shape": lie[name]}
                out = io.BytesIO()
                np.lib.format.write_array_header_1_0(out, header)
                data = out.getvalue() + data[len(data) - array.nbytes :]
            archive.writestr(f"{name}.npy", data)
    return path


def truncated(data: bytes, fraction: float) -> bytes:
    """The first `fraction` of the bytes."""
    return data[: int(len(data) * fraction)]


def bit_flipped(data: bytes, seed: int, flips: int, start: int = 0) -> bytes:
    """`flips` random bits flipped at or after byte `start` (seeded)."""
    rng = random.Random(seed)
    out = bytearray(data)
    for _ in range(flips):
        i = rng.randrange(min(start, len(out) - 1), len(out))
        out[i] ^= 1 << rng.randrange(8)
    return bytes(out)


def policy_meta(path: Path) -> dict:
    """The metadata JSON beside a policy file."""
    return json.loads(Path(path).with_suffix(".json").read_text())
