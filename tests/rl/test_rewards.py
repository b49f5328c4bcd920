"""Reward terms: tracking kernels are maximal at perfect tracking and fall with error; penalties are zero there."""

import dataclasses

import pytest
import torch

from vpa_drake import robot
from vpa_drake.rl.config import RewardScales, RewardWeights
from vpa_drake.rl.rewards import RewardInputs, compute_terms, soft_limits

TRACKING = (
    "dof_tracking",
    "keypoint_tracking",
    "root_lin_vel",
    "root_vel_direction",
    "body_rotation",
    "upper_body_coherence",
)
# Penalty term -> the RewardInputs field whose error drives it.
PENALTIES = {
    "feet_air_time": "contact",
    "feet_slip": "foot_vel",
    "feet_impact": "foot_force_mean",
    "feet_landing": "foot_vel",
    "action_rate": "action",
    "torque": "torque",
    "torque_limit": "torque",
    "joint_limit": "joint_pos",
    "self_collision": "arm_distance",
    "termination": "terminated",
}
# Penalty term -> the perturbation that drives it past its threshold (default 1.0).
PENALTY_SIZE = {
    "joint_limit": 4.0,
    "feet_impact": 3.0 * robot.BODY_WEIGHT_N,
    "torque_limit": 200.0,
    "self_collision": -0.1,
    "feet_landing": -1.0,
}
# Tracking term -> field perturbed to create error.
ERROR_FIELD = {
    "dof_tracking": "joint_pos",
    "keypoint_tracking": "keypoints",
    "root_lin_vel": "root_lin_vel",
    "root_vel_direction": "root_lin_vel",
    "body_rotation": "root_quat",
    "upper_body_coherence": "keypoints",
}


def perfect() -> RewardInputs:
    n, j = 3, robot.NUM_JOINTS
    g = torch.Generator().manual_seed(0)
    lo, hi = soft_limits(0.5)
    q = (lo + hi) / 2 + 0.01 * torch.randn(n, j, generator=g)  # well inside the joint limits
    kp = torch.randn(n, 14, 3, generator=g)
    v = torch.tensor([[0.8, 0.3, 0.0]]).repeat(n, 1)
    quat = torch.tensor([[1.0, 0.0, 0.0, 0.0]]).repeat(n, 1)
    contact = torch.tensor([[True, False]]).repeat(n, 1)
    return RewardInputs(
        joint_pos=q,
        ref_joint_pos=q.clone(),
        keypoints=kp,
        ref_keypoints=kp.clone(),
        root_lin_vel=v,
        ref_root_lin_vel=v.clone(),
        root_quat=quat,
        ref_root_quat=quat.clone(),
        contact=contact,
        ref_contact=contact.clone(),
        foot_vel=torch.zeros(n, 2, 3),
        foot_force_mean=torch.tensor([[robot.BODY_WEIGHT_N, 0.0]]).repeat(n, 1),
        ankle_height=torch.tensor([[0.0, 0.1]]).repeat(n, 1),
        action=torch.zeros(n, j),
        prev_action=torch.zeros(n, j),
        torque=torch.zeros(n, j),
        arm_distance=torch.full((n, 8), 0.05),
        terminated=torch.zeros(n, dtype=torch.bool),
    )


def perturb(x: RewardInputs, field: str, size: float) -> RewardInputs:
    value = getattr(x, field)
    if field == "root_quat":
        half = torch.tensor(size / 2)
        new = torch.stack([torch.cos(half), torch.sin(half), torch.tensor(0.0), torch.tensor(0.0)]).repeat(3, 1)
    elif field == "root_lin_vel":  # rotate the horizontal velocity by `size` rad and shrink it
        c, s = torch.cos(torch.tensor(size)), torch.sin(torch.tensor(size))
        new = torch.stack([c * value[:, 0] - s * value[:, 1], s * value[:, 0] + c * value[:, 1], value[:, 2]], -1)
        new = new * (1 - 0.2 * size)
    elif field == "contact":
        new = value.clone()
        new[:, 1] = size > 0
    elif field == "terminated":
        new = torch.full_like(value, size > 0)
    elif field == "joint_pos" and size > 0:
        new = value + size * torch.linspace(0.5, 1.5, value.shape[1])  # spread the error over joints
    elif field == "keypoints":  # a different offset per keypoint: the body shape changes, not just its place
        new = value + size * torch.linspace(0.0, 1.0, value.shape[1])[:, None]
    else:
        new = value + size
    return dataclasses.replace(x, **{field: new})


def terms(x):
    return compute_terms(x, RewardScales(), soft_limits(RewardScales().soft_joint_limit))


def test_every_weight_has_a_term():
    assert set(terms(perfect())) == {f.name for f in dataclasses.fields(RewardWeights)}


@pytest.mark.parametrize("name", TRACKING)
def test_tracking_term_is_maximal_at_perfect_tracking_and_decreases(name):
    field = ERROR_FIELD[name]
    values = [terms(perturb(perfect(), field, e))[name].mean().item() for e in (0.0, 0.1, 0.4, 1.0)]
    assert values[0] == pytest.approx(1.0, abs=1e-6)
    assert all(a > b for a, b in zip(values, values[1:], strict=False)), values


@pytest.mark.parametrize("name", sorted(PENALTIES))
def test_penalty_is_zero_at_perfect_tracking_and_grows(name):
    x = perfect()
    assert terms(x)[name].abs().max().item() == 0.0
    size = PENALTY_SIZE.get(name, 1.0)
    assert terms(perturb(x, PENALTIES[name], size))[name].min().item() > 0.0
