"""StudentPolicySystem: metadata checks, observations equal to the MuJoCo env's, closed-loop verdicts."""

import dataclasses
import json

import numpy as np
import pytest
import torch
from pydrake.systems.framework import DiagramBuilder

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.paths import models_dir
from vpa_drake.retarget import RobotMotion
from vpa_drake.rl import obs as O
from vpa_drake.rl.config import EnvConfig, Randomization
from vpa_drake.rl.env import TrackingEnv
from vpa_drake.rl.export import export_policy, metadata
from vpa_drake.sim.motion_source import AddRobotMotionSource
from vpa_drake.sim.plant import AddG1, set_robot_state
from vpa_drake.sim.policy_system import StudentPolicySystem
from vpa_drake.sim.scenario import Scenario
from vpa_drake.sim.tracking import AddController, run_drake_tracking

GROUPS = ("history", "proprioception", "targets")


class ZeroPolicy(torch.nn.Module):
    """Outputs nothing but zeros: joint targets are the reference (the check must see it fall)."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.zeros(x.shape[0], 23)


def write_policy(path, module=None, groups=GROUPS, **meta_changes) -> str:
    module = module or torch.nn.Linear(sum(O.group_size(g) for g in groups), robot.NUM_JOINTS)
    export_policy(module, {**metadata("student", groups, 0.25, {}), **meta_changes}, path)
    return str(path)


@pytest.fixture(scope="module")
def motion() -> RobotMotion:
    return RobotMotion.load(models_dir() / "motions/eight/pipe_carry.npz")


def build(policy_path: str):
    builder = DiagramBuilder()
    g1 = AddG1(builder, Scenario(record_meshcat=False))
    return builder, g1, StudentPolicySystem(policy_path, g1.plant, g1.model)


def test_wrong_joint_order_is_refused_at_build_time(tmp_path):
    path = write_policy(tmp_path / "p.onnx", joint_names=list(reversed(robot.JOINT_NAMES)))
    with pytest.raises(InputError, match="joint order"):
        build(path)


def test_mismatched_gains_are_refused_at_build_time(tmp_path):
    path = write_policy(tmp_path / "p.onnx")
    meta = json.loads((tmp_path / "p.json").read_text())
    meta["kp"][0] = 100.0
    (tmp_path / "p.json").write_text(json.dumps(meta))
    with pytest.raises(InputError, match="kp|Kp|gains"):
        build(path)


# Not "privileged": the env reads keypoints from MuJoCo sensors, which mj_step evaluates before its last
# integration (one 5 ms substep behind qpos); the Drake system computes them from the current state.
@pytest.mark.parametrize(
    "groups", [O.STUDENT_GROUPS, ("short_history", "proprioception", "targets")], ids=["student", "short_history"]
)
def test_observation_equals_the_mujoco_envs_for_the_same_state(tmp_path, motion, groups):
    torch.manual_seed(0)
    path = write_policy(tmp_path / "p.onnx", groups=groups)
    cfg = dataclasses.replace(EnvConfig(), num_envs=1, nthread=1, randomization=Randomization(enabled=False))
    env = TrackingEnv(cfg, [motion], seed=0)
    env.place(torch.tensor([0]), torch.tensor([0]), torch.tensor([1.0]))
    env._obs = env._observe(torch.tensor([0]))
    for step in range(3):  # a history with distinct frames and a non-zero previous action
        env.step(torch.full((1, 23), 0.1 * (step + 1)))
    expected = env.get_observations()
    qpos = env.backend.full[0, env.backend._qpos].copy()
    qvel = env.backend.full[0, env.backend._qvel].copy()
    env.close()

    builder, g1, policy = build(path)
    source = AddRobotMotionSource(builder, motion)
    AddController(builder, g1, source, policy)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    context.SetTime(float(env.time[0]))
    set_robot_state(g1.plant, g1.plant.GetMyMutableContextFromRoot(context), g1.model, qpos, qvel)
    policy_context = policy.GetMyMutableContextFromRoot(context)
    previous = env.history.buffer[0].numpy()  # after the step: drop the newest frame, it is recomputed
    policy.set_memory(
        policy_context,
        prev_action=env.prev_action[0].numpy(),
        history=np.concatenate([previous[:1], previous[:-1]]),
        steps=4,
    )
    observed, _, _ = policy.observe(policy_context)
    assert set(observed) == set(groups)
    for group in groups:
        # float32 on both sides, summed in different orders: a few units in the last place
        np.testing.assert_allclose(observed[group], expected[group][0].numpy(), rtol=2e-6, atol=1e-6, err_msg=group)


def test_zero_policy_falls_and_is_reported_as_a_fall(tmp_path, motion):
    path = write_policy(tmp_path / "zero.onnx", module=ZeroPolicy())
    make_policy = lambda g1: StudentPolicySystem(path, g1.plant, g1.model)  # noqa: E731
    result, _ = run_drake_tracking(motion, make_policy, Scenario(record_meshcat=False))
    assert result["fell"] and not result["success"]
    assert result["failure_mode"] in ("loss of balance", "unstable recovery")
