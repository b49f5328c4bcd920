"""`RobotMotion`: a G1 reference motion, the output of retargeting and the input of tracking.

Saved as `.npz` with `qpos` (T,30), `qvel` (T,29), `keypoints` (T,14,3), `keypoint_names` (14,),
`joint_names` (23,), `fps` (), `source` ().
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass

import numpy as np

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.fileio import save_npz_atomic
from vpa_drake.validation import (
    check_fps, check_frames, check_real_array, check_robot_plausible, check_scalar, check_text, load_npz,
)


@dataclass(frozen=True)
class RobotMotion:
    """A G1 motion.

    Attributes:
        qpos: Shape (T, 30): root xyz (m), root quaternion wxyz, 23 joints (rad) in robot.JOINT_NAMES order.
        qvel: Shape (T, 29): root linear velocity (world), root angular velocity (body frame), joint velocities.
        keypoints: Shape (T, 14, 3): world positions of robot.KEYPOINT_NAMES (m).
        fps: Frames per second.
        source: Where it came from.
    """

    qpos: np.ndarray
    qvel: np.ndarray
    keypoints: np.ndarray
    fps: float
    source: str = ""

    def __post_init__(self) -> None:
        for name in ("qpos", "qvel", "keypoints"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=np.float64))
        object.__setattr__(self, "fps", float(self.fps))
        self._validate()

    @classmethod
    def from_qpos(cls, qpos: np.ndarray, fps: float, source: str = "") -> "RobotMotion":
        """Build from configurations alone: velocities by finite differences, keypoints by FK."""
        from vpa_drake.kinematics import keypoints_from_qpos, qvel_from_qpos

        qpos = np.asarray(qpos, dtype=np.float64)
        _check_qpos(qpos, source or "RobotMotion")
        qpos = qpos.copy()
        quat = qpos[:, robot.QPOS_ROOT_QUAT]
        qpos[:, robot.QPOS_ROOT_QUAT] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
        return cls(qpos, qvel_from_qpos(qpos, fps), keypoints_from_qpos(qpos), fps, source)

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
        """Joint angles. Shape (T, 23)."""
        return self.qpos[:, robot.QPOS_JOINTS]

    def _validate(self) -> None:
        what = self.source or "RobotMotion"
        _check_qpos(self.qpos, what)
        t = self.qpos.shape[0]
        if self.qvel.shape != (t, 6 + robot.NUM_JOINTS):
            raise InputError(f"{what}: qvel must have shape ({t}, {6 + robot.NUM_JOINTS}), got {self.qvel.shape}")
        if self.keypoints.shape != (t, len(robot.KEYPOINT_NAMES), 3):
            raise InputError(f"{what}: keypoints must have shape ({t}, {len(robot.KEYPOINT_NAMES)}, 3), "
                             f"got {self.keypoints.shape}")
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
            keypoint_names=np.array(robot.KEYPOINT_NAMES),
            joint_names=np.array(robot.JOINT_NAMES),
            fps=np.array(self.fps),
            source=np.array(self.source),
        )

    @classmethod
    def load(cls, path: str | os.PathLike) -> "RobotMotion":
        """Read and validate a RobotMotion `.npz` (no pickles); joint and keypoint names must match robot.py."""
        data = load_npz(path)
        missing = {"qpos", "qvel", "keypoints", "keypoint_names", "joint_names", "fps"} - set(data)
        if missing:
            raise InputError(f"{path}: not a RobotMotion file, missing arrays {sorted(missing)}")
        if check_text(data["joint_names"], f"{path}: joint_names") != robot.JOINT_NAMES:
            raise InputError(f"{path}: joint_names differ from robot.JOINT_NAMES (another robot or order)")
        if check_text(data["keypoint_names"], f"{path}: keypoint_names") != robot.KEYPOINT_NAMES:
            raise InputError(f"{path}: keypoint_names differ from robot.KEYPOINT_NAMES")
        arrays = {k: check_real_array(data[k], f"{path}: {k}") for k in ("qpos", "qvel", "keypoints")}
        motion = cls(**arrays, fps=check_scalar(data["fps"], f"{path}: fps"), source=str(path))
        check_robot_plausible(motion.qpos, str(path))
        source = " ".join(check_text(data["source"], f"{path}: source")) if "source" in data else str(path)
        return dataclasses.replace(motion, source=source)


def _check_qpos(qpos: np.ndarray, what: str) -> None:
    """Raise InputError naming the problem if qpos is not (T>0, 30) and finite with unit-ish quaternions."""
    if qpos.ndim != 2 or qpos.shape[1] != len(robot.QPOS_NAMES):
        raise InputError(f"{what}: qpos must have shape (T, {len(robot.QPOS_NAMES)}), got {qpos.shape}")
    if qpos.shape[0] == 0:
        raise InputError(f"{what}: the motion has no frames")
    if not np.isfinite(qpos).all():
        raise InputError(f"{what}: qpos holds NaN or inf")
    if (np.linalg.norm(qpos[:, robot.QPOS_ROOT_QUAT], axis=1) < 0.5).any():
        raise InputError(f"{what}: root quaternions must be (near) unit length")
