"""Multi-view reference: Qualisys calibration reading, robust triangulation, `vpa eval-pose --pose2sim`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from vpa_drake.cli import main as vpa
from vpa_drake.errors import InputError
from vpa_drake.pose.motion import JOINT_INDEX
from vpa_drake.pose.multiview import TriangulationConfig, read_qualisys, triangulate

CAMERA_XML = """<camera serial="{name}">
  <fov_video bottom="959" left="0" right="639" top="0"/>
  <transform r11="{r[0][0]}" r12="{r[0][1]}" r13="{r[0][2]}" r21="{r[1][0]}" r22="{r[1][1]}" r23="{r[1][2]}"
             r31="{r[2][0]}" r32="{r[2][1]}" r33="{r[2][2]}" x="{x}" y="{y}" z="1500"/>
  <intrinsic centerPointU="20480" centerPointV="30720" focalLengthU="51200" focalLengthV="51200"/>
</camera>"""


def _qualisys_file(path: Path, count: int = 3) -> None:
    """Cameras on a 3 m circle at 1.5 m height, looking at the origin; Qualisys convention (looking along -z)."""
    cameras = []
    for k in range(count):
        yaw = 2 * np.pi * k / count
        centre = np.array([3 * np.cos(yaw), 3 * np.sin(yaw), 1.5])
        forward = -centre / np.linalg.norm(centre)
        right = np.cross(forward, [0, 0, 1.0])
        right /= np.linalg.norm(right)
        down = np.cross(forward, right)
        m = np.stack([right, -down, -forward])  # OpenCV rows (right, down, forward) with y and z flipped
        cameras.append(CAMERA_XML.format(name=f"cam{k + 1:02d}", r=m.tolist(), x=1000 * centre[0], y=1000 * centre[1]))
    path.write_text(f"<calibration><cameras>{''.join(cameras)}</cameras></calibration>")


def test_calibration_convention_and_triangulation(tmp_path: Path) -> None:
    _qualisys_file(tmp_path / "calib.qca.txt")
    cameras = read_qualisys(tmp_path / "calib.qca.txt")
    assert list(cameras) == ["cam01", "cam02", "cam03"]
    cam = cameras["cam01"]
    assert cam.size == (640, 960) and cam.intrinsics[0, 0] == 800 and cam.intrinsics[1, 2] == 480
    np.testing.assert_allclose(cam.to_camera(np.zeros(3)), [0, 0, np.hypot(3, 1.5)], atol=1e-9)  # origin dead ahead
    assert cam.to_camera(np.array([0, 0, 2.5]))[1] < 0  # higher in the world is up (-y) in the image

    rng = np.random.default_rng(0)
    points = rng.uniform(-0.5, 0.5, (5, 4, 3)) + np.array([0, 0, 1.0])
    projections = np.stack([c.projection for c in cameras.values()])
    homogeneous = np.concatenate([points, np.ones((5, 4, 1))], -1)
    pixels = np.einsum("vij,tkj->vtki", projections, homogeneous)
    pixels = pixels[..., :2] / pixels[..., 2:]
    visibility = np.ones(pixels.shape[:-1])
    pixels[2, 0, 0] += 200.0  # a gross 2D error in one view: dropped, the other two still agree
    visibility[1, 1, 1] = 0.0  # an unseen joint: triangulated from the two other views
    found, valid = triangulate(projections, pixels, visibility)
    assert found.shape == points.shape and valid.all()
    np.testing.assert_allclose(found, points, atol=1e-6)
    visibility[:2, 2, 2] = 0.0  # one view left: not valid
    assert not triangulate(projections, pixels, visibility, TriangulationConfig())[1][2, 2]


def test_bad_calibration_is_a_clear_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.qca.txt"
    bad.write_text("<calibration><cameras><camera serial='c1'><transform r11='1'/></camera>")
    with pytest.raises(InputError, match="not a readable Qualisys"):
        read_qualisys(bad)
    bad.write_text("<calibration><cameras><camera serial='c1'><transform r11='1'/></camera></cameras></calibration>")
    with pytest.raises(InputError, match="missing <intrinsic>, <fov_video>"):
        read_qualisys(bad)


def test_shared_pose2sim_calibration_faces_the_force_plate(shared_data: Path) -> None:
    folder = shared_data / "video" / "pose2sim_single_person"
    cameras = read_qualisys(next((folder / "calibration").glob("*.qca.txt")))
    assert len(cameras) == 4
    for cam in cameras.values():
        assert cam.size == (1088, 1920)
        assert 2.0 < cam.to_camera(np.array([0.0, 0.0, 1.0]))[2] < 6.0  # the origin area is in front, metres away


def test_eval_pose_pose2sim(shared_data: Path, tmp_path: Path) -> None:
    out = tmp_path / "eval.json"
    folder = shared_data / "video" / "pose2sim_single_person"
    from vpa_drake.pose.evaluation import EvalConfig, evaluate_pose2sim

    report = evaluate_pose2sim(EvalConfig(h36m_dir=tmp_path, pose2sim_dir=folder, max_frames=4))
    assert report["views"] == ["cam01", "cam02", "cam03", "cam04"] and 1 <= report["scored_frames"] <= 4
    for method in report["methods"].values():
        assert 0 < method["pa_mpjpe_mm"] < 300 and 0 < method["mpjpe_mm"] < 600
    with pytest.raises(InputError, match="reference view 'cam09'"):
        evaluate_pose2sim(EvalConfig(h36m_dir=tmp_path, pose2sim_dir=folder, reference_view="cam09", max_frames=2))
    assert vpa(["eval-pose", "--h36m", str(tmp_path), "--videos", "", "--pose2sim", str(folder), "-o", str(out)]) == 2
    assert not out.exists()  # the H36M folder is bad: clear error, no partial report
    json.dumps(report)


def _pose2sim(shared_data: Path) -> tuple[list[Path], Path]:
    folder = shared_data / "video" / "pose2sim_single_person"
    return sorted((folder / "videos").glob("cam0*.mp4")), next((folder / "calibration").glob("*.qca.txt"))


def test_calibrated_views_triangulate_into_a_grounded_motion(shared_data: Path) -> None:
    from vpa_drake.pose.multiview import read_views

    videos, calibration = _pose2sim(shared_data)
    motion = read_views(videos, calibration, progress=False, max_frames=30)
    assert motion.num_frames == 30 and motion.fps == 60.0 and np.isfinite(motion.joints).all()
    lengths = motion.bone_lengths()
    assert (lengths.std(axis=0) / lengths.mean(axis=0)).max() < 0.2  # the video criterion; bones are not forced
    feet = [JOINT_INDEX[n] for n in ("left_foot", "left_toe_base", "right_foot", "right_toe_base")]
    assert np.mean(np.abs(motion.joints[:, feet, 2].min(axis=1)) < 0.05) > 0.8
    assert 0.6 < np.median(motion.joints[:, JOINT_INDEX["hips"], 2]) < 1.1  # a standing adult, in metres
    assert motion.confidence.mean() > 0.5 and "4 calibrated views" in motion.source


def _blank_video(path: Path, size: tuple[int, int], fps: float, frames: int = 3) -> Path:
    """A video of `frames` grey frames (no person) at `size` (width, height) and `fps`."""
    import cv2

    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, size)
    for _ in range(frames):
        writer.write(np.full((size[1], size[0], 3), 128, np.uint8))
    writer.release()
    return path


def test_calibrated_views_that_do_not_fit_are_clear_errors(shared_data: Path, tmp_path: Path) -> None:
    from vpa_drake.pose.multiview import read_views

    videos, calibration = _pose2sim(shared_data)
    with pytest.raises(InputError, match=r"cam09.mp4 not calibrated"):
        read_views([videos[0], _blank_video(tmp_path / "cam09.mp4", (1080, 1920), 60.0)], calibration, progress=False)
    with pytest.raises(InputError, match=r"cam02.mp4: 540x960 frames, but camera cam02 is calibrated for 1088x1920"):
        read_views(
            [videos[0], _blank_video(tmp_path / "cam02.mp4", (540, 960), 60.0)],
            calibration,
            progress=False,
            max_frames=3,
        )
    with pytest.raises(InputError, match=r"not at one frame rate \(cam01.mp4 60 fps, cam02.mp4 30 fps\)"):
        read_views(
            [videos[0], _blank_video(tmp_path / "cam02.mp4", (1080, 1920), 30.0)],
            calibration,
            progress=False,
            max_frames=3,
        )
    blank = [_blank_video(tmp_path / f"cam0{k}.mp4", (1080, 1920), 60.0) for k in (1, 2)]
    with pytest.raises(InputError, match=r"hips, .* never seen in 2 views at once \(of 3 frames\)"):
        read_views(blank, calibration, progress=False)


def test_pose_cli_with_calibration(shared_data: Path, tmp_path: Path) -> None:
    from vpa_drake.pose.motion import HumanMotion

    videos, calibration = _pose2sim(shared_data)
    out = tmp_path / "views.npz"
    assert vpa(["pose", *map(str, videos[:2]), "-o", str(out), "--no-progress"]) == 2  # no calibration
    assert vpa(["pose", str(videos[0]), "--calibration", str(calibration), "-o", str(out)]) == 2  # one view
    assert (
        vpa(["pose", *map(str, videos[:2]), "--calibration", str(calibration), "--method", "lifted", "-o", str(out)])
        == 2
    )
    assert not out.exists()
    assert vpa(["pose", *map(str, videos[:2]), "--calibration", str(calibration), "-o", str(out), "--no-progress"]) == 0
    motion = HumanMotion.load(out)
    assert motion.num_frames == 100 and "2 calibrated views" in motion.source


def test_views_are_made_to_agree_on_one_person_and_its_sides(tmp_path: Path) -> None:
    from vpa_drake.pose.landmarks import LandmarkTrack
    from vpa_drake.pose.motion import MIRROR_JOINTS
    from vpa_drake.pose.multiview import consistent_tracks, triangulate_tracks

    _qualisys_file(tmp_path / "calib.qca.txt", count=4)
    cameras = read_qualisys(tmp_path / "calib.qca.txt")
    rng = np.random.default_rng(3)
    person = rng.uniform(-0.3, 0.3, (6, 21, 3)) + np.array([0.0, 0.0, 1.0])  # 6 frames of 21 joints
    other = person + np.array([0.8, -0.5, 0.0])  # a second person beside the first
    tracks = {}
    for k, (name, cam) in enumerate(cameras.items()):
        seen = person.copy()
        if k == 3:
            seen[:3] = other[:3]  # cam04 follows the other person in frames 0-2 ...
        if k == 1:
            seen[4:] = seen[4:, list(MIRROR_JOINTS)]  # ... and cam02 has left and right swapped in frames 4-5
        homogeneous = np.einsum("ij,tkj->tki", cam.projection, np.concatenate([seen, np.ones((6, 21, 1))], -1))
        pixels = homogeneous[..., :2] / homogeneous[..., 2:]
        tracks[name] = LandmarkTrack(pixels, seen, np.ones((6, 21)), np.ones(6, bool), cam.size)
    fixed = consistent_tracks(cameras, tracks)
    assert fixed["cam01"].found.all() and fixed["cam02"].found.all() and fixed["cam03"].found.all()
    assert fixed["cam04"].found.tolist() == [False, False, False, True, True, True]
    np.testing.assert_array_equal(fixed["cam02"].world, person)  # swapped back
    points, valid = triangulate_tracks(cameras, fixed)
    assert valid.all()
    np.testing.assert_allclose(points, person, atol=1e-6)
    points, _ = triangulate_tracks(cameras, tracks)
    assert np.abs(points - person).max() > 0.05  # as detected, some joint mixes the two people or the two sides


def _toml_file(path: Path, cameras: dict) -> None:
    """The cameras in Pose2Sim's TOML layout (its `toml_write`: Rodrigues rotation, metres, sizes as floats)."""
    import cv2

    tables = []
    for name, cam in cameras.items():
        k, r, t = cam.intrinsics, cv2.Rodrigues(cam.rotation)[0].ravel(), cam.translation
        tables.append(
            f'[{name}]\nname = "{name}"\nsize = [ {float(cam.size[0])}, {float(cam.size[1])}]\n'
            f"matrix = [ [ {k[0, 0]}, 0.0, {k[0, 2]}], [ 0.0, {k[1, 1]}, {k[1, 2]}], [ 0.0, 0.0, 1.0]]\n"
            f"distortions = [ 0.0, 0.0, 0.0, 0.0]\nrotation = [ {r[0]}, {r[1]}, {r[2]}]\n"
            f"translation = [ {t[0]}, {t[1]}, {t[2]}]\nfisheye = false\n"
        )
    path.write_text("\n".join(tables) + "\n[metadata]\nadjusted = false\nerror = 0.0\n")


