"""Track a RobotMotion in Drake: motion source -> controller -> G1 plant, with monitors and Meshcat.

The controller is any LeafSystem, made by a factory from the diagram's G1 handles (so it can check itself against
the plant), with an output port `desired_state` and input ports named after what it needs: `plant_state` (the
robot's state) and/or the motion source's `reference_qpos`, `reference_qvel`, `reference_keypoints`. Ports are wired
by name.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, EventStatus, LeafSystem

from vpa_drake import robot
from vpa_drake.contact import SUPPORT_VERTICES
from vpa_drake.evaluation import RunLog, evaluate_run
from vpa_drake.falls import AFTER_FALL_S, fallen
from vpa_drake.gate import Gate
from vpa_drake.retarget.feet import reference_stance
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.run_checks import apply_run_failure, run_failure
from vpa_drake.sim.meshcat_io import AddScenarioRecording, save_recording, start_recording
from vpa_drake.sim.meshcat_overlays import animate_foot_contact, follow_camera
from vpa_drake.sim.monitors import (
    BODY_FIELDS,
    CONTACT_FIELDS,
    AddMonitors,
    MonitorLogs,
    field_slice,
)
from vpa_drake.sim.motion_source import AddRobotMotionSource, RobotMotionSource, sample_frame
from vpa_drake.sim.plant import AddG1, G1Handles, set_robot_state
from vpa_drake.sim.push import AddPush
from vpa_drake.sim.scenario import Scenario
from vpa_drake.sim.self_collision import with_self_collision


def AddController(builder: DiagramBuilder, g1: G1Handles, source: RobotMotionSource, controller: LeafSystem):
    """Add `controller` and wire its inputs by name and its `desired_state` into the plant's PD input."""
    builder.AddNamedSystem("controller", controller)
    for i in range(controller.num_input_ports()):
        port = controller.get_input_port(i)
        if port.get_name() == "plant_state":
            builder.Connect(g1.plant.get_state_output_port(g1.model), port)
        else:
            builder.Connect(source.GetOutputPort(port.get_name()), port)
    builder.Connect(controller.GetOutputPort("desired_state"), g1.plant.get_desired_state_input_port(g1.model))
    return controller


@dataclass
class TrackingDiagram:
    """A built tracking diagram and the handles a run needs."""

    diagram: Diagram
    g1: G1Handles
    source: RobotMotionSource
    logs: MonitorLogs
    visualizer: object | None
    meshcat: object | None


ControllerFactory = Callable[[G1Handles], LeafSystem]


def build_tracking_diagram(
    motion: RobotMotion, make_controller: ControllerFactory, scenario: Scenario
) -> TrackingDiagram:
    """motion source -> controller -> G1 (PD actuation, contact, payload, push) + monitors (+ Meshcat)."""
    builder = DiagramBuilder()
    g1 = AddG1(builder, scenario)
    source = AddRobotMotionSource(builder, motion)
    AddController(builder, g1, source, make_controller(g1))
    AddPush(builder, g1, scenario.push)
    logs = AddMonitors(builder, g1)
    visualizer, meshcat = AddScenarioRecording(
        builder, g1.scene_graph, record=scenario.record_meshcat, fps=scenario.recording_fps
    )
    return TrackingDiagram(builder.Build(), g1, source, logs, visualizer, meshcat)


def run_drake_tracking(
    motion: RobotMotion,
    make_controller: ControllerFactory,
    scenario: Scenario,
    *,
    html_path: str | Path | None = None,
    decorate: Callable[[object], None] | None = None,
    gate: Gate | None = None,
) -> tuple[dict, RunLog]:
    """Simulate tracking `motion` from its first frame; return the evaluation (against `gate`, default
    systems/verify.yaml) and the run's log, self-collision included.

    With a recording, `decorate(meshcat)` may add animated objects (e.g. a human skeleton) before it is saved.
    """
    built = build_tracking_diagram(motion, make_controller, scenario)
    plant, model = built.g1.plant, built.g1.model
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    built.diagram.SetRandomContext(context, RandomGenerator(scenario.random_seed))
    plant_context = plant.GetMyMutableContextFromRoot(context)
    set_robot_state(plant, plant_context, model, motion.qpos[0], motion.qvel[0])
    pelvis = plant.GetBodyByName("pelvis", model)
    pelvis_keypoint = robot.KEYPOINT_NAMES.index("pelvis")
    fallen_since: list[float] = []
    checked = [-np.inf]  # when the fall rule was last applied

    def stop_after_fall(root_context) -> EventStatus:
        t = root_context.get_time()
        if fallen_since and t > fallen_since[0] + AFTER_FALL_S:
            return EventStatus.ReachedTermination(built.diagram, "fell")
        if fallen_since or t < checked[0] + robot.CONTROL_PERIOD_S:  # judged at the control rate, as logged
            return EventStatus.Succeeded()
        checked[0] = t
        pose = plant.EvalBodyPoseInWorld(plant.GetMyContextFromRoot(root_context), pelvis)
        reference_qpos, _, reference_keypoints = sample_frame(motion, t)
        down = fallen(
            pose.translation()[2],
            pose.rotation().ToQuaternion().wxyz(),
            reference_keypoints[pelvis_keypoint, 2],
            reference_qpos[robot.QPOS_ROOT_QUAT],
        )
        if down:
            fallen_since.append(t)
        return EventStatus.Succeeded()

    simulator.set_monitor(stop_after_fall)
    if built.visualizer is not None:
        start_recording(built.visualizer)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(motion.duration_s)
    wall_s = time.perf_counter() - start
    weight = plant.CalcTotalMass(plant_context, [model]) * robot.GRAVITY
    log = with_self_collision(_run_log(built, context, motion, wall_s, weight))
    check = run_failure(
        simulated_s=context.get_time(),
        clip_s=(motion.num_frames - 1) / motion.fps,
        tolerance_s=robot.CONTROL_PERIOD_S / 2,
        times=log.times,
        state=(log.keypoints, log.joint_pos, log.pelvis_quat_wxyz),
    )
    if built.visualizer is not None and html_path is not None:
        follow_camera(built.meshcat, log.times, log.keypoints[:, robot.KEYPOINT_NAMES.index("pelvis"), :2])
        animate_foot_contact(built.meshcat, log)
        if decorate is not None:
            decorate(built.meshcat)
        save_recording(built.visualizer, built.meshcat, html_path)
    return apply_run_failure(evaluate_run(log, gate), check), log


