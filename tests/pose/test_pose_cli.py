"""`vpa pose`: end to end through the CLI, with the preview; bad input exits 2 and writes nothing."""

import numpy as np

from vpa_drake.cli import main
from vpa_drake.pose.motion import HUMAN_JOINTS, HumanMotion

from .test_bvh import tiny_bvh_text, tiny_frames, write_tiny_bvh


def test_pose_bvh_with_preview(tmp_path, capsys):
    out, png = tmp_path / "out.npz", tmp_path / "preview.png"
    rc = main(
        ["pose", str(write_tiny_bvh(tmp_path / "tiny.bvh")), "-o", str(out), "--preview", str(png), "--no-progress"]
    )
    assert rc == 0
    motion = HumanMotion.load(out)
    assert motion.num_frames == 2 and motion.fps == 30.0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert "wrote" in capsys.readouterr().out


def test_pose_overrides(tmp_path, capsys):
    out = tmp_path / "out.npz"
    assert (
        main(
            [
                "pose",
                str(write_tiny_bvh(tmp_path / "tiny.bvh")),
                "-o",
                str(out),
                "--units",
                "cm",
                "--fps",
                "60",
                "--skeleton",
                "motive_native",
                "--no-progress",
            ]
        )
        == 0
    )
    motion = HumanMotion.load(out)
    assert motion.fps == 60.0 and 1.4 < np.ptp(motion.joints[0, :, 2]) < 2.0
    assert main(["pose", str(tmp_path / "tiny.bvh"), "-o", str(tmp_path / "mm.npz"), "--units", "mm"]) == 2
    assert "0.152 m from ankle to head" in capsys.readouterr().err  # mm: a 15 cm "person" is refused
    assert not (tmp_path / "mm.npz").exists()


def test_pose_shared_c3d(shared_data, tmp_path):
    out = tmp_path / "walk.npz"
    assert (
        main(
            [
                "pose",
                str(shared_data / "mocap" / "c3d" / "MAC_Walk1.c3d"),
                "-o",
                str(out),
                "--preview",
                str(tmp_path / "walk.png"),
                "--no-progress",
            ]
        )
        == 0
    )
    assert HumanMotion.load(out).num_frames == 151 and (tmp_path / "walk.png").exists()


def test_bad_inputs_exit_2_and_write_nothing(tmp_path, capsys):
    text = tiny_bvh_text(tiny_frames())
    cases = {
        "truncated.bvh": text[: len(text) - 40],
        "empty.bvh": "",
        "notes.txt": "hello",
    }
    for name, content in cases.items():
        (tmp_path / name).write_text(content)
    np.savez(tmp_path / "nan.npz", joint_positions=np.full((3, 21, 3), np.nan), joint_names=np.array(HUMAN_JOINTS))
    np.savez(tmp_path / "count.npz", joint_positions=np.zeros((3, 20, 3)), joint_names=np.array(HUMAN_JOINTS))
    for name in [*cases, "nan.npz", "count.npz", "missing.bvh"]:
        out, png = tmp_path / f"{name}.out.npz", tmp_path / f"{name}.png"
        assert main(["pose", str(tmp_path / name), "-o", str(out), "--preview", str(png), "--no-progress"]) == 2
        assert not out.exists() and not png.exists()
        assert "error" in capsys.readouterr().err
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary files left


def test_video_flags_rejected_for_mocap(tmp_path, capsys):
    out = tmp_path / "out.npz"
    assert main(["pose", str(write_tiny_bvh(tmp_path / "tiny.bvh")), "-o", str(out), "--fov-deg", "50"]) == 2
    assert "--fov-deg" in capsys.readouterr().err and not out.exists()
    assert main(["pose", str(write_tiny_bvh(tmp_path / "tiny.bvh")), "-o", str(out), "--lifter", "x.pt"]) == 2
    assert "--lifter" in capsys.readouterr().err and not out.exists()
