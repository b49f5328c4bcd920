"""Meshcat HTML preview: the G1 RobotMotion beside the human skeleton it came from (a standalone recording)."""

from __future__ import annotations

import os

import numpy as np
from pydrake.geometry import Cylinder, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX, HumanMotion
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.retarget.targets import make_targets, resample
from vpa_drake.sim.meshcat_io import AddMeshcatRecording, make_meshcat, save_recording, start_recording
from vpa_drake.sim.retargeter_system import AddG1Puppet

HUMAN_OFFSET_M = np.array([0.0, 1.0, 0.0])  # the skeleton stands 1 m to the robot's left
HUMAN_COLOUR = Rgba(0.2, 0.5, 0.9, 1.0)


def _bone_transform(a: np.ndarray, b: np.ndarray) -> RigidTransform:
    """Pose of a z-aligned cylinder centred between a and b, pointing from a to b."""
    d = b - a
    z = d / max(np.linalg.norm(d), 1e-9)
    x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    return RigidTransform(RotationMatrix(np.column_stack([x, np.cross(z, x), z])), (a + b) / 2)


def write_preview(motion: RobotMotion, human: HumanMotion, path: str | os.PathLike) -> None:
    """Write a Meshcat HTML that replays `motion` with `human` (resampled to the motion's rate, scaled to the
    G1's leg length) beside it."""
    human = resample(human, motion.fps)
    frames = min(motion.num_frames, human.num_frames)
    times = np.arange(frames) / motion.fps
    builder = DiagramBuilder()
    puppet = AddG1Puppet(builder)
    qpos = motion.qpos[:frames]
    traj = (PiecewisePolynomial.FirstOrderHold(times, qpos.T) if frames > 1
            else PiecewisePolynomial(qpos[0].reshape(-1, 1)))
    source = builder.AddSystem(TrajectorySource(traj))
    builder.Connect(source.get_output_port(), puppet.qpos_input)
    meshcat = make_meshcat()
    # Frame the whole path from the robot's right side (the skeleton walks beside it, on its left).
    centre = qpos[:, :3].mean(axis=0) + HUMAN_OFFSET_M / 2
    extent = float(np.ptp(qpos[:, :2], axis=0).max())
    meshcat.SetCameraPose(centre + np.array([0.0, -2.5 - 0.6 * extent, 0.8]), centre)
    visualizer = AddMeshcatRecording(builder, puppet.scene_graph, meshcat, fps=motion.fps)
    diagram = builder.Build()
    start_recording(visualizer)

    scale = make_targets(human).scale  # the skeleton at the robot's size, so both travel alike
    joints = scale * human.joints[:frames].astype(np.float64) + HUMAN_OFFSET_M
    lengths = scale * np.median(human.bone_lengths(), axis=0)
    for j in range(joints.shape[1]):
        meshcat.SetObject(f"/human/joint{j}", Sphere(0.025), HUMAN_COLOUR)
    for k, length in enumerate(lengths):
        meshcat.SetObject(f"/human/bone{k}", Cylinder(0.012, max(float(length), 1e-3)), HUMAN_COLOUR)
    for t, frame in zip(times, joints):
        for j, p in enumerate(frame):
            meshcat.SetTransform(f"/human/joint{j}", RigidTransform(p), time_in_recording=t)
        for k, (a, b) in enumerate(HUMAN_BONES):
            meshcat.SetTransform(f"/human/bone{k}", _bone_transform(frame[JOINT_INDEX[a]], frame[JOINT_INDEX[b]]),
                                 time_in_recording=t)
    simulator = Simulator(diagram)
    simulator.AdvanceTo(times[-1])
    save_recording(visualizer, meshcat, path)
