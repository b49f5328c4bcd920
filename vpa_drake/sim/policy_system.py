"""`StudentPolicySystem`: an exported tracking policy as a Drake LeafSystem.

It computes the policy's observation exactly as the MuJoCo training env does (one shared definition,
`vpa_drake.rl.obs`), keeps the proprioceptive history and the previous action in discrete state, runs the
policy in a periodic discrete update at the training control period, and outputs the PD desired state
(joint targets, zero velocities) held between updates. At build time it refuses a policy file whose
metadata does not match the plant: joint names and order, gains, default pose, control period.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Context, DiscreteValues, EventStatus, LeafSystem

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.kinematics import keypoints_from_qpos
from vpa_drake.rl import obs as O
from vpa_drake.rl.config import EnvConfig
from vpa_drake.rl.export import Policy, load_policy
from vpa_drake.rl.motion_lib import MotionFrame
from vpa_drake.sim.plant import actuated_joint_names, qpos_to_drake_order

_PROPRIO = O.GROUP_SIZES["proprioception"]


def check_policy_against_plant(policy: Policy, plant: MultibodyPlant, model: ModelInstanceIndex, path) -> None:
    """Raise InputError naming the first mismatch between the policy's metadata and this plant."""
    meta = policy.meta
    if tuple(meta["joint_names"]) != actuated_joint_names(plant, model):
        raise InputError(f"{path}: policy joint order {meta['joint_names']} differs from the plant's actuators")
    for i, name in enumerate(meta["joint_names"]):
        gains = plant.GetJointActuatorByName(name.removesuffix("_joint"), model).get_controller_gains()
        if not np.isclose(gains.p, meta["kp"][i]) or not np.isclose(gains.d, meta["kd"][i]):
            raise InputError(
                f"{path}: gains for {name} are Kp {meta['kp'][i]}, Kd {meta['kd'][i]} in the policy "
                f"but Kp {gains.p}, Kd {gains.d} in the plant"
            )
    if not np.allclose(meta["default_pose"], robot.as_vector(robot.DEFAULT_POSE)):
        raise InputError(f"{path}: the policy's default pose differs from robot.DEFAULT_POSE")
    if not np.isclose(meta["control_period_s"], robot.CONTROL_PERIOD_S):
        raise InputError(f"{path}: control period {meta['control_period_s']} s differs from {robot.CONTROL_PERIOD_S} s")


def reference_frame(qpos: np.ndarray, qvel: np.ndarray, keypoints: np.ndarray) -> MotionFrame:
    """A one-env MotionFrame from the motion source's flat outputs."""
    f = lambda a: torch.as_tensor(np.asarray(a, dtype=np.float32))[None]  # noqa: E731
    return MotionFrame(
        root_pos=f(qpos[robot.QPOS_ROOT_POS]),
        root_quat=f(qpos[robot.QPOS_ROOT_QUAT]),
        joint_pos=f(qpos[robot.QPOS_JOINTS]),
        root_lin_vel=f(qvel[robot.QVEL_ROOT_LINEAR]),
        root_ang_vel=f(qvel[robot.QVEL_ROOT_ANGULAR_BODY]),
        joint_vel=f(qvel[robot.QVEL_JOINTS]),
        keypoints=f(np.asarray(keypoints).reshape(-1, 3)),
    )


