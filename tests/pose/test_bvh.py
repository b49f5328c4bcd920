"""BVH reader: forward kinematics, units/axes, skeleton detection, truncated files, and the shared BVHs."""

from pathlib import Path

import numpy as np
import pytest

from vpa_drake.errors import InputError
from vpa_drake.pose.bvh import parse_bvh, read_bvh
from vpa_drake.pose.motion import HUMAN_JOINTS
from vpa_drake.pose.readers import MocapOptions, read_motion

# Motive-native names, cm, Y-up, facing +z (left = +x): (name, parent, offset).
TINY_JOINTS = (
    ("Hip", None, (0, 0, 0)),
    ("Ab", "Hip", (0, 10, 0)),
    ("Chest", "Ab", (0, 15, 0)),
    ("Neck", "Chest", (0, 20, 0)),
    ("Head", "Neck", (0, 10, 0)),
    ("LShoulder", "Chest", (4, 17, 0)),
    ("LUArm", "LShoulder", (14, 0, 0)),
    ("LFArm", "LUArm", (0, -28, 0)),
    ("LHand", "LFArm", (0, -25, 0)),
    ("RShoulder", "Chest", (-4, 17, 0)),
    ("RUArm", "RShoulder", (-14, 0, 0)),
    ("RFArm", "RUArm", (0, -28, 0)),
    ("RHand", "RFArm", (0, -25, 0)),
    ("LThigh", "Hip", (9, -5, 0)),
    ("LShin", "LThigh", (0, -45, 0)),
    ("LFoot", "LShin", (0, -42, 0)),
    ("LToe", "LFoot", (0, -6, 12)),
    ("RThigh", "Hip", (-9, -5, 0)),
    ("RShin", "RThigh", (0, -45, 0)),
    ("RFoot", "RShin", (0, -42, 0)),
    ("RToe", "RFoot", (0, -6, 12)),
)
ROOT_CHANNELS = "Xposition Yposition Zposition Yrotation Xrotation Zrotation"
JOINT_CHANNELS = "Zrotation Xrotation Yrotation"


def tiny_bvh_text(frames: np.ndarray) -> str:
    """A BVH of TINY_JOINTS; `frames` is (T, 6 + 3 * 20) channel values."""
    children: dict[str | None, list[int]] = {}
    for i, (_, parent, _) in enumerate(TINY_JOINTS):
        children.setdefault(parent, []).append(i)
    out = ["HIERARCHY"]

    def emit(i: int, depth: int) -> None:
        name, parent, offset = TINY_JOINTS[i]
        pad = "  " * depth
        out.append(f"{pad}{'ROOT' if parent is None else 'JOINT'} {name}")
        out.append(f"{pad}{{")
        out.append(f"{pad}  OFFSET {offset[0]} {offset[1]} {offset[2]}")
        chans = ROOT_CHANNELS if parent is None else JOINT_CHANNELS
        out.append(f"{pad}  CHANNELS {len(chans.split())} {chans}")
        for c in children.get(name, []):
            emit(c, depth + 1)
        if name not in children:
            out.extend([f"{pad}  End Site", f"{pad}  {{", f"{pad}    OFFSET 0 0 3", f"{pad}  }}"])
        out.append(f"{pad}}}")

    emit(0, 0)
    out += ["MOTION", f"Frames: {len(frames)}", "Frame Time: 0.0333333"]
    out += [" ".join(f"{v:.6f}" for v in row) for row in frames]
    return "\n".join(out) + "\n"


def tiny_frames() -> np.ndarray:
    """Frame 0: rest pose with the root 97 cm up; frame 1: root yawed 90 deg, left knee bent (Z then X)."""
    frames = np.zeros((2, 6 + 3 * (len(TINY_JOINTS) - 1)))
    frames[:, 1] = 97.0
    frames[1, 3] = 90.0  # root Yrotation (its first rotation channel)
    shin = 6 + 3 * ([n for n, _, _ in TINY_JOINTS].index("LShin") - 1)
    frames[1, shin : shin + 2] = (20.0, 30.0)  # LShin Zrotation, Xrotation
    return frames


def write_tiny_bvh(path: Path) -> Path:
    """Write the tiny BVH test file and return its path."""
    path.write_text(tiny_bvh_text(tiny_frames()))
    return path


