"""Calibrated views: cameras (Qualisys `.qca.txt` or Pose2Sim / Anipose `.toml`) and robust DLT triangulation of
2D keypoints, for a 3D reference to score a monocular estimate from one of the views (`vpa eval-pose --pose2sim`),
and for human motion from synchronized videos of those cameras (`read_views`, `vpa pose VIDEO... --calibration`).

Qualisys convention, as Pose2Sim converts Qualisys files: the `transform` rotation M (rows r1., r2.,
r3.) and the camera position t (mm) give world -> camera R = diag(1, -1, -1) M and translation -R t / 1000
(OpenCV camera: x right, y down, z forward); focal length and principal point are in sub-pixel units
(/64), the principal point relative to the video window's top-left corner. Lens distortion is ignored
(undistorting the MediaPipe keypoints of the shared Pose2Sim views changed the median reprojection
residual by under 0.1 px). A TOML calibration holds the OpenCV camera directly: intrinsics, and the world ->
camera rotation (Rodrigues vector) and translation (metres), as Pose2Sim writes them.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.pose.camera import PinholeCamera
from vpa_drake.pose.landmarks import LandmarkTrack, relabelled
from vpa_drake.pose.motion import HUMAN_JOINTS, JOINT_INDEX, MAX_PERSON_GAP_S, SIDE_GROUPS, HumanMotion, half_mirror

SUBPIXELS = 64.0
QUALISYS_TO_OPENCV = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class CalibratedCamera:
    """One calibrated view: intrinsics (3, 3) in pixels, world -> camera rotation (3, 3) and translation
    (3,) in metres, image size (width, height)."""

    name: str
    intrinsics: np.ndarray
    rotation: np.ndarray
    translation: np.ndarray
    size: tuple[int, int]

    @property
    def projection(self) -> np.ndarray:
        """The 3x4 projection matrix K [R | t]."""
        return self.intrinsics @ np.hstack([self.rotation, self.translation[:, None]])

    @property
    def pinhole(self) -> PinholeCamera:
        k = self.intrinsics
        return PinholeCamera(float(k[0, 0]), float(k[1, 1]), float(k[0, 2]), float(k[1, 2]))

    def to_camera(self, points: np.ndarray) -> np.ndarray:
        """World points (..., 3) in this camera's frame."""
        return points @ self.rotation.T + self.translation


def _number(element: ET.Element, key: str, where: str) -> float:
    value = element.get(key)
    if value is None:
        raise InputError(f"{where}: <{element.tag}> lacks the attribute {key!r}")
    try:
        return float(value)
    except ValueError:
        raise InputError(f"{where}: <{element.tag}> attribute {key}={value!r} is not a number") from None


def read_qualisys(path: str | os.PathLike) -> dict[str, CalibratedCamera]:
    """The cameras of a Qualisys XML calibration (`.qca.txt`), keyed by serial (e.g. "cam01")."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as err:
        raise InputError(f"{path}: not a readable Qualisys calibration ({err})") from None
    cameras = {}
    for tag in root.findall("cameras/camera"):
        name = tag.get("serial", f"camera{len(cameras) + 1}")
        where = f"{path} camera {name}"
        parts = {key: tag.find(key) for key in ("transform", "intrinsic", "fov_video")}
        missing = [key for key, element in parts.items() if element is None]
        if missing:
            raise InputError(f"{where}: missing <{'>, <'.join(missing)}>")
        tr, it, fov = parts["transform"], parts["intrinsic"], parts["fov_video"]
        m = np.array([[_number(tr, f"r{i}{j}", where) for j in (1, 2, 3)] for i in (1, 2, 3)])
        position = np.array([_number(tr, k, where) for k in "xyz"]) / 1000.0
        left, top = _number(fov, "left", where), _number(fov, "top", where)
        size = (int(_number(fov, "right", where) - left + 1), int(_number(fov, "bottom", where) - top + 1))
        fu, fv, cu, cv = (
            _number(it, key, where) / SUBPIXELS
            for key in ("focalLengthU", "focalLengthV", "centerPointU", "centerPointV")
        )
        k = np.array([
            [fu, 0.0, cu - left],
            [0.0, fv, cv - top],
            [0.0, 0.0, 1.0],
        ])  # fmt: skip
        rotation = QUALISYS_TO_OPENCV @ m
        if abs(np.linalg.det(rotation) - 1.0) > 1e-3:
            raise InputError(f"{where}: the transform's rotation matrix is not a rotation")
        cameras[name] = CalibratedCamera(name, k, rotation, -rotation @ position, size)
    if len(cameras) < 2:
        raise InputError(f"{path}: needs at least 2 cameras, found {len(cameras)}")
    return cameras


def _rodrigues(vector: np.ndarray) -> np.ndarray:
    """The rotation matrix of a rotation vector (axis times angle, radians), as OpenCV's Rodrigues."""
    angle = float(np.linalg.norm(vector))
    if angle < 1e-12:
        return np.eye(3)
    x, y, z = vector / angle
    skew = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + np.sin(angle) * skew + (1.0 - np.cos(angle)) * skew @ skew


