"""Meshcat HTML preview: a RobotMotion (any robot) beside the human skeleton it came from (a standalone recording)."""

from __future__ import annotations

import os

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from vpa_drake.pose.motion import HumanMotion
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.retarget.targets import make_targets
from vpa_drake.sim.meshcat_io import AddMeshcatRecording, make_meshcat, save_recording, start_recording
from vpa_drake.sim.retargeter_system import AddRobotPuppet
from vpa_drake.sim.skeleton import SKELETON_OFFSET_M, animate_skeleton


def write_preview(motion: RobotMotion, human: HumanMotion, path: str | os.PathLike) -> None:
    """Write a Meshcat HTML that replays `motion` with `human` (resampled to the motion's rate, scaled to the
    robot's leg length) beside it."""
    human = human.resample(motion.fps)
    frames = min(motion.num_frames, human.num_frames)
    times = np.arange(frames) / motion.fps
    builder = DiagramBuilder()
    puppet = AddRobotPuppet(builder, spec=motion.robot)
    qpos = motion.qpos[:frames]
    traj = (
        PiecewisePolynomial.FirstOrderHold(times, qpos.T) if frames > 1 else PiecewisePolynomial(qpos[0].reshape(-1, 1))
    )
    source = builder.AddSystem(TrajectorySource(traj))
    builder.Connect(source.get_output_port(), puppet.qpos_input)
    meshcat = make_meshcat()
    # Frame the whole path from the robot's right side (the skeleton walks beside it, on its left).
    centre = qpos[:, :3].mean(axis=0) + SKELETON_OFFSET_M / 2
    extent = float(np.ptp(qpos[:, :2], axis=0).max())
    meshcat.SetCameraPose(centre + np.array([0.0, -2.5 - 0.6 * extent, 0.8]), centre)
    visualizer = AddMeshcatRecording(builder, puppet.scene_graph, meshcat, fps=motion.fps)
    diagram = builder.Build()
    start_recording(visualizer)

    scale = make_targets(human, spec=motion.robot).scale  # the skeleton at the robot's size, so both travel alike
    animate_skeleton(meshcat, scale * human.joints[:frames].astype(np.float64) + SKELETON_OFFSET_M, times)
    simulator = Simulator(diagram)
    simulator.AdvanceTo(times[-1])
    save_recording(visualizer, meshcat, path)
