"""Accuracy of video pose: MPJPE / PA-MPJPE on the Human3.6M frames, bone-length stability on videos.

Joint mapping H36M-17 -> HUMAN_JOINTS (`H36M_TO_HUMAN`): the 13 joints whose definitions agree in both
skeletons (pelvis, hips, knees, ankles, shoulders, elbows, wrists). H36M's spine, thorax, neck/nose and
head-top are left out: our skeleton places spine/thorax/neck/head elsewhere, so their offsets would
measure the definition, not the estimate. MPJPE is root-aligned (pelvis on pelvis, no rotation, the
H36M protocol-1 style, pelvis included); PA-MPJPE first aligns scale, rotation and translation
(Procrustes), per frame.

Pose2Sim (`--pose2sim`): the 4 calibrated views are triangulated (MediaPipe 2D per view, made to agree on one
person and its left and right first, then robust DLT; `multiview.py`) into a 3D reference in the reference
view's camera frame, and the monocular estimate of that view is scored against it over the same 13 joints, on
the frames where all of them triangulate.
The reference inherits MediaPipe's joint definitions (its hips, ankles, ...), so part of the error is
definition, not estimate.

Limb depth order (both references): for the 8 limb bones among those joints (upper arms, forearms, thighs,
shanks), whether the estimate puts the bone's lower end nearer to or farther from the camera than its upper end,
as the reference does, counted where the reference's two ends differ in depth by more than `MIN_DEPTH_ORDER_M`.
It is the one thing 2D keypoints leave open (a limb seen foreshortened points towards or away from the camera),
and the wrists' error is mostly that (BENCHMARKS.md, "Pose from video").
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.pose.camera import PinholeCamera
from vpa_drake.pose.landmarks import LandmarkTrack, consistent_sides
from vpa_drake.pose.lifting import Lifter, load_lifter
from vpa_drake.pose.methods import METHOD_LABELS, hip_relative_joints, needs_lifter, procrustes_align
from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX, HumanMotion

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

# Limb bones between `H36M_TO_HUMAN` joints (not the hips' two), scored for depth order.
DEPTH_ORDER_BONES: tuple[tuple[str, str], ...] = tuple(
    (p, c) for p, c in HUMAN_BONES if p != "hips" and {p, c} <= set(H36M_TO_HUMAN.values())
)
MIN_DEPTH_ORDER_M = 0.06  # a bone counts where its ends' camera depths differ by more than this in the reference


@dataclass(frozen=True)
class EvalConfig:
    """`vpa eval-pose` inputs."""

    h36m_dir: Path
    video_dir: Path | None = None
    lifter_path: Path | None = None
    fov_deg: float = 60.0
    methods: tuple[str, ...] = field(default=("mediapipe", "lifted", "blend"))
    pose2sim_dir: Path | None = None  # calibration/*.qca.txt (or *.toml) and videos/<camera>.mp4
    reference_view: str = "cam01"
    max_frames: int | None = None  # per Pose2Sim view (None: all)


def joint_errors(prediction: np.ndarray, target: np.ndarray, *, procrustes: bool) -> np.ndarray:
    """Per-frame, per-joint distances (N, J), root-aligned (joint 0 is the root) or Procrustes-aligned."""
    if procrustes:
        prediction = np.stack([procrustes_align(p, t) for p, t in zip(prediction, target, strict=False)])
    else:
        prediction = prediction - prediction[:, :1] + target[:, :1]
    return np.linalg.norm(prediction - target, axis=-1)


def depth_order(prediction: np.ndarray, truth: np.ndarray) -> dict:
    """Limb depth order of camera-frame `prediction` and `truth` (N, 13, 3) over `H36M_TO_HUMAN` joints: the share
    of the bones (`DEPTH_ORDER_BONES`, |depth difference| > `MIN_DEPTH_ORDER_M` in `truth`) whose lower end the
    prediction puts on the same side (nearer / farther) of the upper end, overall and per bone (None: none counted)."""
    names = list(H36M_TO_HUMAN.values())
    agree, per_bone = [], {}
    for parent, child in DEPTH_ORDER_BONES:
        a, b = names.index(parent), names.index(child)
        true_dz, dz = truth[:, b, 2] - truth[:, a, 2], prediction[:, b, 2] - prediction[:, a, 2]
        counted = np.abs(true_dz) > MIN_DEPTH_ORDER_M
        same = np.sign(dz[counted]) == np.sign(true_dz[counted])
        agree.append(same)
        per_bone[f"{parent}->{child}"] = round(float(same.mean()), 3) if counted.any() else None
    agreed = np.concatenate(agree)
    return {
        "agreement": round(float(agreed.mean()), 3) if agreed.size else None,
        "bones": int(agreed.size),
        "per_bone": per_bone,
    }


def _camera(cameras: dict, image_name: str) -> PinholeCamera:
    subject = image_name.split("/")[0]
    camera_id = image_name.split("/")[1].split(".")[-1]
    cam = cameras[f"{subject}/{camera_id}"]
    return PinholeCamera(float(cam["f"][0][0]), float(cam["f"][1][0]), float(cam["c"][0][0]), float(cam["c"][1][0]))


def predict(
    track: LandmarkTrack, fps: float, camera: PinholeCamera, lifter: Lifter | None, methods: tuple[str, ...]
) -> dict[str, np.ndarray]:
    """Hip-relative camera-frame joints (T, 21, 3) of a gap-free landmark track at `fps`, per method."""
    return hip_relative_joints(methods, track.pixels, track.world, track.visibility, camera, lifter, fps)


def h36m_predictions(
    h36m_dir: Path, lifter_path: Path | None, methods: tuple[str, ...]
) -> tuple[dict[str, np.ndarray], np.ndarray, list[str]]:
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
    lifter = load_lifter(lifter_path) if needs_lifter(methods) else None
    predictions: dict[str, list[np.ndarray]] = {m: [] for m in methods}
    for name in names:
        source, track = landmark_track(h36m_dir / name, VideoPoseConfig(), progress=False)
        if not track.found[0]:
            raise InputError(f"{name}: MediaPipe found no person")
        for method, joints in predict(track, source.fps, _camera(cameras, name), lifter, methods).items():
            predictions[method].append(joints[0])
    return {m: np.stack(p) for m, p in predictions.items()}, truth, names


def score(predictions: dict[str, np.ndarray], truth: np.ndarray, *, keep_joints: bool = False) -> dict:
    """MPJPE and PA-MPJPE (mm) per method over the `H36M_TO_HUMAN` joints, overall, per frame and per joint, and
    the limb depth order (`depth_order`); predictions (N, 21, 3) and truth (N, 13, 3) in the camera frame;
    `keep_joints`: also each frame's Procrustes-aligned joints (m), for the figure."""
    ours = [JOINT_INDEX[n] for n in H36M_TO_HUMAN.values()]
    result = {}
    for method, pred in predictions.items():
        root = joint_errors(pred[:, ours], truth, procrustes=False) * 1000
        pa = joint_errors(pred[:, ours], truth, procrustes=True) * 1000
        result[method] = {
            "label": METHOD_LABELS[method],
            "mpjpe_mm": round(float(root.mean()), 1),
            "pa_mpjpe_mm": round(float(pa.mean()), 1),
            "per_frame_pa_mpjpe_mm": [round(float(v), 1) for v in pa.mean(1)],
            "per_joint_mpjpe_mm": {
                n: round(float(v), 1) for n, v in zip(H36M_TO_HUMAN.values(), root.mean(0), strict=False)
            },
            "per_joint_pa_mpjpe_mm": {
                n: round(float(v), 1) for n, v in zip(H36M_TO_HUMAN.values(), pa.mean(0), strict=False)
            },
            "limb_depth_order": depth_order(pred[:, ours], truth),
        }
        if keep_joints:
            aligned = np.stack([procrustes_align(p, t) for p, t in zip(pred[:, ours], truth, strict=False)])
            result[method]["pa_aligned_joints_m"] = np.round(aligned, 4).tolist()
    return result


