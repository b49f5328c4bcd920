"""The policy observations: one table of named terms in the paper's three groups, batched torch math.

Groups: "privileged" (teacher only: errors that need the true state and the robot's keypoints),
"proprioception" (what the robot measures), "targets" (the reference motion frame). `observe(group, inputs)`
concatenates a group's terms in table order; `term_slice(group, name)` names the columns. The same functions
serve the vector env (N envs) and a single-env controller such as a Drake LeafSystem (N = 1): build
`ObsInputs` from (qpos, qvel, previous action, reference frame) with `ObsInputs.from_state`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from vpa_drake import robot
from vpa_drake.rl import quat
from vpa_drake.rl.motion_lib import MotionFrame

DEFAULT_JOINT_POS = torch.tensor(robot.as_vector(robot.DEFAULT_POSE), dtype=torch.float32)
# Frames of proprioception the student's history encoder sees, and the teacher's short-history encoder.
STUDENT_HISTORY = 10
TEACHER_HISTORY = 4


@dataclass
class ObsInputs:
    """Everything the observation terms read (float32, leading axis = env)."""

    root_pos: torch.Tensor  # (N, 3) world
    root_quat: torch.Tensor  # (N, 4) wxyz
    root_lin_vel: torch.Tensor  # (N, 3) world frame
    root_ang_vel: torch.Tensor  # (N, 3) body frame
    joint_pos: torch.Tensor  # (N, 23)
    joint_vel: torch.Tensor  # (N, 23)
    prev_action: torch.Tensor  # (N, 23) the policy's previous raw output
    ref: MotionFrame  # reference frame the joint targets aim at
    keypoints: torch.Tensor | None = None  # (N, 14, 3) world; only privileged terms need it

    @classmethod
    def from_state(cls, qpos, qvel, prev_action, ref: MotionFrame, keypoints=None) -> ObsInputs:
        """From qpos (N, 30), qvel (N, 29) (MuJoCo convention), numpy or torch."""

        def t(a):
            if a is None:
                return None
            return torch.as_tensor(a if torch.is_tensor(a) else np.asarray(a), dtype=torch.float32)

        qpos, qvel = t(qpos), t(qvel)
        return cls(
            root_pos=qpos[:, robot.QPOS_ROOT_POS],
            root_quat=qpos[:, robot.QPOS_ROOT_QUAT],
            root_lin_vel=qvel[:, robot.QVEL_ROOT_LINEAR],
            root_ang_vel=qvel[:, robot.QVEL_ROOT_ANGULAR_BODY],
            joint_pos=qpos[:, robot.QPOS_JOINTS],
            joint_vel=qvel[:, robot.QVEL_JOINTS],
            prev_action=t(prev_action),
            ref=ref,
            keypoints=t(keypoints),
        )


def _keypoint_error(x: ObsInputs) -> torch.Tensor:
    return quat.rotate_inverse_heading(x.root_quat, x.ref.keypoints - x.keypoints).flatten(1)


def _target_keypoints_from_robot(x: ObsInputs) -> torch.Tensor:
    """Reference keypoints relative to the robot's own root, in its heading frame (OmniH2O-style).

    Relative to the robot, not to the reference root: so a policy without privileged input still sees when
    it has drifted from the reference in the world (deployment needs a root position estimate: odometry
    or motion capture)."""
    return quat.rotate_inverse_heading(x.root_quat, x.ref.keypoints - x.root_pos[:, None, :]).flatten(1)


def _target_rpy_height(x: ObsInputs) -> torch.Tensor:
    return torch.cat((quat.roll_pitch_yaw(x.ref.root_quat), x.ref.root_pos[:, 2:3]), dim=-1)


@dataclass(frozen=True)
class ObsTerm:
    """One observation term: its group, width and function of ObsInputs."""

    name: str
    group: str
    size: int
    fn: Callable[[ObsInputs], torch.Tensor]


_J, _K = robot.NUM_JOINTS, 3 * len(robot.KEYPOINT_NAMES)
OBS_TERMS: tuple[ObsTerm, ...] = (
    # privileged
    ObsTerm("joint_pos_error", "privileged", _J, lambda x: x.ref.joint_pos - x.joint_pos),
    ObsTerm("keypoint_error", "privileged", _K, _keypoint_error),
    ObsTerm("root_lin_vel", "privileged", 3, lambda x: quat.rotate_inverse(x.root_quat, x.root_lin_vel)),
    # proprioception
    ObsTerm("joint_pos", "proprioception", _J, lambda x: x.joint_pos - DEFAULT_JOINT_POS),
    ObsTerm("joint_vel", "proprioception", _J, lambda x: x.joint_vel),
    ObsTerm("prev_action", "proprioception", _J, lambda x: x.prev_action),
    ObsTerm("root_ang_vel", "proprioception", 3, lambda x: x.root_ang_vel),
    ObsTerm("roll_pitch_yaw", "proprioception", 3, lambda x: quat.roll_pitch_yaw(x.root_quat)),
    # motion targets
    ObsTerm("target_joint_pos", "targets", _J, lambda x: x.ref.joint_pos - DEFAULT_JOINT_POS),
    ObsTerm("target_keypoints_from_robot", "targets", _K, _target_keypoints_from_robot),
    ObsTerm("target_root_lin_vel", "targets", 3, lambda x: quat.rotate_inverse(x.ref.root_quat, x.ref.root_lin_vel)),
    ObsTerm("target_root_ang_vel", "targets", 3, lambda x: x.ref.root_ang_vel),
    ObsTerm("target_roll_pitch_yaw_height", "targets", 4, _target_rpy_height),
)
GROUPS: tuple[str, ...] = ("privileged", "proprioception", "targets")
GROUP_SIZES: dict[str, int] = {g: sum(t.size for t in OBS_TERMS if t.group == g) for g in GROUPS}
# Groups of the last frames of proprioception, oldest first: the student's history and the teacher's short one.
HISTORY_FRAMES: dict[str, int] = {"history": STUDENT_HISTORY, "short_history": TEACHER_HISTORY}
ALL_GROUPS: tuple[str, ...] = (*HISTORY_FRAMES, *GROUPS)
# The student never sees privileged state.
STUDENT_GROUPS: tuple[str, ...] = ("history", "proprioception", "targets")
TEACHER_GROUPS: tuple[str, ...] = ("short_history", "privileged", "proprioception", "targets")


# Observation noise of the proprioception (uniform +-, per unit of Randomization.obs_noise): encoder noise on joint
# angles, differentiated encoder noise on joint speeds, gyro noise, IMU attitude error; the previous action is exact.
PROPRIO_NOISE: dict[str, float] = {
    "joint_pos": 0.01,
    "joint_vel": 0.5,
    "prev_action": 0.0,
    "root_ang_vel": 0.1,
    "roll_pitch_yaw": 0.03,
}


def proprio_noise_scale() -> torch.Tensor:
    """Per-column noise amplitude of the proprioception vector (GROUP_SIZES["proprioception"],)."""
    return torch.cat([torch.full((t.size,), PROPRIO_NOISE[t.name]) for t in OBS_TERMS if t.group == "proprioception"])


def group_size(group: str) -> int:
    """Width of one env's observation of `group`."""
    if group in HISTORY_FRAMES:
        return HISTORY_FRAMES[group] * GROUP_SIZES["proprioception"]
    return GROUP_SIZES[group]