def read_toml_calibration(path: str | os.PathLike) -> dict[str, CalibratedCamera]:
    """The cameras of a Pose2Sim / Anipose TOML calibration, keyed by `name`: per camera a table with `name`,
    `size` [width, height], `matrix` (3x3 intrinsics, pixels), `rotation` (Rodrigues vector) and `translation`
    (metres), world -> OpenCV camera; `distortions` are ignored, as for Qualisys files."""
    import tomllib

    path = Path(path)
    try:
        tables = tomllib.loads(path.read_text())
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
        raise InputError(f"{path}: not a readable TOML calibration ({err})") from None
    cameras = {}
    for key, table in tables.items():
        if not isinstance(table, dict) or "matrix" not in table:
            continue  # [metadata], [capture_volume], ...
        where = f"{path} [{key}]"
        missing = [k for k in ("size", "rotation", "translation") if k not in table]
        if missing:
            raise InputError(f"{where}: missing {', '.join(missing)}")
        try:
            k = np.array(table["matrix"], float)
            rotation = _rodrigues(np.array(table["rotation"], float))
            translation = np.array(table["translation"], float)
            size = tuple(int(v) for v in table["size"])
        except (TypeError, ValueError) as err:
            raise InputError(f"{where}: not numbers of the right shape ({err})") from None
        if k.shape != (3, 3) or translation.shape != (3,) or len(size) != 2 or not np.isfinite(k).all():
            raise InputError(f"{where}: matrix must be 3x3, translation 3 numbers and size [width, height]")
        name = str(table.get("name", key))
        cameras[name] = CalibratedCamera(name, k, rotation, translation, size)
    if len(cameras) < 2:
        raise InputError(f"{path}: needs at least 2 cameras, found {len(cameras)}")
    return cameras


def read_calibration(path: str | os.PathLike) -> dict[str, CalibratedCamera]:
    """The cameras of a calibration file: Pose2Sim / Anipose TOML (`.toml`) or Qualisys XML (`.qca.txt`, other)."""
    return read_toml_calibration(path) if Path(path).suffix.lower() == ".toml" else read_qualisys(path)


@dataclass(frozen=True)
class TriangulationConfig:
    """Which 2D observations count, and when a view is dropped as an outlier."""

    min_visibility: float = 0.3
    max_reprojection_px: float = 40.0
    min_views: int = 2


