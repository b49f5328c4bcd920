"""Accuracy of video pose: MPJPE / PA-MPJPE on the Human3.6M frames, bone-length stability on videos.

Joint mapping H36M-17 -> HUMAN_JOINTS (`H36M_TO_HUMAN`): the 13 joints whose definitions agree in both
skeletons (pelvis, hips, knees, ankles, shoulders, elbows, wrists). H36M's spine, thorax, neck/nose and
head-top are left out: our skeleton places spine/thorax/neck/head elsewhere, so their offsets would
measure the definition, not the estimate. MPJPE is root-aligned (pelvis on pelvis, no rotation, the
H36M protocol-1 style, pelvis included); PA-MPJPE first aligns scale, rotation and translation
(Procrustes), per frame.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.pose.camera import PinholeCamera
from vpa_drake.pose.lifting import enforce_bone_lengths, lift_sequence, load_lifter
from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX

H36M_TO_HUMAN: dict[int, str] = {
    0: "hips",
    1: "right_up_leg",
    2: "right_leg",
    3: "right_foot",
    4: "left_up_leg",
    5: "left_leg",
    6: "left_foot",
    11: "left_arm",
    12: "left_forearm",
    13: "left_hand",
    14: "right_arm",
    15: "right_forearm",
    16: "right_hand",
}
METHOD_LABELS = {"mediapipe": "MediaPipe world landmarks", "lifted": "ours (lifter + bone lengths)"}


@dataclass(frozen=True)
class EvalConfig:
    """`vpa eval-pose` inputs."""

    h36m_dir: Path
    video_dir: Path | None = None
    lifter_path: Path | None = None
    fov_deg: float = 60.0
    methods: tuple[str, ...] = field(default=("mediapipe", "lifted"))


def procrustes_align(prediction: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The similarity transform of `prediction` (J, 3) that best fits `target` (J, 3), applied."""
    mu_p, mu_t = prediction.mean(0), target.mean(0)
    p, t = prediction - mu_p, target - mu_t
    u, s, vt = np.linalg.svd(p.T @ t)
    d = np.sign(np.linalg.det(u @ vt))
    s[-1] *= d
    u[:, -1] *= d
    rotation = u @ vt
    scale = s.sum() / (p**2).sum()
    return scale * p @ rotation + mu_t


def joint_errors(prediction: np.ndarray, target: np.ndarray, *, procrustes: bool) -> np.ndarray:
    """Per-frame, per-joint distances (N, J), root-aligned (joint 0 is the root) or Procrustes-aligned."""
    if procrustes:
        prediction = np.stack([procrustes_align(p, t) for p, t in zip(prediction, target)])
    else:
        prediction = prediction - prediction[:, :1] + target[:, :1]
    return np.linalg.norm(prediction - target, axis=-1)


def _camera(cameras: dict, image_name: str) -> PinholeCamera:
    subject = image_name.split("/")[0]
    camera_id = image_name.split("/")[1].split(".")[-1]
    cam = cameras[f"{subject}/{camera_id}"]
    return PinholeCamera(float(cam["f"][0][0]), float(cam["f"][1][0]), float(cam["c"][0][0]), float(cam["c"][1][0]))


def h36m_predictions(h36m_dir: Path, lifter_path: Path | None, methods: tuple[str, ...]) -> tuple[dict[str, np.ndarray], np.ndarray, list[str]]:
    """Hip-relative camera-frame predictions (N, 21, 3) per method, ground truth (N, 13, 3) in metres
    over `H36M_TO_HUMAN` joints, and the image names."""
    from vpa_drake.pose.video import VideoPoseConfig, landmark_track

    data_file = h36m_dir / "test_h36m_body3d.npz"
    if not data_file.is_file() or not (h36m_dir / "cameras.json").is_file():
        raise InputError(f"{h36m_dir}: needs test_h36m_body3d.npz and cameras.json")
    with np.load(data_file, allow_pickle=False) as data:
        names = [str(n) for n in data["imgname"]]
        truth = data["S"][:, list(H36M_TO_HUMAN), :3]
    cameras = json.loads((h36m_dir / "cameras.json").read_text())
    lifter = load_lifter(lifter_path) if "lifted" in methods else None
    predictions: dict[str, list[np.ndarray]] = {m: [] for m in methods}
    for name in names:
        _, track = landmark_track(h36m_dir / name, VideoPoseConfig(), progress=False)
        if not track.found[0]:
            raise InputError(f"{name}: MediaPipe found no person")
        if "mediapipe" in methods:
            predictions["mediapipe"].append(track.world[0] - track.world[0, JOINT_INDEX["hips"]])
        if lifter is not None:
            lifted = lift_sequence(lifter, track.pixels, _camera(cameras, name))
            predictions["lifted"].append(enforce_bone_lengths(lifted, np.ones(1))[0])
    return {m: np.stack(p) for m, p in predictions.items()}, truth, names


def evaluate_h36m(config: EvalConfig) -> dict:
    """MPJPE and PA-MPJPE (mm), overall and per joint, for each method on the H36M frames."""
    predictions, truth, names = h36m_predictions(config.h36m_dir, config.lifter_path, config.methods)
    ours = [JOINT_INDEX[n] for n in H36M_TO_HUMAN.values()]
    result: dict = {"frames": names, "joint_mapping": {str(k): v for k, v in H36M_TO_HUMAN.items()}, "methods": {}}
    for method, pred in predictions.items():
        root = joint_errors(pred[:, ours], truth, procrustes=False) * 1000
        pa = joint_errors(pred[:, ours], truth, procrustes=True) * 1000
        result["methods"][method] = {
            "label": METHOD_LABELS[method],
            "mpjpe_mm": round(float(root.mean()), 1),
            "pa_mpjpe_mm": round(float(pa.mean()), 1),
            "per_frame_pa_mpjpe_mm": [round(float(v), 1) for v in pa.mean(1)],
            "per_joint_mpjpe_mm": {n: round(float(v), 1) for n, v in zip(H36M_TO_HUMAN.values(), root.mean(0))},
            "per_joint_pa_mpjpe_mm": {n: round(float(v), 1) for n, v in zip(H36M_TO_HUMAN.values(), pa.mean(0))},
        }
    return result


def bone_stability(videos: list[Path], config: EvalConfig, max_frames: int | None = None) -> dict:
    """Coefficient of variation of every bone's length over each video (confident frames), per method."""
    from vpa_drake.pose.video import read_video

    result: dict = {}
    for video in videos:
        per_method = {}
        for method in config.methods:
            motion = read_video(video, fov_deg=config.fov_deg, method=method, progress=False, max_frames=max_frames, lifter_path=config.lifter_path)
            seen = motion.confidence.mean(axis=1) > 0.5
            lengths = motion.bone_lengths()[seen if seen.any() else slice(None)]
            cv = lengths.std(0) / np.maximum(lengths.mean(0), 1e-9)
            per_method[method] = {
                "frames": motion.num_frames,
                "mean_cv": round(float(cv.mean()), 4),
                "max_cv": round(float(cv.max()), 4),
                "per_bone_cv": {f"{p}-{c}": round(float(v), 4) for (p, c), v in zip(HUMAN_BONES, cv)},
            }
        result[video.name] = per_method
    return result


def evaluate(config: EvalConfig) -> dict:
    """The full `vpa eval-pose` report."""
    report = {"h36m": evaluate_h36m(config)}
    if config.video_dir is not None:
        videos = sorted(Path(config.video_dir).glob("*.mp4"))
        if not videos:
            raise InputError(f"{config.video_dir}: no .mp4 videos")
        report["bone_length_cv"] = bone_stability(videos, config)
    return report

