"""RetargeterSystem in a Drake diagram: a HumanMotion played through it into a Meshcat recording."""

import numpy as np
import torch
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource, VectorLogSink
from pydrake.trajectories import PiecewisePolynomial

from vpa_drake import robot
from vpa_drake.retarget.features import canonical_human
from vpa_drake.retarget.network import NetConfig, NetRetargeter, RetargetNet
from vpa_drake.sim.meshcat_io import AddMeshcatRecording, make_meshcat, save_recording, start_recording
from vpa_drake.sim.retargeter_system import AddJointsToPuppet, AddRobotPuppet, RetargeterSystem


def test_human_motion_plays_through_the_retargeter_into_meshcat(walk, tmp_path):
    torch.manual_seed(0)
    retargeter = NetRetargeter(RetargetNet(NetConfig(hidden=32, layers=2, latent_dim=8)))
    times = np.arange(walk.num_frames) / walk.fps
    builder = DiagramBuilder()
    human = builder.AddSystem(
        TrajectorySource(
            PiecewisePolynomial.ZeroOrderHold(times, walk.joints.reshape(walk.num_frames, -1).astype(np.float64).T)
        )
    )
    system = builder.AddSystem(RetargeterSystem(retargeter))
    builder.Connect(human.get_output_port(), system.GetInputPort("human_pose"))
    log = builder.AddSystem(VectorLogSink(robot.NUM_JOINTS, publish_period=robot.CONTROL_PERIOD_S))
    builder.Connect(system.joint_targets_port(), log.get_input_port())
    keypoint_log = builder.AddSystem(VectorLogSink(42, publish_period=robot.CONTROL_PERIOD_S))
    builder.Connect(system.keypoints_port(), keypoint_log.get_input_port())
    puppet = AddRobotPuppet(builder)
    AddJointsToPuppet(builder, puppet, system.joint_targets_port())
    meshcat = make_meshcat()
    visualizer = AddMeshcatRecording(builder, puppet.scene_graph, meshcat, fps=robot.CONTROL_RATE_HZ)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    start_recording(visualizer)
    simulator.AdvanceTo(times[-1])
    save_recording(visualizer, meshcat, tmp_path / "retarget.html")

    joints = log.FindLog(simulator.get_context()).data().T
    keypoints = keypoint_log.FindLog(simulator.get_context()).data().T
    assert len(joints) >= walk.num_frames - 1 and np.isfinite(joints).all()
    expected, _, _ = retargeter.predict(canonical_human(walk.joints[[10]])[0])
    # the log at tick k publishes the state the update at tick k - 1 stored: tick 11 holds frame 10's answer
    assert np.allclose(joints[11], expected[0], atol=1e-5)
    assert not np.allclose(joints[10], expected[0], atol=1e-5)
    assert not np.allclose(joints[5], joints[25])  # the targets follow the motion
    assert np.abs(keypoints[-1]).max() < 1.5 and np.linalg.norm(keypoints[-1][:3]) < 1e-6  # pelvis at origin
    html = (tmp_path / "retarget.html").read_text()
    assert len(html) > 10_000 and "animation" in html.lower()
