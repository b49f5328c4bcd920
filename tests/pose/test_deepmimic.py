"""DeepMimic reader: forward kinematics of the humanoid3d character, bad files, and pybullet's clips."""

import json

import numpy as np
import pytest

from tests.pose.test_bvh import assert_mocap_quality
from vpa_drake.errors import InputError
from vpa_drake.pose.deepmimic import FRAME_COLUMNS, HUMANOID3D, deepmimic_motions_dir
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.pose.readers import read_motion

IDENTITY = [1.0, 0.0, 0.0, 0.0]


def frame_row(knee: float = 0.0, root_y: float = 0.9, duration: float = 1 / 30) -> list[float]:
    """One humanoid3d frame: standing with identity rotations, both knees at `knee` rad."""
    row = [duration, 0.0, root_y, 0.0]
    for name, _, _, columns in HUMANOID3D:
        row += IDENTITY if columns == 4 else [knee if name.endswith("knee") else 0.0]
    return row


def write_motion(path, rows) -> None:
    path.write_text(json.dumps({"Loop": "none", "Frames": rows}))


def test_standing_kinematics_axes_and_ground(tmp_path):
    """Identity rotations stand upright: y up becomes z up, the character's +z side is its right."""
    path = tmp_path / "stand.txt"
    write_motion(path, [frame_row()] * 5)
    motion = read_motion(path)
    assert len(frame_row()) == FRAME_COLUMNS == 44
    assert motion.fps == pytest.approx(30.0)
    assert "skeleton=deepmimic" in motion.source and "mirrored" not in motion.source
    hips, head = motion.joint("hips")[0], motion.joint("head")[0]
    assert head[2] - hips[2] == pytest.approx(0.236151 + 0.223894 + 0.15)
    # left hip joint on the body's left (+y in the z-up world, x forward), toes ahead of the ankles
    assert motion.joint("left_up_leg")[0, 1] - motion.joint("right_up_leg")[0, 1] == pytest.approx(2 * 0.084887)
    assert motion.joint("left_toe_base")[0, 0] - motion.joint("left_foot")[0, 0] == pytest.approx(0.12)
    assert motion.joint("right_toe_base")[0, 2] == pytest.approx(0.0, abs=1e-6)  # the soles on the ground
    assert motion.joint("thorax")[0] == pytest.approx(0.5 * (motion.joint("spine")[0] + motion.joint("neck")[0]))


def test_knee_hinge_bends_the_shin_backwards(tmp_path):
    path = tmp_path / "kneel.txt"
    write_motion(path, [frame_row(knee=-np.pi / 2)] * 3)
    motion = read_motion(path)
    knee, ankle = motion.joint("left_leg")[0], motion.joint("left_foot")[0]
    assert ankle - knee == pytest.approx([-0.40987, 0.0, 0.0], abs=1e-6)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"Loop": "wrap", "Frames": [[0.03, 0.0, 0.9', "not a DeepMimic motion file"),
        ('{"Loop": "wrap"}', "non-empty 'Frames'"),
        (json.dumps({"Frames": [[0.1] * 20]}), "44 numbers; found lengths [20]"),
        (json.dumps({"Frames": [frame_row()[:-1] + [float("nan")]]}), "NaN or inf"),
        ("notes about a shoot\n", "not a DeepMimic motion file"),
    ],
)
def test_bad_files_name_the_problem(tmp_path, text, message):
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(InputError, match=message.replace("[", r"\[").replace("]", r"\]")) as err:
        read_motion(path)
    assert str(path) in str(err.value)


MOTIONS = deepmimic_motions_dir()
HUMANOID_CLIPS = (
    sorted(p.relative_to(MOTIONS).as_posix() for p in MOTIONS.rglob("*.txt") if "laikago" not in p.name)
    if MOTIONS
    else []
)


@pytest.mark.skipif(MOTIONS is None, reason="pybullet (pybullet_data's DeepMimic clips) is not installed")
def test_pybullet_ships_the_clips():
    assert len(HUMANOID_CLIPS) >= 20


@pytest.mark.parametrize("name", HUMANOID_CLIPS)
def test_pybullet_clip_converts(name):
    motion = read_motion(MOTIONS / name)
    lengths = motion.bone_lengths()
    assert lengths.std(axis=0).max() < 1e-6  # rigid links
    if any(k in name for k in ("walk", "turn", "punch", "3d_kick", "dance_a")):  # upright, feet on the floor
        assert_mocap_quality(motion, min_ground_fraction=0.9)
    else:  # floor work and acrobatics: never below the floor
        assert np.mean(motion.joints[..., 2].min(axis=1) > -0.05) > 0.95


def test_vpa_pose_converts_a_motion_and_refuses_a_bad_one(tmp_path):
    from vpa_drake.cli import main

    write_motion(tmp_path / "stand.txt", [frame_row()] * 4)
    (tmp_path / "bad.txt").write_text('{"Frames": [[0.1, 0.2]]}')
    assert main(["pose", str(tmp_path / "stand.txt"), "-o", str(tmp_path / "stand.npz"), "--no-progress"]) == 0
    assert HumanMotion.load(tmp_path / "stand.npz").num_frames == 4
    assert main(["pose", str(tmp_path / "bad.txt"), "-o", str(tmp_path / "bad.npz"), "--no-progress"]) == 2
    assert not (tmp_path / "bad.npz").exists()
