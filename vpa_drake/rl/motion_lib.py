"""Reference clips as flat torch tensors, sampled at arbitrary times for all envs at once."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from vpa_drake import robot
from vpa_drake.retarget.feet import reference_stance
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.rl import quat

_STANCE = slice(101, 103)  # table columns after qpos (30), qvel (29) and keypoints (42)


@dataclass
class MotionFrame:
    """The reference at one time per env (float32, leading axis = env)."""

    root_pos: torch.Tensor  # (N, 3) world
    root_quat: torch.Tensor  # (N, 4) wxyz
    joint_pos: torch.Tensor  # (N, 23)
    root_lin_vel: torch.Tensor  # (N, 3) world frame
    root_ang_vel: torch.Tensor  # (N, 3) body frame
    joint_vel: torch.Tensor  # (N, 23)
    keypoints: torch.Tensor  # (N, 14, 3) world
    stance: torch.Tensor | None = None  # (N, 2) bool: the reference's feet in stance (contact.ROBOT_SOLE)

    @property
    def qpos(self) -> torch.Tensor:
        """(N, 30) in robot.QPOS_NAMES order."""
        return torch.cat((self.root_pos, self.root_quat, self.joint_pos), dim=-1)

    @property
    def qvel(self) -> torch.Tensor:
        """(N, 29) in MuJoCo's convention."""
        return torch.cat((self.root_lin_vel, self.root_ang_vel, self.joint_vel), dim=-1)


class MotionLibrary:
    """Clips concatenated frame-wise; `frame(clip, t)` interpolates each env's clip at time t (s)."""

    def __init__(self, motions: list[RobotMotion]) -> None:
        if not motions:
            raise ValueError("MotionLibrary needs at least one clip")
        self.sources = [m.source for m in motions]
        f32 = lambda a: torch.as_tensor(np.concatenate(a), dtype=torch.float32)  # noqa: E731
        # One row per frame: qpos (30), qvel (29), keypoints (42), stance (2): two gathers serve a whole frame.
        self.table = torch.cat(
            (
                f32([m.qpos for m in motions]),
                f32([m.qvel for m in motions]),
                f32([m.keypoints.reshape(m.num_frames, -1) for m in motions]),
                f32([reference_stance(m.qpos, m.fps) for m in motions]),
            ),
            dim=1,
        )
        self.num_frames = torch.tensor([m.num_frames for m in motions])
        self.start = torch.cumsum(self.num_frames, 0) - self.num_frames
        self.fps = torch.tensor([m.fps for m in motions], dtype=torch.float32)
        self.duration = (self.num_frames - 1).float() / self.fps  # time of the last frame (s)

    @property
    def num_clips(self) -> int:
        """Number of clips."""
        return len(self.sources)

    def frame(self, clip: torch.Tensor, t: torch.Tensor) -> MotionFrame:
        """Reference of clip[i] at time t[i] (clamped to the clip), linearly interpolated."""
        pos = (t.clamp(min=0.0) * self.fps[clip]).clamp(max=(self.num_frames[clip] - 1).float())
        i0 = pos.floor().long()
        i1 = torch.minimum(i0 + 1, self.num_frames[clip] - 1)
        frac = pos - i0.float()
        row_a, row_b = self.table[self.start[clip] + i0], self.table[self.start[clip] + i1]
        row = row_a + frac[:, None] * (row_b - row_a)
        root_quat = quat.nlerp(row_a[:, robot.QPOS_ROOT_QUAT], row_b[:, robot.QPOS_ROOT_QUAT], frac)
        qvel = row[:, 30:59]
        return MotionFrame(
            root_pos=row[:, robot.QPOS_ROOT_POS],
            root_quat=root_quat,
            joint_pos=row[:, robot.QPOS_JOINTS],
            root_lin_vel=qvel[:, robot.QVEL_ROOT_LINEAR],
            root_ang_vel=qvel[:, robot.QVEL_ROOT_ANGULAR_BODY],
            joint_vel=qvel[:, robot.QVEL_JOINTS],
            keypoints=row[:, 59:101].reshape(-1, len(robot.KEYPOINT_NAMES), 3),
            stance=torch.where((frac < 0.5)[:, None], row_a[:, _STANCE], row_b[:, _STANCE]) > 0.5,
        )