def evaluate_h36m(config: EvalConfig) -> dict:
    """MPJPE and PA-MPJPE (mm), overall and per joint, for each method on the H36M frames."""
    predictions, truth, names = h36m_predictions(config.h36m_dir, config.lifter_path, config.methods)
    return {
        "frames": names,
        "joint_mapping": {str(k): v for k, v in H36M_TO_HUMAN.items()},
        "truth_joints_m": np.round(truth, 4).tolist(),
        "methods": score(predictions, truth, keep_joints=True),
    }


# Lines of the figure's stick figures between `H36M_TO_HUMAN` joints (limbs, hip line, torso sides, shoulder line).
FIGURE_LINES: tuple[tuple[str, str], ...] = tuple(
    (p, c) for p, c in HUMAN_BONES if p in H36M_TO_HUMAN.values() and c in H36M_TO_HUMAN.values()
) + (("left_up_leg", "left_arm"), ("right_up_leg", "right_arm"), ("left_arm", "right_arm"))


def write_h36m_figure(section: dict, path: str | Path) -> None:
    """A PNG with one 3D panel per H36M frame: the ground truth (black) and each method after Procrustes
    alignment (its PA-MPJPE in the legend), camera frame turned so that up is up."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vpa_drake.fileio import atomic_path

    names = list(H36M_TO_HUMAN.values())
    lines = [(names.index(a), names.index(b)) for a, b in FIGURE_LINES]
    up = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # camera (x right, y down, z ahead) -> z up
    colours = dict(zip(section["methods"], ("tab:orange", "tab:blue", "tab:green", "tab:purple"), strict=False))
    frames = section["frames"]
    fig = plt.figure(figsize=(3.6 * len(frames), 4.0))
    for k, frame in enumerate(frames):
        ax = fig.add_subplot(1, len(frames), k + 1, projection="3d")
        truth = np.asarray(section["truth_joints_m"][k]) @ up.T
        skeletons = [("ground truth", truth, "black")] + [
            (f"{m} {r['per_frame_pa_mpjpe_mm'][k]:.0f} mm", np.asarray(r["pa_aligned_joints_m"][k]) @ up.T, colours[m])
            for m, r in section["methods"].items()
        ]
        for label, joints, colour in skeletons:
            for i, (a, b) in enumerate(lines):
                ax.plot(
                    *joints[[a, b]].T,
                    color=colour,
                    linewidth=2.2 if colour == "black" else 1.4,
                    label=label if i == 0 else None,
                )
        centre, half = truth.mean(0), 0.5 * float(np.ptp(truth, axis=0).max()) + 0.1
        for axis, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=False):
            axis(c - half, c + half)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=10, azim=-60)
        ax.set_title(Path(frame).parent.name, fontsize=8)
        ax.tick_params(labelsize=5)
        ax.legend(fontsize=6, loc="upper left")
    fig.suptitle("Human3.6M: ground truth and each method after Procrustes alignment (PA-MPJPE per frame)", fontsize=9)
    fig.tight_layout()
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=90)
    plt.close(fig)


def evaluate_pose2sim(config: EvalConfig) -> dict:
    """The reference view's monocular estimates scored against the multi-view triangulation (mm)."""
    from vpa_drake.pose.multiview import consistent_tracks, read_calibration, triangulate_tracks, view_tracks

    folder = Path(config.pose2sim_dir)
    calibrations = sorted((folder / "calibration").glob("*.qca.txt")) + sorted((folder / "calibration").glob("*.toml"))
    if not calibrations:
        raise InputError(f"{folder}: no calibration/*.qca.txt or calibration/*.toml")
    cameras = read_calibration(calibrations[0])
    if config.reference_view not in cameras:
        raise InputError(
            f"{folder}: reference view {config.reference_view!r} not in the calibration ({', '.join(cameras)})"
        )
    videos = {name: folder / "videos" / f"{name}.mp4" for name in cameras}
    for name, video in videos.items():
        if not video.is_file():
            raise InputError(f"{video}: the video of calibrated camera {name} is missing")
    tracks, fps = view_tracks(cameras, videos, config.max_frames, progress=False)
    ours = [JOINT_INDEX[n] for n in H36M_TO_HUMAN.values()]
    points, valid = triangulate_tracks(cameras, consistent_tracks(cameras, tracks), ours)
    frames = len(points)
    reference = cameras[config.reference_view]
    seen = valid.all(axis=1) & tracks[config.reference_view].found[:frames]
    if not seen.any():
        raise InputError(f"{folder}: no frame where all {len(ours)} joints triangulate")
    track = consistent_sides(tracks[config.reference_view])  # as `vpa pose` reads the video
    lifter = load_lifter(config.lifter_path) if needs_lifter(config.methods) else None
    predictions = predict(_frames(track, frames), fps, reference.pinhole, lifter, config.methods)
    truth = reference.to_camera(points[seen])
    return {
        "reference_view": config.reference_view,
        "frames": int(frames),
        "scored_frames": int(seen.sum()),
        "views": list(tracks),
        "methods": score({m: p[seen] for m, p in predictions.items()}, truth),
    }