def _rot(axis: int, deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def test_tiny_bvh_kinematics_units_and_axes(tmp_path):
    motion = read_motion(write_tiny_bvh(tmp_path / "tiny.bvh"))
    assert motion.fps == pytest.approx(30.0)
    assert "skeleton=motive_native" in motion.source and "units=cm" in motion.source and "up=y" in motion.source
    to_z_up = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    # Frame 0: the left hip joint is 9 cm to the left (+x in the file -> +x), 5 cm down.
    hip_offset = motion.joint("left_up_leg") - motion.joint("hips")
    np.testing.assert_allclose(hip_offset[0], [0.09, 0.0, -0.05], atol=1e-6)
    # Frame 1: root yaw 90 deg about the file's y (up) axis.
    yaw = _rot(1, 90.0)
    np.testing.assert_allclose(hip_offset[1], to_z_up @ yaw @ [0.09, -0.05, 0.0], atol=1e-6)
    # Knee -> ankle after the knee's own Z-then-X rotation (channel order Zrotation Xrotation).
    shin = motion.joint("left_foot") - motion.joint("left_leg")
    expected = to_z_up @ yaw @ _rot(2, 20.0) @ _rot(0, 30.0) @ [0.0, -0.42, 0.0]
    np.testing.assert_allclose(shin[1], expected, atol=1e-6)
    # Ground: the toes of the rest pose are at z = 0 (the lower of the 5th-percentile frames).
    assert motion.joints[0, :, 2].min() == pytest.approx(0.0, abs=1e-6)


def test_units_and_up_axis_overrides(tmp_path):
    path = write_tiny_bvh(tmp_path / "tiny.bvh")
    cm = read_motion(path)
    mm = read_bvh(path, MocapOptions(units="mm"))  # the reader converts; read_motion refuses the 15 cm person
    np.testing.assert_allclose(mm.bone_lengths(), cm.bone_lengths() / 10.0, rtol=1e-5)
    with pytest.raises(InputError, match="m from ankle to head"):
        read_motion(path, units="mm")
    lying = read_motion(path, up_axis="z")  # wrong on purpose: the body lies along -y
    assert np.ptp(lying.joints[0, :, 2]) < 0.2 < np.ptp(cm.joints[0, :, 2])
    with pytest.raises(InputError, match="unknown units"):
        read_motion(path, units="furlong")


def test_truncated_bvh_names_the_problem(tmp_path):
    text = tiny_bvh_text(tiny_frames())
    cut = tmp_path / "cut.bvh"
    cut.write_text(text[: text.rindex("\n", 0, len(text) - 1) + 30])  # last frame cut mid-line
    with pytest.raises(InputError, match=r"line \d+: frame 1: \d+ values, expected 66"):
        read_motion(cut)
    missing = tmp_path / "missing.bvh"
    missing.write_text(text.rsplit("\n", 2)[0] + "\n")  # last frame line dropped
    with pytest.raises(InputError, match="header says 2 frames but only 1 follow"):
        read_motion(missing)
    no_motion = tmp_path / "no_motion.bvh"
    no_motion.write_text(text[: text.index("MOTION")])
    with pytest.raises(InputError, match="before the MOTION section"):
        read_motion(no_motion)
    nan = tmp_path / "nan.bvh"
    nan.write_text(text.replace("97.000000", "nan", 1))
    with pytest.raises(InputError, match="NaN or inf"):
        read_motion(nan)


def test_unknown_skeleton_is_named(tmp_path):
    path = tmp_path / "odd.bvh"
    path.write_text(tiny_bvh_text(tiny_frames()).replace("LThigh", "Leg_L_Upper"))
    with pytest.raises(InputError, match="skeleton not recognised.*LThigh"):
        read_motion(path)


# TINY_JOINTS renamed to the Biovision layout with an abdomen joint and toes (assimp's Boxing_Toes.bvh).
BIOVISION_AB_NAMES = {
    "Hip": "Hips",
    "LShoulder": "LeftCollar",
    "LUArm": "LeftShoulder",
    "LFArm": "LeftElbow",
    "LHand": "LeftWrist",
    "RShoulder": "RightCollar",
    "RUArm": "RightShoulder",
    "RFArm": "RightElbow",
    "RHand": "RightWrist",
    "LThigh": "LeftHip",
    "LShin": "LeftKnee",
    "LFoot": "LeftAnkle",
    "LToe": "LeftToes",
    "RThigh": "RightHip",
    "RShin": "RightKnee",
    "RFoot": "RightAnkle",
    "RToe": "RightToes",
}


def test_biovision_layout_with_abdomen_and_toes(tmp_path):
    text = tiny_bvh_text(tiny_frames())
    for old, new in BIOVISION_AB_NAMES.items():
        text = text.replace(f"JOINT {old}\n", f"JOINT {new}\n").replace(f"ROOT {old}\n", f"ROOT {new}\n")
    path = tmp_path / "boxing_like.bvh"
    path.write_text(text)
    motion, native = read_motion(path), read_motion(write_tiny_bvh(tmp_path / "tiny.bvh"))
    assert "skeleton=biovision_ab" in motion.source
    same = [j for j in HUMAN_JOINTS if not j.endswith("_shoulder")]
    for joint in same:
        np.testing.assert_allclose(motion.joint(joint), native.joint(joint), atol=1e-6, err_msg=joint)
    # The collar starts on the spine here, so the shoulder girdle point is halfway from the thorax to the arm.
    halfway = 0.5 * (motion.joint("thorax") + motion.joint("left_arm"))
    np.testing.assert_allclose(motion.joint("left_shoulder"), halfway, atol=1e-6)


# file -> (skeleton, fps)
SHARED_BVH = {
    "131_01.bvh": ("cmu", 120.0),
    "131_02.bvh": ("cmu", 120.0),
    "neutral_01_000.bvh": ("cmu_motionbuilder", 120.0),
    "depressed_13_000.bvh": ("cmu_motionbuilder", 120.0),
    "old_13_000.bvh": ("cmu_motionbuilder", 120.0),
    "angry_13_000.bvh": ("cmu_motionbuilder", 120.0),
    "strutting_01_000.bvh": ("cmu_motionbuilder", 120.0),
    "walk_meredith.bvh": ("biped_simple", 120.0),
    "crouch_mocapbank.bvh": ("biovision", 30.0),
}


def assert_mocap_quality(motion, *, min_ground_fraction: float = 0.5) -> None:
    """Rigid bones (CV < 10 %, none degenerate), feet on the ground, upright body of human size."""
    lengths = motion.bone_lengths()
    mean = lengths.mean(axis=0)
    assert mean.min() > 0.02, f"degenerate bone: {mean.min():.3f} m"
    assert (lengths.std(axis=0) / mean).max() < 0.10
    lowest = motion.joints[:, [15, 16, 19, 20], 2].min(axis=1)
    assert np.mean(np.abs(lowest) < 0.05) >= min_ground_fraction
    assert np.mean(lowest > -0.05) > 0.95
    head_over_hips = np.median(motion.joint("head")[:, 2] - motion.joint("hips")[:, 2])
    assert 0.3 < head_over_hips < 0.9
    leg = np.median(np.linalg.norm(motion.joint("left_up_leg") - motion.joint("left_foot"), axis=1))
    assert 0.6 < leg < 1.1, f"leg length {leg:.2f} m"


@pytest.mark.parametrize("name", sorted(SHARED_BVH))
def test_shared_bvh_converts(shared_data, name):
    skeleton, fps = SHARED_BVH[name]
    motion = read_motion(shared_data / "mocap" / "bvh" / name)
    assert f"skeleton={skeleton}" in motion.source
    assert motion.fps == pytest.approx(fps)
    assert_mocap_quality(motion)


def test_crouch_hip_height(shared_data):
    """The README: the crouch clip's hips drop from 98 to 47 cm."""
    hips = read_motion(shared_data / "mocap" / "bvh" / "crouch_mocapbank.bvh").joint("hips")[:, 2]
    assert hips.max() == pytest.approx(0.98, abs=0.05) and hips.min() == pytest.approx(0.47, abs=0.05)


def test_parse_bvh_channel_count(shared_data):
    bvh = parse_bvh(shared_data / "mocap" / "bvh" / "131_01.bvh")
    assert bvh.values.shape == (994, 6 + 3 * 30)
