"""The stand scenario in Drake: hold the default pose after a small drop."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from vpa_drake import robot
from vpa_drake.fileio import write_json_atomic
from vpa_drake.sim.balance_system import StandBalanceSystem
from vpa_drake.sim.meshcat_io import AddScenarioRecording, save_recording, start_recording
from vpa_drake.sim.metrics import stand_metrics
from vpa_drake.sim.plant import AddG1, G1Handles, qpos_to_drake_order
from vpa_drake.sim.scenario import Scenario

# Pelvis state is logged at this period (s) for metrics.
LOG_PERIOD_S = 0.01


def AddStandController(builder: DiagramBuilder, g1: G1Handles) -> StandBalanceSystem:
    """Close the loop: plant state -> StandBalanceSystem -> the plant's PD desired-state input."""
    controller = builder.AddNamedSystem("stand_controller", StandBalanceSystem(g1.plant, g1.model))
    builder.Connect(g1.plant.get_state_output_port(g1.model), controller.plant_state_input_port())
    builder.Connect(controller.GetOutputPort("desired_state"), g1.plant.get_desired_state_input_port(g1.model))
    return controller


@dataclass
class StandDiagram:
    """The built stand diagram and the handles a run needs."""

    diagram: Diagram
    g1: G1Handles
    state_log: VectorLogSink
    visualizer: object | None
    meshcat: object | None


def build_stand_diagram(scenario: Scenario) -> StandDiagram:
    """G1 plant + stand controller + state logger (+ Meshcat recording if the scenario asks)."""
    builder = DiagramBuilder()
    g1 = AddG1(builder, scenario)
    AddStandController(builder, g1)
    state_log = LogVectorOutput(g1.plant.get_state_output_port(g1.model), builder, LOG_PERIOD_S)
    visualizer, meshcat = AddScenarioRecording(builder, g1.scene_graph, record=scenario.record_meshcat,
                                               fps=scenario.recording_fps)
    return StandDiagram(builder.Build(), g1, state_log, visualizer, meshcat)


def initial_positions(scenario: Scenario) -> np.ndarray:
    """Default pose raised by the scenario's drop height, in robot.QPOS_NAMES order."""
    q0 = robot.default_qpos()
    q0[2] += scenario.drop_height_m
    return q0


def run_stand_drake(scenario: Scenario, output_dir: str | Path) -> dict:
    """Simulate the stand scenario in Drake; write metrics.json (and meshcat.html); return the metrics."""
    output_dir = Path(output_dir)
    built = build_stand_diagram(scenario)
    plant = built.g1.plant
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.diagram.SetRandomContext(context, RandomGenerator(scenario.random_seed))
    plant_context = plant.GetMyMutableContextFromRoot(context)
    to_drake = qpos_to_drake_order(plant, built.g1.model)
    plant.SetPositions(plant_context, built.g1.model, initial_positions(scenario)[to_drake])
    if built.visualizer is not None:
        start_recording(built.visualizer)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(scenario.duration_s)
    wall_s = time.perf_counter() - start
    log = built.state_log.FindLog(context)
    qpos = np.empty((log.data().shape[1], len(to_drake)))
    qpos[:, to_drake] = log.data()[: len(to_drake)].T  # back to robot.QPOS_NAMES order
    pelvis_z, quat = qpos[:, robot.QPOS_ROOT_POS][:, 2], qpos[:, robot.QPOS_ROOT_QUAT]
    metrics = stand_metrics(log.sample_times(), pelvis_z, quat, wall_s=wall_s, simulator="drake")
    metrics.update(time_step_s=scenario.time_step, contact_model=scenario.contact_model)
    if built.visualizer is not None:
        save_recording(built.visualizer, built.meshcat, output_dir / "meshcat.html")
        metrics["meshcat_html"] = "meshcat.html"
    write_json_atomic(output_dir / "metrics.json", metrics)
    return metrics