def _frames(track: LandmarkTrack, frames: int) -> LandmarkTrack:
    """The first `frames` frames of a landmark track, gaps filled (the lifter needs a gap-free track)."""
    from vpa_drake.pose.filtering import fill_gaps

    found = track.found[:frames]
    if not found.any():
        raise InputError("the reference view shows no person")
    pixels, _ = fill_gaps(track.pixels[:frames], found, frames)
    world, _ = fill_gaps(track.world[:frames], found, frames)
    return replace(
        track, pixels=pixels, world=world, visibility=track.visibility[:frames] * found[:, None], found=found
    )


def person_bone_cv(motion: HumanMotion) -> np.ndarray:
    """(20,) per bone, the coefficient of variation of its length within each stretch that shows a person
    (`person_spans`; confident frames), averaged over the stretches by their frames: one person's bones breathing,
    not the difference between two people a tracker went from one to the other (sports2d_walk_jump)."""
    cvs, counts = [], []
    for a, b in motion.person_spans() or [(0, motion.num_frames)]:
        part = motion.frames(a, b)
        seen = part.confidence.mean(axis=1) > 0.5
        lengths = part.bone_lengths()[seen if seen.any() else slice(None)]
        cvs.append(lengths.std(0) / np.maximum(lengths.mean(0), 1e-9))
        counts.append(len(lengths))
    return np.average(cvs, axis=0, weights=counts)