def _dlt(projections: np.ndarray, pixels: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Weighted DLT: projections (V, 3, 4), pixels (V, N, 2), weights (V, N) -> points (N, 3)."""
    rows_u = pixels[..., 0, None] * projections[:, None, 2] - projections[:, None, 0]
    rows_v = pixels[..., 1, None] * projections[:, None, 2] - projections[:, None, 1]
    system = np.concatenate([weights[..., None] * rows_u, weights[..., None] * rows_v]).transpose(1, 0, 2)
    homogeneous = np.linalg.svd(system)[2][:, -1]
    return homogeneous[:, :3] / homogeneous[:, 3:]


def reprojection_errors(projections: np.ndarray, points: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """Pixel distance (V, N) between each view's observation (V, N, 2) and the projected points (N, 3)."""
    projected = np.einsum("vij,nj->vni", projections, np.concatenate([points, np.ones((len(points), 1))], -1))
    return np.linalg.norm(projected[..., :2] / projected[..., 2:] - pixels, axis=-1)


def triangulate(
    projections: np.ndarray,
    pixels: np.ndarray,
    visibility: np.ndarray,
    config: TriangulationConfig = TriangulationConfig(),
) -> tuple[np.ndarray, np.ndarray]:
    """3D points (..., 3) from V views' pixels (V, ..., 2) and visibility (V, ...), and a validity mask.

    Views below `min_visibility` are left out; then, while a point's worst view reprojects further than
    `max_reprojection_px` and more than `min_views` views remain, the view whose removal leaves the
    smallest worst residual is dropped (a least-squares fit spreads one gross error over all views, so
    the worst view is not necessarily the wrong one). A point is valid when at least `min_views` views
    remain, all within the limit.
    """
    shape = pixels.shape[1:-1]
    flat_px = pixels.reshape(len(pixels), -1, 2)
    weights = np.where(visibility.reshape(len(pixels), -1) >= config.min_visibility, 1.0, 0.0)
    weights *= np.isfinite(flat_px).all(-1)
    flat_px = np.nan_to_num(flat_px)

    def worst(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        points = _dlt(projections, flat_px, w)
        return points, np.where(w > 0, reprojection_errors(projections, points, flat_px), 0.0).max(0)

    points, error = worst(weights)
    for _ in range(len(pixels) - config.min_views):
        bad = (error > config.max_reprojection_px) & ((weights > 0).sum(0) > config.min_views)
        if not bad.any():
            break
        trials = [worst(np.where(np.arange(len(pixels))[:, None] == v, 0.0, weights)) for v in range(len(pixels))]
        leave_out = np.stack([np.where(weights[v] > 0, e, np.inf) for v, (_, e) in enumerate(trials)])
        view = leave_out.argmin(0)
        columns = np.flatnonzero(bad)
        weights[view[columns], columns] = 0.0
        points[columns] = np.stack([p for p, _ in trials])[view[columns], columns]
        error[columns] = leave_out[view[columns], columns]
    valid = ((weights > 0).sum(0) >= config.min_views) & (error <= config.max_reprojection_px)
    return points.reshape(*shape, 3), valid.reshape(shape)


def triangulate_tracks(
    cameras: dict[str, CalibratedCamera],
    tracks: dict[str, LandmarkTrack],
    joints: list[int] | None = None,
    config: TriangulationConfig = TriangulationConfig(),
) -> tuple[np.ndarray, np.ndarray]:
    """The views' BlazePose tracks (keyed by camera) triangulated over their common frames, all 21 joints or
    `joints`: points (T, J, 3) and the validity mask (T, J) of `triangulate`."""
    frames = min(len(t.found) for t in tracks.values())
    joints = list(range(len(HUMAN_JOINTS))) if joints is None else joints
    projections = np.stack([cameras[name].projection for name in tracks])
    pixels = np.stack([t.pixels[:frames, joints] for t in tracks.values()])
    visibility = np.stack([t.visibility[:frames, joints] * t.found[:frames, None] for t in tracks.values()])
    return triangulate(projections, pixels, visibility, config)


def _pair_error(camera: CalibratedCamera, points: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """Per frame, the mean pixel distance between a left/right pair of points (T, 2, 3) projected by `camera`
    and pixels (T, 2, 2) (infinite where the view has no pixels)."""
    errors = reprojection_errors(
        camera.projection[None], points.reshape(-1, 3), np.nan_to_num(pixels, nan=1e9).reshape(1, -1, 2)
    )
    return errors.reshape(pixels.shape[:2]).mean(axis=1)


def consistent_tracks(
    cameras: dict[str, CalibratedCamera],
    tracks: dict[str, LandmarkTrack],
    config: TriangulationConfig = TriangulationConfig(),
) -> dict[str, LandmarkTrack]:
    """The tracks made to agree, frame by frame, with the person the views agree on: the shoulder and hip joints
    triangulated from all views (where they agree on all four). In each view the arms, then the legs, are kept
    if their pair of joints reprojects within `config.max_reprojection_px` (mean) and swapped left for right if
    only then they do (BlazePose mislabels one half of a person seen from behind); a view where a half fits
    neither way is left out for that frame (it follows someone else). So no joint is triangulated from two
    people or from a left and a right limb."""
    pairs = {part: [JOINT_INDEX[f"{side}_{part}"] for side in ("left", "right")] for part in SIDE_GROUPS}
    consensus, valid = triangulate_tracks(cameras, tracks, [j for pair in pairs.values() for j in pair], config)
    judged = valid.all(axis=1)  # elsewhere every view stays as it is
    frames, out = len(consensus), {}
    for name, track in tracks.items():
        order = np.broadcast_to(np.arange(len(HUMAN_JOINTS)), (frames, len(HUMAN_JOINTS))).copy()
        seen = track.found[:frames].copy()
        for k, (part, pair) in enumerate(pairs.items()):
            points, pixels = consensus[:, 2 * k : 2 * k + 2], track.pixels[:frames, pair]
            fits = ~judged | (_pair_error(cameras[name], points, pixels) <= config.max_reprojection_px)
            swap = ~fits & (_pair_error(cameras[name], points[:, ::-1], pixels) <= config.max_reprojection_px)
            order[swap] = order[swap][:, half_mirror(SIDE_GROUPS[part])]
            seen &= fits | swap
        out[name] = replace(relabelled(track, order), found=seen)
    return out


MAX_SIZE_MISMATCH = 0.05  # a video may differ from its camera's calibrated image size by this fraction (padding)


def view_tracks(
    cameras: dict[str, CalibratedCamera], videos: dict[str, Path], max_frames: int | None = None, progress: bool = True
) -> tuple[dict[str, LandmarkTrack], float]:
    """BlazePose tracks of synchronized videos keyed by their camera, and their frame rate; each video must have
    its camera's calibrated image size (within `MAX_SIZE_MISMATCH`) and all one frame rate (within 1 %)."""
    from vpa_drake.pose.video import VideoPoseConfig, landmark_track

    tracks, rates = {}, []
    for name, path in videos.items():
        source, tracks[name] = landmark_track(path, VideoPoseConfig(), max_frames, progress)
        size, calibrated = np.array(source.size), np.array(cameras[name].size)
        if np.any(np.abs(size - calibrated) > MAX_SIZE_MISMATCH * calibrated):
            raise InputError(
                f"{path}: {size[0]}x{size[1]} frames, but camera {name} is calibrated for "
                f"{calibrated[0]}x{calibrated[1]} (resized or cropped?)"
            )
        rates.append(source.fps)
    if max(rates) > 1.01 * min(rates):
        raise InputError(
            "the videos are not at one frame rate ("
            + ", ".join(f"{Path(p).name} {r:g} fps" for p, r in zip(videos.values(), rates, strict=False))
            + ")"
        )
    return tracks, float(np.mean(rates))


def read_views(
    videos: list[str | os.PathLike],
    calibration: str | os.PathLike,
    *,
    progress: bool = True,
    max_frames: int | None = None,
    triangulation: TriangulationConfig = TriangulationConfig(),
) -> HumanMotion:
    """Human motion from synchronized videos of calibrated cameras, one file per camera named after it in
    `calibration` (Qualisys serial or TOML name: cam01.mp4, ...; `read_calibration`): BlazePose 2D in every view
    (`view_tracks`), the views made to agree on one person and its sides (`consistent_tracks`), each joint
    triangulated (`triangulate`) where two views see it,
    its gaps up to `MAX_PERSON_GAP_S` interpolated (longer ones hold the nearest position), One-Euro smoothing,
    then placed as mocap is (`finish_motion`: the calibration's axes, up from the body, ground at z = 0).
    Confidence: the joint's mean BlazePose visibility over the views, 0 in the frames where it did not triangulate."""
    from vpa_drake.pose.filtering import fill_gaps, one_euro
    from vpa_drake.pose.readers import MocapOptions, finish_motion

    cameras = read_calibration(calibration)
    paths = [Path(v) for v in videos]
    unknown = [p.name for p in paths if p.stem not in cameras]
    if unknown or len(paths) < 2 or len({p.stem for p in paths}) < len(paths):
        raise InputError(
            f"{calibration}: needs two or more videos named after its cameras ({', '.join(cameras)}); "
            f"got {', '.join(p.name for p in paths)}" + (f" ({', '.join(unknown)} not calibrated)" if unknown else "")
        )
    tracks, fps = view_tracks(cameras, {p.stem: p for p in paths}, max_frames, progress)
    tracks = consistent_tracks(cameras, tracks, triangulation)
    points, valid = triangulate_tracks(cameras, tracks, config=triangulation)
    unseen = [HUMAN_JOINTS[j] for j in np.flatnonzero(~valid.any(axis=0))]
    if unseen:
        raise InputError(
            f"{', '.join(p.name for p in paths)}: {', '.join(unseen)} never seen in {triangulation.min_views} views "
            f"at once (of {len(points)} frames)"
        )
    max_gap = int(round(MAX_PERSON_GAP_S * fps))
    for j in range(len(HUMAN_JOINTS)):
        points[:, j], _ = fill_gaps(points[:, j], valid[:, j], max_gap)
    visibility = np.mean([t.visibility * t.found[:, None] for t in tracks.values()], axis=0)
    confidence = (visibility * valid).astype(np.float32)
    source = f"{len(paths)} calibrated views ({', '.join(p.name for p in paths)}; {calibration})"
    return finish_motion(
        one_euro(points, fps),
        fps=fps,
        source=source,
        options=MocapOptions(units="m"),
        confidence=confidence,
        right_handed=True,
    )
