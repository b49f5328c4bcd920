"""`RetargeterSystem`: the retargeting network as a Drake LeafSystem, and a G1 "puppet" for visualising poses.

RetargeterSystem: input `human_pose` (the 21 HUMAN_JOINTS x 3 world positions, flattened), outputs
`joint_targets` (23, robot.JOINT_NAMES order) and `keypoints` (14 x 3, flattened: the G1 keypoints relative
to the pelvis origin, turned to the human's heading). A periodic discrete update at the control rate runs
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

from vpa_drake import robot
from vpa_drake.pose.motion import HUMAN_JOINTS
from vpa_drake.retarget.features import canonical_human, human_heading, yaw_rotation
from vpa_drake.retarget.network import NetRetargeter
from vpa_drake.sim.plant import parse_g1, qpos_to_drake_order

HUMAN_POSE_SIZE = 3 * len(HUMAN_JOINTS)
KEYPOINTS_SIZE = 3 * len(robot.KEYPOINT_NAMES)


class RetargeterSystem(LeafSystem):
    """Human pose in, G1 joint targets and keypoints out, updated every `period_s` by the network."""

    def __init__(self, retargeter: NetRetargeter, period_s: float = robot.CONTROL_PERIOD_S):
        super().__init__()
        self._retargeter = retargeter
        self.DeclareVectorInputPort("human_pose", HUMAN_POSE_SIZE)
        initial = np.concatenate([robot.as_vector(robot.DEFAULT_POSE), np.zeros(KEYPOINTS_SIZE)])
        self._state = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        n = robot.NUM_JOINTS
        self.DeclareVectorOutputPort("joint_targets", n, lambda c, out: out.SetFromVector(self._read(c)[:n]),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("keypoints", KEYPOINTS_SIZE, lambda c, out: out.SetFromVector(self._read(c)[n:]),
                                     prerequisites_of_calc={self.xd_ticket()})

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
        """Output port of the 23 joint targets."""
        return self.GetOutputPort("joint_targets")

    def keypoints_port(self) -> OutputPort:
        """Output port of the 14 x 3 keypoints."""
        return self.GetOutputPort("keypoints")


@dataclass(frozen=True)
class G1Puppet:
    """A kinematic G1 drawn by a scene graph: feed `qpos_input` (30, robot.QPOS_NAMES order) or use
    `AddJointsToPuppet` for joint angles with a fixed root."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    qpos_input: object  # InputPort of the qpos -> Drake-order gain


def AddG1Puppet(builder: DiagramBuilder, scene_graph: SceneGraph | None = None) -> G1Puppet:
    """A G1 whose geometry follows a configuration input (no dynamics): qpos -> Drake order -> geometry poses."""
    scene_graph = scene_graph or builder.AddSystem(SceneGraph())
    plant = MultibodyPlant(0.0)
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    model = parse_g1(plant)
    plant.Finalize()
    perm = qpos_to_drake_order(plant, model)
    reorder = builder.AddSystem(MatrixGain(np.eye(len(robot.QPOS_NAMES))[perm]))
    to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(plant))
    builder.Connect(reorder.get_output_port(), to_pose.get_input_port())
    builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id()))
    return G1Puppet(plant, scene_graph, reorder.get_input_port())


def AddJointsToPuppet(builder: DiagramBuilder, puppet: G1Puppet, joints_port: OutputPort,
                      root: np.ndarray | None = None) -> None:
    """Drive the puppet from a 23-joint port with the root held at `root` (7: xyz, wxyz; default stance)."""
    root = robot.default_qpos()[:7] if root is None else root
    place = np.zeros((len(robot.QPOS_NAMES), robot.NUM_JOINTS))
    place[robot.QPOS_JOINTS] = np.eye(robot.NUM_JOINTS)
    lift = builder.AddSystem(MatrixGain(place))
    base = builder.AddSystem(ConstantVectorSource(np.concatenate([root, np.zeros(robot.NUM_JOINTS)])))
    add = builder.AddSystem(Adder(2, len(robot.QPOS_NAMES)))
    builder.Connect(joints_port, lift.get_input_port())
    builder.Connect(lift.get_output_port(), add.get_input_port(0))
    builder.Connect(base.get_output_port(), add.get_input_port(1))
    builder.Connect(add.get_output_port(), puppet.qpos_input)