def bone_stability(videos: list[Path], config: EvalConfig, max_frames: int | None = None) -> dict:
    """Bone-length coefficient of variation over each video, per person (`person_bone_cv`), per method."""
    from vpa_drake.pose.video import read_video

    result: dict = {}
    for video in videos:
        per_method = {}
        for method in config.methods:
            motion = read_video(
                video,
                fov_deg=config.fov_deg,
                method=method,
                progress=False,
                max_frames=max_frames,
                lifter_path=config.lifter_path,
            )
            cv = person_bone_cv(motion)
            per_method[method] = {
                "frames": motion.num_frames,
                "mean_cv": round(float(cv.mean()), 4),
                "max_cv": round(float(cv.max()), 4),
                "per_bone_cv": {f"{p}-{c}": round(float(v), 4) for (p, c), v in zip(HUMAN_BONES, cv, strict=False)},
            }
        result[video.name] = per_method
    return result


def evaluate(config: EvalConfig) -> dict:
    """The full `vpa eval-pose` report."""
    report = {"h36m": evaluate_h36m(config)}
    if config.pose2sim_dir is not None:
        report["pose2sim"] = evaluate_pose2sim(config)
    if config.video_dir is not None:
        videos = sorted(Path(config.video_dir).glob("*.mp4"))
        if not videos:
            raise InputError(f"{config.video_dir}: no .mp4 videos")
        report["bone_length_cv"] = bone_stability(videos, config)
    return report