def _run_log(built: TrackingDiagram, context, motion: RobotMotion, wall_s: float, body_weight_n: float) -> RunLog:
    """Collect the monitors' logs into a RunLog, with the reference sampled at the same times."""
    contact_log = built.logs.contact.FindLog(context)
    bodies = built.logs.bodies.FindLog(context).data().T
    contact = contact_log.data().T
    times = contact_log.sample_times()
    torque = built.logs.torque.FindLog(context).data().T
    fine = built.logs.foot_force.FindLog(context)
    foot_pose = bodies[:, field_slice(BODY_FIELDS, "left_foot_x", 14)].reshape(len(times), 2, 7)
    keypoints = bodies[:, field_slice(BODY_FIELDS, f"{robot.KEYPOINT_NAMES[0]}_x", 3 * len(robot.KEYPOINT_NAMES))]
    keypoints = keypoints.reshape(len(times), -1, 3)
    feet = bodies[:, field_slice(BODY_FIELDS, "left_foot_vx", 6)]
    reference = [sample_frame(motion, t) for t in times]
    nearest = np.clip(np.rint(times * motion.fps).astype(int), 0, motion.num_frames - 1)
    return RunLog(
        times=times,
        keypoints=keypoints,
        reference_keypoints=np.stack([frame[2] for frame in reference]),
        pelvis_z=keypoints[:, robot.KEYPOINT_NAMES.index("pelvis"), 2],
        pelvis_quat_wxyz=bodies[:, field_slice(BODY_FIELDS, "pelvis_qw", 4)],
        foot_force_n=contact[:, field_slice(CONTACT_FIELDS, "left_force_n", 2)],
        support_margin_m=contact[:, CONTACT_FIELDS.index("support_margin_m")],
        foot_velocity=feet.reshape(len(times), 2, 3),
        wall_time_s=wall_s,
        com=bodies[:, field_slice(BODY_FIELDS, "com_x", 3)],
        cop_xy=contact[:, field_slice(CONTACT_FIELDS, "cop_x", 2)],
        support_polygon_xy=contact[:, field_slice(CONTACT_FIELDS, "support_0_x", 2 * SUPPORT_VERTICES)].reshape(
            len(times), SUPPORT_VERTICES, 2
        ),
        joint_pos=bodies[:, field_slice(BODY_FIELDS, robot.JOINT_NAMES[0], robot.NUM_JOINTS)],
        reference_joint_pos=np.stack([frame[0][robot.QPOS_JOINTS] for frame in reference]),
        foot_pos=foot_pose[..., :3],
        foot_quat_wxyz=foot_pose[..., 3:],
        foot_force_mean_n=means_since_previous(times, fine.sample_times(), fine.data().T),
        torque=torque,
        reference_stance=reference_stance(motion.qpos, motion.fps)[nearest],
        body_weight_n=body_weight_n,
        reference_pelvis_quat_wxyz=np.stack([frame[0][robot.QPOS_ROOT_QUAT] for frame in reference]),
    )


def means_since_previous(times: np.ndarray, fine_times: np.ndarray, fine: np.ndarray) -> np.ndarray:
    """(T, K): per sample time, the mean of the finely sampled values (F, K) in (previous time, this time] (the
    first sample: the values at its time)."""
    bins = np.searchsorted(times, fine_times, side="left")  # fine sample -> the first coarse time at or after it
    inside = bins < len(times)
    sums = np.zeros((len(times), fine.shape[1]))
    np.add.at(sums, bins[inside], fine[inside])
    counts = np.bincount(bins[inside], minlength=len(times))[:, None]
    return np.divide(sums, counts, out=np.zeros_like(sums), where=counts > 0)