def term_slice(group: str, name: str) -> slice:
    """Columns of term `name` within `group`'s observation vector."""
    start = 0
    for term in OBS_TERMS:
        if term.group != group:
            continue
        if term.name == name:
            return slice(start, start + term.size)
        start += term.size
    raise KeyError(f"no observation term {name!r} in group {group!r}")


def observe(group: str, inputs: ObsInputs) -> torch.Tensor:
    """The group's observation (N, GROUP_SIZES[group]), terms in table order."""
    return torch.cat([t.fn(inputs) for t in OBS_TERMS if t.group == group], dim=-1)


def layout() -> dict:
    """The observation layout as data (for policy metadata): group -> [(term, start, size)]."""
    out: dict = {g: [] for g in GROUPS}
    for g in GROUPS:
        start = 0
        for t in (t for t in OBS_TERMS if t.group == g):
            out[g].append({"name": t.name, "start": start, "size": t.size})
            start += t.size
    for group, frames in HISTORY_FRAMES.items():
        out[group] = {"frames": frames, "of": "proprioception", "order": "oldest first, newest last"}
    return out


class ProprioHistory:
    """The last `frames` proprioception vectors per env, oldest first (the history groups are its tails)."""

    def __init__(self, num_envs: int, frames: int = STUDENT_HISTORY) -> None:
        self.buffer = torch.zeros(num_envs, frames, GROUP_SIZES["proprioception"])

    def push(self, proprio: torch.Tensor) -> None:
        """Append the newest frame (N, d)."""
        self.buffer = torch.cat((self.buffer[:, 1:], proprio[:, None, :]), dim=1)

    def reset(self, env_ids: torch.Tensor, proprio: torch.Tensor) -> None:
        """Fill the history of envs `env_ids` with their current frame (len(env_ids), d)."""
        self.buffer[env_ids] = proprio[:, None, :]

    def flat(self, frames: int) -> torch.Tensor:
        """The last `frames` frames, (N, frames * d)."""
        return self.buffer[:, -frames:].flatten(1)
