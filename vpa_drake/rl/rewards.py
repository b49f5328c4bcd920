"""Reward terms of motion tracking (the paper's Table 1 plus regularisation), each a small pure function.

Tracking terms are exp(-err^2 / sigma^2) kernels in [0, 1], maximal (1) at perfect tracking; penalty terms
are >= 0, zero at perfect tracking, and take negative weights. `compute_terms` evaluates every term; the
reward is control_period * sum(weight * term) (weights in `RewardWeights`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import torch

from vpa_drake import robot
from vpa_drake.rl import quat
from vpa_drake.rl.config import RewardScales, RewardWeights

_UPPER = [
    robot.KEYPOINT_NAMES.index(n)
    for n in ("torso", "left_shoulder", "left_elbow", "left_wrist", "right_shoulder", "right_elbow", "right_wrist")
]
_PELVIS = robot.KEYPOINT_NAMES.index("pelvis")
_EFFORT_LIMIT = torch.tensor(robot.as_vector(robot.EFFORT_LIMIT), dtype=torch.float32)


def dof_tracking(q: torch.Tensor, ref_q: torch.Tensor, sigma: float) -> torch.Tensor:
    """Joint-position tracking: exp(-mean squared joint error / sigma^2)."""
    return torch.exp(-((ref_q - q) ** 2).mean(-1) / sigma**2)


def keypoint_tracking(kp: torch.Tensor, ref_kp: torch.Tensor, sigma: float) -> torch.Tensor:
    """Global keypoint tracking: exp(-mean squared keypoint distance / sigma^2)."""
    return torch.exp(-((ref_kp - kp) ** 2).sum(-1).mean(-1) / sigma**2)


def root_lin_vel(v: torch.Tensor, ref_v: torch.Tensor, sigma: float) -> torch.Tensor:
    """Root linear velocity tracking (world frame): exp(-|dv|^2 / sigma^2)."""
    return torch.exp(-((ref_v - v) ** 2).sum(-1) / sigma**2)


def root_vel_direction(v: torch.Tensor, ref_v: torch.Tensor, min_speed: float) -> torch.Tensor:
    """Horizontal velocity direction agreement (1 + cos) / 2; full where the reference barely moves."""
    ref_xy, xy = ref_v[:, :2], v[:, :2]
    ref_speed = ref_xy.norm(dim=-1)
    cos = (ref_xy * xy).sum(-1) / (ref_speed * xy.norm(dim=-1)).clamp(min=1e-6)
    return torch.where(ref_speed < min_speed, torch.ones_like(cos), 0.5 * (1.0 + cos))


def body_rotation(q: torch.Tensor, ref_q: torch.Tensor, sigma: float) -> torch.Tensor:
    """Root orientation tracking: exp(-angle(q, ref)^2 / sigma^2)."""
    return torch.exp(-(quat.angle_between(q, ref_q) ** 2) / sigma**2)


def upper_body_coherence(kp: torch.Tensor, ref_kp: torch.Tensor, sigma: float) -> torch.Tensor:
    """Upper-body shape: pelvis-relative torso/arm keypoints vs the reference's, exp kernel."""
    rel = kp[:, _UPPER] - kp[:, _PELVIS : _PELVIS + 1]
    ref_rel = ref_kp[:, _UPPER] - ref_kp[:, _PELVIS : _PELVIS + 1]
    return torch.exp(-((ref_rel - rel) ** 2).sum(-1).mean(-1) / sigma**2)


def feet_air_time(contact: torch.Tensor, ref_contact: torch.Tensor) -> torch.Tensor:
    """Air-time mismatch: number of feet in the air while the reference's is down, or the reverse."""
    return (contact != ref_contact).float().sum(-1)


def feet_slip(contact: torch.Tensor, foot_vel: torch.Tensor) -> torch.Tensor:
    """Squared horizontal speed of feet in contact."""
    return (contact.float() * (foot_vel[..., :2] ** 2).sum(-1)).sum(-1)


def feet_impact(force: torch.Tensor, weight_n: float, threshold_body_weights: float) -> torch.Tensor:
    """Body weights by which each foot's normal force (averaged over the control step) exceeds the threshold,
    summed over the feet."""
    return (force / weight_n - threshold_body_weights).clamp(min=0.0).sum(-1)


def feet_landing(foot_vel: torch.Tensor, ankle_height: torch.Tensor, low_m: float) -> torch.Tensor:
    """Squared downward speed of feet within `low_m` of the ground (ankle above its flat-foot height): a foot that
    lands hard. The landing speed is what a stiff contact (Drake's, a real floor's) turns into an impact; the term
    acts before touchdown, where `feet_impact` acts only on the force once the foot is loaded."""
    low = (ankle_height < low_m).float()
    return (low * (-foot_vel[..., 2]).clamp(min=0.0) ** 2).sum(-1)


def action_rate(action: torch.Tensor, prev_action: torch.Tensor) -> torch.Tensor:
    """Squared change of the policy output between control steps."""
    return ((action - prev_action) ** 2).sum(-1)


