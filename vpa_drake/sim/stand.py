"""The stand scenario in Drake: hold the default pose after a small drop.

For the G1 it is the tracking diagram (sim/tracking.py) on a standing RobotMotion with `StandBalanceSystem` as the
controller, so the stand run has the same monitors, logs and Meshcat recording as every tracking run. The tracking
diagram and its monitors are the G1's alone so far; another robot stands in the plain diagram (plant, controller,
state log, Meshcat), the same physics without the monitors.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from vpa_drake.falls import stand_metrics
from vpa_drake.fileio import write_json_atomic
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.robots.spec import QPOS_ROOT_POS, QPOS_ROOT_QUAT
from vpa_drake.sim.balance_system import StandBalanceSystem
from vpa_drake.sim.meshcat_io import AddScenarioRecording, save_recording, start_recording
from vpa_drake.sim.plant import AddRobot, RobotHandles, qpos_to_drake_order, set_robot_state
from vpa_drake.sim.scenario import Scenario
from vpa_drake.sim.tracking import run_drake_tracking

# Frame rate of the standing reference (its frames are all the same pose).
STAND_MOTION_FPS = 50.0


def initial_positions(scenario: Scenario, spec: RobotSpec = G1) -> np.ndarray:
    """Default pose raised by the scenario's drop height, in spec.qpos_names order."""
    q0 = spec.default_qpos()
    q0[2] += scenario.drop_height_m
    return q0


def standing_motion(scenario: Scenario) -> RobotMotion:
    """The stand scenario as a (G1) RobotMotion: the dropped default pose held for the scenario's duration."""
    frames = int(round(scenario.duration_s * STAND_MOTION_FPS))  # RobotMotion.duration_s = frames / fps
    return RobotMotion.from_qpos(np.tile(initial_positions(scenario), (frames, 1)), STAND_MOTION_FPS, source="stand")


def make_stand_controller(robot: RobotHandles) -> StandBalanceSystem:
    """The tracking diagram's controller factory for the stand scenario."""
    return StandBalanceSystem(robot.plant, robot.model, spec=robot.spec)


def run_stand_drake(scenario: Scenario, output_dir: str | Path, spec: RobotSpec = G1) -> dict:
    """Simulate the stand scenario with the robot `spec` in Drake; write metrics.json (and meshcat.html); return
    the metrics."""
    output_dir = Path(output_dir)
    html = output_dir / "meshcat.html" if scenario.record_meshcat else None
    if spec is G1:
        _, log = run_drake_tracking(standing_motion(scenario), make_stand_controller, scenario, html_path=html)
        times, pelvis_z, pelvis_quat, wall_s = log.times, log.pelvis_z, log.pelvis_quat_wxyz, log.wall_time_s
    else:
        times, pelvis_z, pelvis_quat, wall_s = _run_plain_stand(scenario, spec, html)
    metrics = stand_metrics(
        times, pelvis_z, pelvis_quat, wall_s=wall_s, simulator="drake", standing_height_m=spec.default_base_height
    )
    metrics.update(robot=spec.name, time_step_s=scenario.time_step, contact_model=scenario.contact_model)
    if html is not None:
        metrics["meshcat_html"] = html.name
    write_json_atomic(output_dir / "metrics.json", metrics)
    return metrics


def _run_plain_stand(
    scenario: Scenario, spec: RobotSpec, html: Path | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The stand in a diagram of the robot, its StandBalanceSystem and a state log at the control rate: returns
    times, pelvis height, pelvis quaternion (wxyz) and the wall time."""
    builder = DiagramBuilder()
    robot = AddRobot(builder, scenario, spec)
    controller = builder.AddNamedSystem("controller", make_stand_controller(robot))
    builder.Connect(robot.plant.get_state_output_port(robot.model), controller.GetInputPort("plant_state"))
    builder.Connect(controller.GetOutputPort("desired_state"), robot.plant.get_desired_state_input_port(robot.model))
    logger = LogVectorOutput(robot.plant.get_state_output_port(robot.model), builder, spec.control_period_s)
    visualizer, meshcat = AddScenarioRecording(
        builder, robot.scene_graph, record=html is not None, fps=scenario.recording_fps
    )
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    set_robot_state(
        robot.plant,
        robot.plant.GetMyMutableContextFromRoot(context),
        robot.model,
        initial_positions(scenario, spec),
        spec=spec,
    )
    if visualizer is not None:
        start_recording(visualizer)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(scenario.duration_s)
    wall_s = time.perf_counter() - start
    if visualizer is not None:
        save_recording(visualizer, meshcat, html)
    log = logger.FindLog(context)
    qpos = log.data()[: robot.plant.num_positions(robot.model)].T[
        :, np.argsort(qpos_to_drake_order(robot.plant, robot.model, spec))
    ]  # Drake order -> spec.qpos_names order
    return log.sample_times(), qpos[:, QPOS_ROOT_POS][:, 2], qpos[:, QPOS_ROOT_QUAT], wall_s
