"""`StandBalanceSystem`: the stand scenario's controller as a Drake LeafSystem."""

from __future__ import annotations

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.common.eigen_geometry import Quaternion
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Context, DiscreteValues, EventStatus, LeafSystem

from vpa_drake import robot
from vpa_drake.balance import BalanceGains, stand_targets


class StandBalanceSystem(LeafSystem):
    """Holds the default pose with ankle balance; updates at the control rate, outputs from its state.

    Input port `plant_state`: the robot's state (Drake order). Output port `desired_state`: joint position
    targets and zero velocities for the plant's PD desired-state input, in robot.JOINT_NAMES order.
    """

    def __init__(self, plant: MultibodyPlant, model: ModelInstanceIndex, gains: BalanceGains = BalanceGains()):
        super().__init__()
        self._gains = gains
        names = plant.GetStateNames(model, add_model_instance_prefix=False)
        base = plant.GetBodyByName("pelvis", model).name()
        self._quat = [names.index(f"{base}_{c}") for c in ("qw", "qx", "qy", "qz")]
        self._angvel_world = [names.index(f"{base}_{c}") for c in ("wx", "wy", "wz")]
        self._state_input = self.DeclareVectorInputPort("plant_state", len(names))
        initial = np.concatenate([robot.as_vector(robot.DEFAULT_POSE), np.zeros(robot.NUM_JOINTS)])
        self._desired = self.DeclareDiscreteState(initial)
        self._tilt_integral = self.DeclareDiscreteState(2)  # integral of pelvis (roll, pitch), rad*s
        self.DeclarePeriodicDiscreteUpdateEvent(robot.CONTROL_PERIOD_S, 0.0, self._update)
        self.DeclareStateOutputPort("desired_state", self._desired)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> EventStatus:
        state = self._state_input.Eval(context)
        quat = state[self._quat]
        rotation = RotationMatrix(Quaternion(quat / np.linalg.norm(quat)))
        angvel_body = rotation.inverse().multiply(state[self._angvel_world])
        integral = context.get_discrete_state(self._tilt_integral).get_value()
        targets, integral = stand_targets(quat, angvel_body, integral, robot.CONTROL_PERIOD_S, self._gains)
        discrete_state.set_value(self._desired, np.concatenate([targets, np.zeros(robot.NUM_JOINTS)]))
        discrete_state.set_value(self._tilt_integral, integral)
        return EventStatus.Succeeded()