def torque(tau: torch.Tensor) -> torch.Tensor:
    """Squared joint torques."""
    return (tau**2).sum(-1)


def torque_limit(tau: torch.Tensor, effort_limit: torch.Tensor, fraction: float) -> torch.Tensor:
    """Share of each actuator's effort limit by which its torque exceeds `fraction` of the limit, summed."""
    return (tau.abs() / effort_limit - fraction).clamp(min=0.0).sum(-1)


def joint_limit(q: torch.Tensor, lower: torch.Tensor, upper: torch.Tensor) -> torch.Tensor:
    """Distance (rad) beyond the soft joint limits, summed over joints."""
    return ((lower - q).clamp(min=0.0) + (q - upper).clamp(min=0.0)).sum(-1)


def self_collision(arm_distance: torch.Tensor, tolerance: float) -> torch.Tensor:
    """Depth (m) by which the arms are inside the trunk beyond `tolerance`, summed over the arm-trunk pairs."""
    return (-arm_distance - tolerance).clamp(min=0.0).sum(-1)


def termination(terminated: torch.Tensor) -> torch.Tensor:
    """1 where the episode ended by a failure (not a time-out)."""
    return terminated.float()


@dataclass
class RewardInputs:
    """What the reward terms read (float32, leading axis = env)."""

    joint_pos: torch.Tensor
    ref_joint_pos: torch.Tensor
    keypoints: torch.Tensor
    ref_keypoints: torch.Tensor
    root_lin_vel: torch.Tensor  # world
    ref_root_lin_vel: torch.Tensor  # world
    root_quat: torch.Tensor
    ref_root_quat: torch.Tensor
    contact: torch.Tensor  # (N, 2) bool: the robot's feet loaded (contact.loaded's rule)
    ref_contact: torch.Tensor  # (N, 2) bool: the reference's feet in stance (contact.ROBOT_SOLE)
    foot_vel: torch.Tensor  # (N, 2, 3)
    foot_force_mean: torch.Tensor  # (N, 2) normal force per foot averaged over the control step (N)
    ankle_height: torch.Tensor  # (N, 2) ankle keypoint height above its flat-foot height (m)
    action: torch.Tensor
    prev_action: torch.Tensor
    torque: torch.Tensor
    arm_distance: torch.Tensor  # (N, pairs) signed arm-to-trunk distances (m)
    terminated: torch.Tensor


def soft_limits(fraction: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Lower/upper soft joint limits: the centred `fraction` of each joint's range."""
    lo = torch.tensor(robot.POSITION_LOWER, dtype=torch.float32)
    hi = torch.tensor(robot.POSITION_UPPER, dtype=torch.float32)
    mid, half = (lo + hi) / 2, (hi - lo) / 2 * fraction
    return mid - half, mid + half


def compute_terms(
    x: RewardInputs, s: RewardScales, limits: tuple[torch.Tensor, torch.Tensor]
) -> dict[str, torch.Tensor]:
    """Every reward term by name (the names of RewardWeights), each (N,)."""
    return {
        "dof_tracking": dof_tracking(x.joint_pos, x.ref_joint_pos, s.dof_sigma_rad),
        "keypoint_tracking": keypoint_tracking(x.keypoints, x.ref_keypoints, s.keypoint_sigma_m),
        "root_lin_vel": root_lin_vel(x.root_lin_vel, x.ref_root_lin_vel, s.root_lin_vel_sigma_mps),
        "root_vel_direction": root_vel_direction(x.root_lin_vel, x.ref_root_lin_vel, s.direction_min_speed_mps),
        "body_rotation": body_rotation(x.root_quat, x.ref_root_quat, s.body_rotation_sigma_rad),
        "upper_body_coherence": upper_body_coherence(x.keypoints, x.ref_keypoints, s.upper_body_sigma_m),
        "feet_air_time": feet_air_time(x.contact, x.ref_contact),
        "feet_slip": feet_slip(x.contact, x.foot_vel),
        "feet_impact": feet_impact(x.foot_force_mean, robot.BODY_WEIGHT_N, s.impact_threshold_body_weights),
        "feet_landing": feet_landing(x.foot_vel, x.ankle_height, s.landing_height_m),
        "action_rate": action_rate(x.action, x.prev_action),
        "torque": torque(x.torque),
        "torque_limit": torque_limit(x.torque, _EFFORT_LIMIT, s.torque_limit_fraction),
        "joint_limit": joint_limit(x.joint_pos, *limits),
        "self_collision": self_collision(x.arm_distance, s.self_collision_tolerance_m),
        "termination": termination(x.terminated),
    }


def total_reward(terms: dict[str, torch.Tensor], weights: RewardWeights, dt: float) -> torch.Tensor:
    """dt * sum over terms of weight * term."""
    w = dataclasses.asdict(weights)
    return dt * sum(w[name] * value for name, value in terms.items())
