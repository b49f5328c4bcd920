"""`RetargeterSystem`: the retargeting network as a Drake LeafSystem, and a robot "puppet" for visualising poses.

RetargeterSystem: input `human_pose` (the 21 HUMAN_JOINTS x 3 world positions, flattened), outputs `joint_targets`
(J, the network's robot's joint_names order) and `keypoints` (14 x 3, flattened: the robot's keypoints relative to
the pelvis origin, turned to the human's heading). A periodic discrete update at the control rate runs
D_r(E_h(pose)) and stores the result in the state; outputs read the state (no direct feedthrough).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import Adder, ConstantVectorSource, MatrixGain
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from vpa_drake.pose.motion import HUMAN_JOINTS
from vpa_drake.retarget.features import canonical_human, human_heading, yaw_rotation
from vpa_drake.retarget.network import NetRetargeter
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.robots.spec import KEYPOINT_NAMES
from vpa_drake.sim.plant import parse_robot, qpos_to_drake_order

HUMAN_POSE_SIZE = 3 * len(HUMAN_JOINTS)
KEYPOINTS_SIZE = 3 * len(KEYPOINT_NAMES)


class RetargeterSystem(LeafSystem):
    """Human pose in, the robot's joint targets and keypoints out, updated every `period_s` by the network (the
    robot is the network's: `retargeter.net.spec`)."""

    def __init__(self, retargeter: NetRetargeter, period_s: float | None = None):
        super().__init__()
        spec = retargeter.net.spec
        self._retargeter = retargeter
        self.DeclareVectorInputPort("human_pose", HUMAN_POSE_SIZE)
        initial = np.concatenate([spec.as_vector(spec.default_pose), np.zeros(KEYPOINTS_SIZE)])
        self._state = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicDiscreteUpdateEvent(
            spec.control_period_s if period_s is None else period_s, 0.0, self._update
        )
        n = spec.num_joints
        self.DeclareVectorOutputPort(
            "joint_targets",
            n,
            lambda c, out: out.SetFromVector(self._read(c)[:n]),
            prerequisites_of_calc={self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "keypoints",
            KEYPOINTS_SIZE,
            lambda c, out: out.SetFromVector(self._read(c)[n:]),
            prerequisites_of_calc={self.xd_ticket()},
        )

    def _read(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state).get_value()

    def _update(self, context, discrete_state) -> None:
        pose = self.get_input_port(0).Eval(context).reshape(1, len(HUMAN_JOINTS), 3)
        if not np.isfinite(pose).all():  # an unobserved frame: hold the last targets
            return
        bones, _ = canonical_human(pose)
        joints, _, keypoints = self._retargeter.predict(bones)
        keypoints = keypoints[0] @ yaw_rotation(human_heading(pose))[0].T
        discrete_state.get_mutable_vector(self._state).SetFromVector(np.concatenate([joints[0], keypoints.ravel()]))

    def joint_targets_port(self) -> OutputPort:
        """Output port of the joint targets."""
        return self.GetOutputPort("joint_targets")

    def keypoints_port(self) -> OutputPort:
        """Output port of the 14 x 3 keypoints."""
        return self.GetOutputPort("keypoints")


@dataclass(frozen=True)
class RobotPuppet:
    """A kinematic robot drawn by a scene graph: feed `qpos_input` (7 + J, spec.qpos_names order) or use
    `AddJointsToPuppet` for joint angles with a fixed root."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    qpos_input: object  # InputPort of the qpos -> Drake-order gain
    spec: RobotSpec = G1


def AddRobotPuppet(builder: DiagramBuilder, scene_graph: SceneGraph | None = None, spec: RobotSpec = G1) -> RobotPuppet:
    """A robot whose geometry follows a configuration input (no dynamics): qpos -> Drake order -> geometry poses."""
    scene_graph = scene_graph or builder.AddSystem(SceneGraph())
    plant = MultibodyPlant(0.0)
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    model = parse_robot(plant, spec)
    plant.Finalize()
    perm = qpos_to_drake_order(plant, model, spec)
    reorder = builder.AddSystem(MatrixGain(np.eye(len(spec.qpos_names))[perm]))
    to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(plant))
    builder.Connect(reorder.get_output_port(), to_pose.get_input_port())
    builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id()))
    return RobotPuppet(plant, scene_graph, reorder.get_input_port(), spec)


def AddJointsToPuppet(
    builder: DiagramBuilder, puppet: RobotPuppet, joints_port: OutputPort, root: np.ndarray | None = None
) -> None:
    """Drive the puppet from a J-joint port with the root held at `root` (7: xyz, wxyz; default stance)."""
    spec = puppet.spec
    n = spec.num_joints
    root = spec.default_qpos()[:7] if root is None else root
    place = np.zeros((len(spec.qpos_names), n))
    place[spec.qpos_joints] = np.eye(n)
    lift = builder.AddSystem(MatrixGain(place))
    base = builder.AddSystem(ConstantVectorSource(np.concatenate([root, np.zeros(n)])))
    add = builder.AddSystem(Adder(2, len(spec.qpos_names)))
    builder.Connect(joints_port, lift.get_input_port())
    builder.Connect(lift.get_output_port(), add.get_input_port(0))
    builder.Connect(base.get_output_port(), add.get_input_port(1))
    builder.Connect(add.get_output_port(), puppet.qpos_input)