def observation_groups(
    qpos: np.ndarray,
    qvel: np.ndarray,
    prev_action: np.ndarray,
    ref: MotionFrame,
    history: np.ndarray | None,
    groups: tuple[str, ...],
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The requested observation groups for one robot state, and the history updated with it.

    `history` (frames, proprio) holds the previous proprioception frames, oldest first, or None at the
    first step (then it is filled with the current frame, as the env does after a reset).
    """
    keypoints = keypoints_from_qpos(qpos) if "privileged" in groups else None
    x = O.ObsInputs.from_state(qpos[None], qvel[None], prev_action[None], ref, keypoints)
    proprio = O.observe("proprioception", x)[0].numpy()
    if history is None:
        history = np.tile(proprio, (O.STUDENT_HISTORY, 1))
    else:
        history = np.concatenate([history[1:], proprio[None]])
    out = {g: history[-O.HISTORY_FRAMES[g] :].reshape(-1) for g in groups if g in O.HISTORY_FRAMES}
    out["proprioception"] = proprio
    for group in ("privileged", "targets"):
        if group in groups:
            out[group] = O.observe(group, x)[0].numpy()
    return out, history


class StudentPolicySystem(LeafSystem):
    """Runs an exported policy at its control period; holds its joint targets between updates.

    Input ports: `plant_state` (the robot's state, Drake order), `reference_qpos` (30), `reference_qvel` (29),
    `reference_keypoints` (42): the reference frame the next action aims at (the motion source looks one
    control period ahead). Output port: `desired_state` (23 joint targets, 23 zero velocities).

    `policy_threads`: the policy's intra-op threads (onnxruntime; 1 by default).
    """

    def __init__(
        self, policy_path: str | Path, plant: MultibodyPlant, model: ModelInstanceIndex, *, policy_threads: int = 1
    ):
        super().__init__()
        self._path = Path(policy_path)
        # One env at 50 Hz gains nothing from intra-op threads, and they contend with the simulator (and any
        # training run) for cores: measured 0.5x real time with torch's default threads vs 2.3x with one.
        # torch computes the observations (and runs an older TorchScript policy); onnxruntime runs an ONNX one.
        torch.set_num_threads(1)
        self._policy = load_policy(self._path, threads=policy_threads)
        check_policy_against_plant(self._policy, plant, model, self._path)
        self._action_clip = float(self._policy.meta.get("action_clip", EnvConfig().action_clip))
        names = plant.GetStateNames(model, add_model_instance_prefix=False)
        base = plant.GetBodyByName("pelvis", model).name()
        self._to_drake_q = qpos_to_drake_order(plant, model)
        nq = len(self._to_drake_q)
        self._w = [names.index(f"{base}_w{c}") for c in "xyz"]
        self._v = [names.index(f"{base}_v{c}") for c in "xyz"]
        self._joint_v = [names.index(f"{j}_w") for j in robot.JOINT_NAMES]
        self._nq = nq
        self._state_input = self.DeclareVectorInputPort("plant_state", len(names))
        self._ref_qpos = self.DeclareVectorInputPort("reference_qpos", len(robot.QPOS_NAMES))
        self._ref_qvel = self.DeclareVectorInputPort("reference_qvel", 6 + robot.NUM_JOINTS)
        self._ref_keypoints = self.DeclareVectorInputPort("reference_keypoints", 3 * len(robot.KEYPOINT_NAMES))
        default = np.concatenate([robot.as_vector(robot.DEFAULT_POSE), np.zeros(robot.NUM_JOINTS)])
        self._desired = self.DeclareDiscreteState(default)
        self._prev_action = self.DeclareDiscreteState(robot.NUM_JOINTS)
        self._history = self.DeclareDiscreteState(O.STUDENT_HISTORY * _PROPRIO)
        self._steps = self.DeclareDiscreteState(1)  # control updates so far (0: the history is empty)
        self.DeclarePeriodicDiscreteUpdateEvent(robot.CONTROL_PERIOD_S, 0.0, self._update)
        self.DeclareStateOutputPort("desired_state", self._desired)

    @property
    def policy(self) -> Policy:
        """The loaded policy (metadata under `.meta`)."""
        return self._policy

    def set_memory(self, context: Context, *, prev_action: np.ndarray, history: np.ndarray, steps: int) -> None:
        """Set the policy's discrete memory (previous action, history oldest first (frames, d), update count)."""
        context.SetDiscreteState(self._prev_action, np.asarray(prev_action, dtype=float))
        context.SetDiscreteState(self._history, np.asarray(history, dtype=float).reshape(-1))
        context.SetDiscreteState(self._steps, [float(steps)])

    def robot_state(self, drake_state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(qpos, qvel) in the project's convention from the plant's state vector."""
        qpos = np.empty(self._nq)
        qpos[self._to_drake_q] = drake_state[: self._nq]
        quat = qpos[robot.QPOS_ROOT_QUAT]
        rotation = RotationMatrix(Quaternion(quat / np.linalg.norm(quat)))
        angular_body = rotation.inverse().multiply(drake_state[self._w])
        qvel = np.concatenate([drake_state[self._v], angular_body, drake_state[self._joint_v]])
        return qpos, qvel

    def observe(self, context: Context) -> tuple[dict[str, np.ndarray], np.ndarray, MotionFrame]:
        """The policy's observation groups for the current inputs and state, the updated history, the frame."""
        qpos, qvel = self.robot_state(self._state_input.Eval(context))
        ref = reference_frame(
            self._ref_qpos.Eval(context), self._ref_qvel.Eval(context), self._ref_keypoints.Eval(context)
        )
        first = context.get_discrete_state(self._steps).get_value()[0] == 0
        history = (
            None
            if first
            else context.get_discrete_state(self._history).get_value().reshape(O.STUDENT_HISTORY, _PROPRIO)
        )
        prev_action = np.array(context.get_discrete_state(self._prev_action).get_value())  # writable for torch
        groups, history = observation_groups(qpos, qvel, prev_action, ref, history, self._policy.input_groups)
        return groups, history, ref

    @torch.inference_mode()  # no autograd bookkeeping: a quarter of the observation's cost at one env
    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        groups, history, ref = self.observe(context)
        x = torch.as_tensor(np.concatenate([groups[g] for g in self._policy.input_groups]), dtype=torch.float32)
        action = self._policy(x[None])[0].numpy().clip(-self._action_clip, self._action_clip)
        target = ref.joint_pos[0].numpy() + self._policy.action_scale * action
        state.set_value(self._desired, np.concatenate([target, np.zeros(robot.NUM_JOINTS)]))
        state.set_value(self._prev_action, action)
        state.set_value(self._history, history.reshape(-1))
        steps = context.get_discrete_state(self._steps).get_value()
        state.set_value(self._steps, steps + 1)
        return EventStatus.Succeeded()