def test_toml_calibration_reads_as_the_same_cameras(tmp_path: Path) -> None:
    from vpa_drake.pose.multiview import read_calibration

    _qualisys_file(tmp_path / "calib.qca.txt")
    qualisys = read_qualisys(tmp_path / "calib.qca.txt")
    _toml_file(tmp_path / "Calib.toml", qualisys)
    toml = read_calibration(tmp_path / "Calib.toml")
    assert list(toml) == list(qualisys)
    for name, cam in qualisys.items():
        np.testing.assert_allclose(toml[name].projection, cam.projection, atol=1e-9)
        assert toml[name].size == cam.size
    text = (tmp_path / "Calib.toml").read_text()
    (tmp_path / "bad.toml").write_text(text.replace("rotation = ", "rotations = ", 1))
    with pytest.raises(InputError, match=r"bad.toml \[cam01\]: missing rotation"):
        read_calibration(tmp_path / "bad.toml")
    (tmp_path / "broken.toml").write_text(text[: len(text) // 3] + "[[[")
    with pytest.raises(InputError, match="not a readable TOML calibration"):
        read_calibration(tmp_path / "broken.toml")
    (tmp_path / "one.toml").write_text(text.split("\n[cam02]")[0])
    with pytest.raises(InputError, match="needs at least 2 cameras, found 1"):
        read_calibration(tmp_path / "one.toml")
