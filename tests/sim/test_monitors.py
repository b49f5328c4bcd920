"""Contact and body monitors in a real Drake diagram, and the support-polygon geometry."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from vpa_drake.sim.monitors import BODY_FIELDS, CONTACT_FIELDS, AddMonitors, field_slice
from vpa_drake.sim.motion_source import AddRobotMotionSource
from vpa_drake.sim.plant import AddG1, qpos_to_drake_order
from vpa_drake.sim.scenario import Scenario
from vpa_drake.sim.stand import initial_positions, make_stand_controller, standing_motion
from vpa_drake.sim.tracking import AddController


@pytest.mark.parametrize("contact_model", ["point", "hydroelastic_feet"])
def test_standing_robot_weight_rests_on_both_feet_with_cop_inside(contact_model):
    scenario = Scenario(contact_model=contact_model, record_meshcat=False)
    builder = DiagramBuilder()
    g1 = AddG1(builder, scenario)
    AddController(builder, g1, AddRobotMotionSource(builder, standing_motion(scenario)), make_stand_controller(g1))
    logs = AddMonitors(builder, g1)
    simulator = Simulator(builder.Build())
    context = simulator.get_mutable_context()
    plant_context = g1.plant.GetMyMutableContextFromRoot(context)
    g1.plant.SetPositions(plant_context, g1.model, initial_positions(scenario)[qpos_to_drake_order(g1.plant, g1.model)])
    simulator.AdvanceTo(1.5)
    contact = dict(zip(CONTACT_FIELDS, logs.contact.FindLog(context).data()[:, -1], strict=False))
    weight = g1.plant.CalcTotalMass(plant_context) * 9.81
    assert contact["left_force_n"] + contact["right_force_n"] == pytest.approx(weight, rel=0.05)
    assert min(contact["left_force_n"], contact["right_force_n"]) > 0.3 * weight
    assert contact["support_margin_m"] > 0.02  # CoP well inside the feet
    bodies = logs.bodies.FindLog(context).data()[:, -1]
    com = bodies[field_slice(BODY_FIELDS, "com_x", 3)]
    assert 0.6 < com[2] < 0.8 and abs(com[0] - contact["cop_x"]) < 0.03  # static: CoM above the CoP
    assert np.abs(bodies[field_slice(BODY_FIELDS, "left_foot_vx", 6)]).max() < 0.01  # feet do not slide
