"""Self-collision: the Drake checker on logged configurations and the MuJoCo env's arm-distance sensors agree."""

import numpy as np

from vpa_drake import robot
from vpa_drake.rl.backend import MujocoBackend
from vpa_drake.sim.scenario import MujocoPhysics
from vpa_drake.sim.self_collision import SelfCollisionChecker


def arm_in(roll: float) -> np.ndarray:
    qpos = robot.default_qpos()
    qpos[robot.QPOS_JOINTS.start + robot.JOINT_INDEX["left_shoulder_roll_joint"]] = roll
    return qpos


def test_drake_and_mujoco_see_the_same_arm_in_the_torso():
    poses = np.array([arm_in(r) for r in (0.2, -0.2, -0.6, -1.2)])  # relaxed ... through the trunk
    depth = SelfCollisionChecker().depth(poses)
    backend = MujocoBackend(MujocoPhysics(), num_envs=len(poses), nthread=1)
    try:
        backend.set_state(np.arange(len(poses)), poses, np.zeros((len(poses), 29)))
        distance = backend.state.arm_distance.min(axis=1)
    finally:
        backend.close()
    assert depth[0] == 0.0 and distance[0] > 0.0  # the default arm is clear of the body
    assert depth[-1] > 0.05 and distance[-1] < 0.0  # driven through it
    assert ((depth > 0) == (distance < 0)).all()
