"""`RobotMotion`: a robot's reference motion (the G1's by default), the output of retargeting and the input of
tracking.

Saved as `.npz` with `qpos` (T, 7+J), `qvel` (T, 6+J), `keypoints` (T,14,3), `keypoint_names` (14,),
`joint_names` (J,), `fps` (), `source` (); the joint names say which robot it is (G1: J = 23, H1: J = 19).
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.fileio import save_npz_atomic
from vpa_drake.robots import G1, ROBOTS, RobotSpec
from vpa_drake.robots.spec import KEYPOINT_NAMES, QPOS_ROOT_QUAT
from vpa_drake.validation import (
    check_fps,
    check_frames,
    check_real_array,
    check_robot_plausible,
    check_scalar,
    check_text,
    load_npz,
)


@dataclass(frozen=True)
class RobotMotion:
    """A robot motion.

    Attributes:
        qpos: Shape (T, 7 + J): root xyz (m), root quaternion wxyz, the J joints (rad) in robot.joint_names order.
        qvel: Shape (T, 6 + J): root linear velocity (world), root angular velocity (body frame), joint velocities.
        keypoints: Shape (T, 14, 3): world positions of the 14 keypoints (robots.spec.KEYPOINT_NAMES) (m).
        fps: Frames per second.
        source: Where it came from.
        robot: Whose motion it is (default: the G1).
    """

    qpos: np.ndarray
    qvel: np.ndarray
    keypoints: np.ndarray
    fps: float
    source: str = ""
    robot: RobotSpec = G1

    def __post_init__(self) -> None:
        for name in ("qpos", "qvel", "keypoints"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=np.float64))
        object.__setattr__(self, "fps", float(self.fps))
        self._validate()

    @classmethod
    def from_qpos(cls, qpos: np.ndarray, fps: float, source: str = "", robot: RobotSpec = G1) -> RobotMotion:
        """Build from configurations alone: velocities by finite differences, keypoints by FK."""
        from vpa_drake.kinematics import keypoints_from_qpos, qvel_from_qpos

        qpos = np.asarray(qpos, dtype=np.float64)
        _check_qpos(qpos, source or "RobotMotion", robot)
        qpos = qpos.copy()
        quat = qpos[:, QPOS_ROOT_QUAT]
        qpos[:, QPOS_ROOT_QUAT] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
        return cls(qpos, qvel_from_qpos(qpos, fps, robot), keypoints_from_qpos(qpos, robot), fps, source, robot)

    @property
    def num_frames(self) -> int:
        """Number of frames T."""
        return int(self.qpos.shape[0])

    @property
    def duration_s(self) -> float:
        """Duration in seconds (T / fps)."""
        return self.num_frames / self.fps

    @property
    def joint_positions(self) -> np.ndarray:
        """Joint angles. Shape (T, J)."""
        return self.qpos[:, self.robot.qpos_joints]

    def _validate(self) -> None:
        what = self.source or "RobotMotion"
        _check_qpos(self.qpos, what, self.robot)
        t, joints = self.qpos.shape[0], self.robot.num_joints
        if self.qvel.shape != (t, 6 + joints):
            raise InputError(f"{what}: qvel must have shape ({t}, {6 + joints}), got {self.qvel.shape}")
        if self.keypoints.shape != (t, len(KEYPOINT_NAMES), 3):
            raise InputError(
                f"{what}: keypoints must have shape ({t}, {len(KEYPOINT_NAMES)}, 3), got {self.keypoints.shape}"
            )
        for name in ("qvel", "keypoints"):
            if not np.isfinite(getattr(self, name)).all():
                raise InputError(f"{what}: {name} holds NaN or inf")
        check_fps(self.fps, what)
        check_frames(t, self.fps, what)

    def save(self, path: str | os.PathLike) -> None:
        """Write the `.npz` atomically."""
        save_npz_atomic(
            path,
            qpos=self.qpos,
            qvel=self.qvel,
            keypoints=self.keypoints,
            keypoint_names=np.array(KEYPOINT_NAMES),
            joint_names=np.array(self.robot.joint_names),
            fps=np.array(self.fps),
            source=np.array(self.source),
        )

    @classmethod
    def load(cls, path: str | os.PathLike, robot: RobotSpec = G1) -> RobotMotion:
        """Read and validate a RobotMotion `.npz` (no pickles) of `robot`; its joint and keypoint names must be
        the robot's (a motion of another robot is refused, naming it)."""
        data = load_npz(path)
        missing = {"qpos", "qvel", "keypoints", "keypoint_names", "joint_names", "fps"} - set(data)
        if missing:
            raise InputError(f"{path}: not a RobotMotion file, missing arrays {sorted(missing)}")
        names = check_text(data["joint_names"], f"{path}: joint_names")
        if names != robot.joint_names:
            other = next((s.name for s in ROBOTS.values() if s.joint_names == names), None)
            raise InputError(
                f"{path}: a motion of the {other}, not the {robot.name}"
                if other
                else f"{path}: joint_names differ from the {robot.name}'s (another robot or order)"
            )
        if check_text(data["keypoint_names"], f"{path}: keypoint_names") != KEYPOINT_NAMES:
            raise InputError(f"{path}: keypoint_names differ from the 14 retargeting keypoints")
        arrays = {k: check_real_array(data[k], f"{path}: {k}") for k in ("qpos", "qvel", "keypoints")}
        motion = cls(**arrays, fps=check_scalar(data["fps"], f"{path}: fps"), source=str(path), robot=robot)
        check_robot_plausible(motion.qpos, str(path), robot)
        source = " ".join(check_text(data["source"], f"{path}: source")) if "source" in data else str(path)
        return dataclasses.replace(motion, source=source)


def _check_qpos(qpos: np.ndarray, what: str, robot: RobotSpec) -> None:
    """Raise InputError naming the problem if qpos is not (T>0, 7 + J) and finite with unit-ish quaternions."""
    if qpos.ndim != 2 or qpos.shape[1] != len(robot.qpos_names):
        raise InputError(
            f"{what}: qpos must have shape (T, {len(robot.qpos_names)}) for the {robot.name}, got {qpos.shape}"
        )
    if qpos.shape[0] == 0:
        raise InputError(f"{what}: the motion has no frames")
    if not np.isfinite(qpos).all():
        raise InputError(f"{what}: qpos holds NaN or inf")
    if (np.linalg.norm(qpos[:, QPOS_ROOT_QUAT], axis=1) < 0.5).any():
        raise InputError(f"{what}: root quaternions must be (near) unit length")


def smooth_in_time(values: np.ndarray, sigma_frames: float) -> np.ndarray:
    """Zero-phase Gaussian smoothing of (T, ...) along time (a convex combination per frame: limits still hold)."""
    from scipy.ndimage import gaussian_filter1d

    if sigma_frames <= 0 or len(values) < 3:
        return values
    return gaussian_filter1d(values, sigma_frames, axis=0, mode="nearest")
