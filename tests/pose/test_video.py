"""Video -> HumanMotion on the shared videos, bad input, gaps, previews; the filters and camera math."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from vpa_drake.cli import main as vpa
from vpa_drake.errors import InputError
from vpa_drake.pose.camera import FOOT_JOINTS, PinholeCamera, camera_to_world, solve_root_translation
from vpa_drake.pose.filtering import fill_gaps, one_euro
from vpa_drake.pose.landmarks import LandmarkTrack
from vpa_drake.pose.motion import HUMAN_JOINTS, JOINT_INDEX, HumanMotion, track_breaks
from vpa_drake.pose.video import (
    MAX_SUNKEN_FOOT_M,
    hide_sunken_frames,
    pose_from_track,
    read_video,
    write_overlay_preview,
)

FRAMES = 60  # CI time: the first two seconds of each video


def lowest_foot(motion: HumanMotion) -> np.ndarray:
    return motion.joints[:, [JOINT_INDEX[n] for n in FOOT_JOINTS], 2].min(axis=1)


@pytest.mark.parametrize("name", ["walk_side_whitebg.mp4", "sports2d_walk_jump.mp4"])
def test_shared_videos_convert_with_stable_bones_and_grounded_feet(shared_data: Path, name: str) -> None:
    motion = read_video(shared_data / "video" / name, progress=False, max_frames=FRAMES)
    assert motion.num_frames == FRAMES
    assert (motion.confidence.max(axis=1) > 0).mean() > 0.3  # the walker enters the first video late
    lengths = motion.bone_lengths()
    assert np.all(lengths.std(axis=0) / lengths.mean(axis=0) < 0.20)
    assert np.mean(np.abs(lowest_foot(motion)) < 0.05) > 0.7
    head_height = np.median(motion.joint("head")[:, 2])
    assert 1.2 < head_height < 2.1  # upright, z up


def test_mediapipe_baseline_runs(shared_data: Path) -> None:
    motion = read_video(
        shared_data / "video" / "walk_side_whitebg.mp4", method="mediapipe", progress=False, max_frames=FRAMES
    )
    assert motion.num_frames == FRAMES and "mediapipe" in motion.source
    assert np.median(motion.joint("head")[:, 2]) > 1.0


def _frames(video: Path, count: int, start: int = 80) -> list[np.ndarray]:
    """`count` frames from `start` on (the man is in view from about frame 20)."""
    capture = cv2.VideoCapture(str(video))
    capture.set(cv2.CAP_PROP_POS_FRAMES, start)
    frames = [capture.read()[1] for _ in range(count)]
    capture.release()
    return frames


def test_image_folder_with_a_gap_flags_the_missing_frames(shared_data: Path, tmp_path: Path) -> None:
    frames = _frames(shared_data / "video" / "walk_side_whitebg.mp4", 8)
    for i, frame in enumerate(frames):
        cv2.imwrite(str(tmp_path / f"{i:03d}.png"), np.full_like(frame, 255) if i in (3, 4) else frame)
    motion = read_video(tmp_path, progress=False)
    assert motion.num_frames == 8 and motion.fps == 30.0
    assert np.all(motion.confidence[[3, 4]] == 0) and np.all(motion.confidence[[0, 7]].mean(axis=1) > 0.5)
    assert np.isfinite(motion.joints).all()


def test_single_image_and_png_preview(shared_data: Path, tmp_path: Path) -> None:
    image = tmp_path / "frame.png"
    cv2.imwrite(str(image), _frames(shared_data / "video" / "walk_side_whitebg.mp4", 1)[0])
    motion = read_video(image, progress=False)
    assert motion.num_frames == 1
    assert abs(lowest_foot(motion)[0]) < 1e-5
    preview = tmp_path / "sheet.png"
    write_overlay_preview(image, motion, preview)
    sheet = cv2.imread(str(preview))
    assert sheet is not None and sheet.shape[0] >= 360


def test_pose_takes_another_lifter(shared_data: Path, tmp_path: Path, capsys) -> None:
    """`vpa pose --lifter` (e.g. a fine-tuned one): the committed file given explicitly is the default; a missing
    file is a one-line error with nothing written; mocap refuses the flag."""
    from vpa_drake.paths import models_dir

    image = tmp_path / "frame.png"
    cv2.imwrite(str(image), _frames(shared_data / "video" / "walk_side_whitebg.mp4", 1)[0])
    args = ["pose", str(image), "--method", "lifted", "--no-progress", "-o"]
    assert vpa(args + [str(tmp_path / "default.npz")]) == 0
    assert vpa(args + [str(tmp_path / "given.npz"), "--lifter", str(models_dir() / "pose" / "lifter.pt")]) == 0
    np.testing.assert_array_equal(
        HumanMotion.load(tmp_path / "default.npz").joints, HumanMotion.load(tmp_path / "given.npz").joints
    )
    assert vpa(args + [str(tmp_path / "bad.npz"), "--lifter", str(tmp_path / "none.pt")]) == 2
    assert "none.pt: lifter weights not found" in capsys.readouterr().err and not (tmp_path / "bad.npz").exists()


def test_image_without_a_person_is_an_error_and_writes_nothing(tmp_path: Path) -> None:
    ramp = np.linspace(0, 255, 640, dtype=np.uint8)
    image = tmp_path / "empty_room.png"
    cv2.imwrite(str(image), np.stack([np.tile(ramp, (480, 1))] * 3, axis=-1))
    with pytest.raises(InputError, match="no person"):
        read_video(image, progress=False)
    out = tmp_path / "out.npz"
    assert vpa(["pose", str(image), "-o", str(out), "--no-progress"]) == 2
    assert not out.exists() and not list(tmp_path.glob(".out*"))


@pytest.mark.parametrize("content", [b"", b"\x00\x01garbage" * 500])
def test_corrupt_or_empty_video_is_an_error(tmp_path: Path, content: bytes) -> None:
    video = tmp_path / "broken.mp4"
    video.write_bytes(content)
    with pytest.raises(InputError, match="cannot read any frame"):
        read_video(video, progress=False)


def test_bad_options_are_errors(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="method"):
        read_video(tmp_path, method="magic")
    with pytest.raises(InputError, match="fov"):
        read_video(tmp_path, fov_deg=0.0)


def test_root_translation_recovers_a_known_offset() -> None:
    rng = np.random.default_rng(0)
    relative = rng.normal(0, 0.3, (4, 14, 3))
    truth = np.array([[0.5, 0.2, 4.0], [-1.0, 0.1, 6.0], [0.0, 0.0, 3.0], [2.0, -0.3, 9.0]])
    camera = PinholeCamera.from_fov(1280, 720, 60.0)
    pixels = camera.project(relative + truth[:, None])
    found = solve_root_translation(relative, pixels, np.ones((4, 14)), camera)
    np.testing.assert_allclose(found, truth, atol=1e-6)


def test_ground_frame_from_a_walk_on_a_tilted_camera() -> None:
    steps = np.linspace(-2, 2, 50)
    joints = np.zeros((50, 21, 3))
    joints[:, :, 0] = steps[:, None]  # walking along the camera's x, on a floor 1.5 m below it
    joints[:, :, 1] = 1.5
    joints[:, JOINT_INDEX["head"], 1] = 0.0
    joints[:, :, 2] = 5.0 + 0.8 * np.abs(steps)[:, None]  # a V across the floor: two ground directions
    tilt = np.radians(10)
    rotation = np.array([[1, 0, 0], [0, np.cos(tilt), -np.sin(tilt)], [0, np.sin(tilt), np.cos(tilt)]])
    world, _ = camera_to_world(joints @ rotation.T)
    feet = world[:, [JOINT_INDEX[n] for n in FOOT_JOINTS], 2]
    np.testing.assert_allclose(feet, 0.0, atol=1e-6)
    assert world[0, JOINT_INDEX["head"], 2] == pytest.approx(1.5)


# A person standing, facing the camera: camera frame (x right, y down, z forward), metres, hips at the origin, the
# toes 0.93 m below them.
STANDING = {
    "hips": (0.0, 0.0, 0.0), "spine": (0.0, -0.2, 0.0), "thorax": (0.0, -0.4, 0.0), "neck": (0.0, -0.55, 0.0),
    "head": (0.0, -0.7, 0.0), "left_up_leg": (0.1, 0.0, 0.0), "left_leg": (0.1, 0.45, -0.03),
    "left_foot": (0.1, 0.86, 0.0), "left_toe_base": (0.1, 0.93, -0.12), "left_shoulder": (0.1, -0.48, 0.0),
    "left_arm": (0.2, -0.48, 0.0), "left_forearm": (0.24, -0.2, 0.0), "left_hand": (0.26, 0.05, -0.05),
}  # fmt: skip
STANDING |= {n.replace("left_", "right_"): (-x, y, z) for n, (x, y, z) in STANDING.items() if n.startswith("left_")}


def test_a_track_that_comes_back_on_another_person_gives_each_their_own_ground() -> None:
    """The sports2d failure, synthetic: the tracker follows a person on a box 1 m high, loses them for a frame and
    comes back on someone walking on the grass, 1 m nearer the camera. One ground for both put the second person
    1 m under it (and `hide_sunken_frames` then dropped them); a person who cannot have moved there is a new
    stretch on its own ground, and the two are never one span. A short gap the first person walks through at
    walking speed stays one stretch."""
    fps, count, lost = 30.0, 100, 60
    pose = np.array([STANDING[n] for n in HUMAN_JOINTS])
    frames = np.arange(count)
    hips = np.where(  # on the box: depth 6 m, grass 1.5 m below the camera, box top 0.5 m; on the grass: depth 5 m
        (frames < lost)[:, None],
        np.stack([-1.0 + frames / 60.0, np.full(count, 0.5 - 0.93), np.full(count, 6.0)], -1),
        np.stack([1.5 - (frames - lost) / 25.0, np.full(count, 1.5 - 0.93), np.full(count, 5.0)], -1),
    )
    joints = pose[None] + hips[:, None]
    camera = PinholeCamera.from_fov(1280, 720, 60.0)
    found = np.ones(count, bool)
    found[[lost, *range(30, 35)]] = False  # the gap that loses the first person, and one that does not
    track = LandmarkTrack(
        np.where(found[:, None, None], camera.project(joints), np.nan),
        np.where(found[:, None, None], joints - hips[:, None], np.nan),  # the exact 3D: "mediapipe" is exact
        found[:, None] * np.ones((count, len(HUMAN_JOINTS))),
        found,
        (1280, 720),
    )
    assert track_breaks(hips, found, fps).tolist() == [lost + 1]
    motion = pose_from_track(track, fps, camera, "mediapipe", None)
    seen = motion.confidence.max(axis=1) > 0
    assert seen.tolist() == found.tolist()  # nothing hidden as sunken
    feet = lowest_foot(motion)
    np.testing.assert_allclose(feet[seen], 0.0, atol=0.02)  # both people on their own ground
    np.testing.assert_allclose(motion.joint("head")[seen, 2], 0.93 + 0.7, atol=0.02)  # upright, level
    assert motion.person_spans() == [(0, lost), (lost + 1, count)]
    assert np.median(motion.joint("hips")[lost + 1 :, 0]) > 1.0  # the second person stays where they were seen


def test_gap_filling_and_one_euro() -> None:
    values = np.arange(10, dtype=float)[:, None]
    valid = np.ones(10, bool)
    valid[[2, 3]] = False
    valid[6:] = False
    valid[9] = True
    filled, interpolated = fill_gaps(values * 0 + np.where(valid, values[:, 0], -1)[:, None], valid, max_gap=2)
    assert filled[2, 0] == pytest.approx(2.0) and filled[3, 0] == pytest.approx(3.0)
    assert interpolated.tolist() == [False, False, True, True, False, False, False, False, False, False]
    assert filled[6, 0] == 5 and filled[8, 0] == 9  # a 3-frame gap holds the nearest frame
    rng = np.random.default_rng(0)
    noisy = 1.0 + rng.normal(0, 0.05, (300, 3))
    assert one_euro(noisy, 30.0).std(axis=0).max() < 0.5 * noisy.std(axis=0).min()


def _walking_track(frames: int = 16) -> LandmarkTrack:
    """A person moving smoothly across the image: arms and legs apart on their sides, world depth per joint."""
    rng = np.random.default_rng(4)
    base = rng.uniform(-60, 60, (21, 2))
    for side, sign in (("left", 1.0), ("right", -1.0)):  # sides well apart in the image
        for joint in JOINT_INDEX:
            if joint.startswith(side):
                base[JOINT_INDEX[joint], 0] += sign * 80.0
    pixels = base[None] + np.linspace(0, 30, frames)[:, None, None] * np.array([1.0, 0.2]) + np.array([320.0, 240.0])
    world = np.concatenate([pixels / 400.0, rng.uniform(-0.2, 0.2, (1, 21, 1)).repeat(frames, 0)], -1)
    return LandmarkTrack(pixels, world, np.ones((frames, 21)), np.ones(frames, bool), (640, 480))


def test_left_right_mislabels_of_one_half_are_undone() -> None:
    from dataclasses import replace

    from vpa_drake.pose.landmarks import consistent_sides
    from vpa_drake.pose.motion import SIDE_GROUPS, half_mirror

    track = _walking_track()
    same = consistent_sides(track)
    np.testing.assert_array_equal(same.pixels, track.pixels)  # nothing mislabelled: nothing changes
    np.testing.assert_array_equal(same.world, track.world)
    legs = half_mirror(SIDE_GROUPS["up_leg"])
    bad = [5, 6, 7, 11]  # the legs' labels swapped in a stretch and in one frame; a gap at frame 9
    found = np.ones(16, bool)
    found[9] = False
    mislabelled = replace(track, pixels=track.pixels.copy(), world=track.world.copy(), found=found)
    mislabelled.pixels[bad] = track.pixels[bad][:, legs]
    mislabelled.world[bad] = track.world[bad][:, legs]
    fixed = consistent_sides(mislabelled)
    np.testing.assert_allclose(fixed.pixels[found], track.pixels[found])
    leg_joints = [JOINT_INDEX[f"{s}_{p}"] for s in ("left", "right") for p in SIDE_GROUPS["up_leg"]]
    np.testing.assert_allclose(fixed.world[bad][:, leg_joints, :2], track.world[bad][:, leg_joints, :2])
    np.testing.assert_allclose(
        fixed.world[bad][:, leg_joints, 2], -track.world[bad][:, leg_joints, 2]
    )  # depth mirrored
    np.testing.assert_allclose(fixed.world[:5], track.world[:5])
    whole = replace(track, pixels=track.pixels[:, legs])  # mislabelled from the first frame on: one view cannot tell
    np.testing.assert_array_equal(consistent_sides(whole).pixels, whole.pixels)


def test_frames_an_estimate_sinks_under_the_ground_are_not_a_person() -> None:
    rng = np.random.default_rng(0)
    joints = rng.uniform(0.0, 1.5, size=(90, len(HUMAN_JOINTS), 3))
    joints[40:60, :, 2] -= 2.0  # an estimate gone wrong: the whole body 2 m under the floor
    confidence = np.ones((90, len(HUMAN_JOINTS)))
    kept, seen = hide_sunken_frames(joints, confidence)
    assert (seen[40:60] == 0).all() and (seen[:40] == 1).all() and (seen[60:] == 1).all()
    assert kept[:, :, 2].min() >= -MAX_SUNKEN_FOOT_M and np.array_equal(kept[40], joints[60])
    assert HumanMotion(kept, 30.0, seen, "t").person_spans() == [(0, 40), (60, 90)]
    with pytest.raises(InputError, match="under the ground in every frame"):
        hide_sunken_frames(joints - 3.0, confidence)
