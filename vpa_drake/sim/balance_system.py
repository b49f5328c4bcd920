"""`StandBalanceSystem`: the stand scenario's controller as a Drake LeafSystem."""

from __future__ import annotations

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Context, DiscreteValues, EventStatus, LeafSystem

from vpa_drake.balance import BalanceGains, com_lean, heading_yaw, lean_targets, stand_targets
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.sim.plant import qpos_to_drake_order


class StandBalanceSystem(LeafSystem):
    """Holds the default pose with ankle balance (the spec's `balance_lean`); updates at the control rate, outputs
    from its state.

    Input port `plant_state`: the robot's state (Drake order). Output port `desired_state`: joint position
    targets and zero velocities for the plant's PD desired-state input, in spec.joint_names order.
    """

    def __init__(
        self, plant: MultibodyPlant, model: ModelInstanceIndex, gains: BalanceGains | None = None, spec: RobotSpec = G1
    ):
        super().__init__()
        self._gains = gains if gains is not None else BalanceGains.of(spec)
        self._spec = spec
        names = plant.GetStateNames(model, add_model_instance_prefix=False)
        base = plant.GetBodyByName(spec.root_body, model).name()
        self._quat = [names.index(f"{base}_{c}") for c in ("qw", "qx", "qy", "qz")]
        self._angvel_world = [names.index(f"{base}_{c}") for c in ("wx", "wy", "wz")]
        self._state_input = self.DeclareVectorInputPort("plant_state", len(names))
        initial = np.concatenate([spec.as_vector(spec.default_pose), np.zeros(spec.num_joints)])
        self._desired = self.DeclareDiscreteState(initial)
        self._tilt_integral = self.DeclareDiscreteState(2)  # integral of the (roll, pitch) lean, rad*s
        if spec.balance_lean == "com":
            # a scratch context for the COM and the feet (computed from the input; no state of this system)
            self._plant, self._model, self._scratch = plant, model, plant.CreateDefaultContext()
            self._feet = [plant.GetBodyByName(b, model) for b in spec.foot_bodies.values()]
            standing = spec.default_qpos()[qpos_to_drake_order(plant, model, spec)]
            self._default_lean = self._com_lean(np.concatenate([standing, np.zeros(plant.num_velocities(model))]))[0]
        self.DeclarePeriodicDiscreteUpdateEvent(spec.control_period_s, 0.0, self._update)
        self.DeclareStateOutputPort("desired_state", self._desired)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> EventStatus:
        state = self._state_input.Eval(context)
        integral = context.get_discrete_state(self._tilt_integral).get_value()
        period, spec = self._spec.control_period_s, self._spec
        if spec.balance_lean == "pelvis":
            quat = state[self._quat]
            rotation = RotationMatrix(Quaternion(quat / np.linalg.norm(quat)))
            angvel_body = rotation.inverse().multiply(state[self._angvel_world])
            targets, integral = stand_targets(quat, angvel_body, integral, period, self._gains, spec)
        else:
            lean, rate = self._com_lean(state)
            targets, integral = lean_targets(lean - self._default_lean, rate, integral, period, self._gains, spec)
        discrete_state.set_value(self._desired, np.concatenate([targets, np.zeros(spec.num_joints)]))
        discrete_state.set_value(self._tilt_integral, integral)
        return EventStatus.Succeeded()

    def _com_lean(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The COM's lean over the feet and its rate (`balance.com_lean`) at a plant state (positions, velocities)."""
        plant, ctx = self._plant, self._scratch
        plant.SetPositionsAndVelocities(ctx, self._model, state)
        com = plant.CalcCenterOfMassPositionInWorld(ctx, [self._model])
        velocity = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, [self._model])
        feet = np.array([plant.EvalBodyPoseInWorld(ctx, foot).translation() for foot in self._feet])
        return com_lean(com, velocity, feet, heading_yaw(state[self._quat] / np.linalg.norm(state[self._quat])))
