"""`vpa retarget`: HumanMotion npz in, RobotMotion npz out; bad files give a clear error and no output."""

import numpy as np
import pytest
import torch

from vpa_drake.cli import main
from vpa_drake.pose.motion import HUMAN_JOINTS, HumanMotion
from vpa_drake.retarget import RobotMotion
from vpa_drake.retarget.network import NetConfig, RetargetNet, save_checkpoint


def test_retarget_command_writes_a_robot_motion(walk, tmp_path):
    short = HumanMotion(walk.joints[:6], walk.fps, walk.confidence[:6], "cli walk")
    short.save(tmp_path / "h.npz")
    assert (
        main(
            [
                "retarget",
                str(tmp_path / "h.npz"),
                "-o",
                str(tmp_path / "r.npz"),
                "--method",
                "ik",
                "--report",
                str(tmp_path / "rep.json"),
            ]
        )
        == 0
    )
    motion = RobotMotion.load(tmp_path / "r.npz")
    assert motion.num_frames == 6 and motion.fps == 50.0
    assert (tmp_path / "rep.json").is_file()


def test_retarget_command_with_the_network_and_a_preview(walk, tmp_path):
    torch.manual_seed(0)
    save_checkpoint(tmp_path / "net.pt", RetargetNet(NetConfig(hidden=16, layers=2, latent_dim=8)))
    walk.save(tmp_path / "h.npz")
    assert (
        main(
            [
                "retarget",
                str(tmp_path / "h.npz"),
                "-o",
                str(tmp_path / "r.npz"),
                "--method",
                "net",
                "--weights",
                str(tmp_path / "net.pt"),
                "--preview",
                str(tmp_path / "p.html"),
            ]
        )
        == 0
    )
    assert RobotMotion.load(tmp_path / "r.npz").num_frames == walk.num_frames
    assert (tmp_path / "p.html").stat().st_size > 10_000


def _write(path, joints, names=HUMAN_JOINTS):
    np.savez(
        path,
        joints=joints.astype(np.float32),
        joint_names=np.array(names),
        fps=np.array(50.0),
        confidence=np.ones(joints.shape[:2], np.float32),
    )


@pytest.mark.parametrize(
    "joints, names, message",
    [
        (np.zeros((5, 20, 3)), HUMAN_JOINTS[:20], "joint_names must be the 21"),
        (np.full((5, 21, 3), np.nan), HUMAN_JOINTS, "NaN"),
        (np.zeros((0, 21, 3)), HUMAN_JOINTS, "no frames"),
    ],
)
def test_bad_human_motion_is_a_clear_error_and_writes_nothing(tmp_path, capsys, joints, names, message):
    _write(tmp_path / "bad.npz", joints, names)
    assert main(["retarget", str(tmp_path / "bad.npz"), "-o", str(tmp_path / "out.npz")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out.npz").exists()
