"""The Unitree G1 (23 DoF)'s facts under their module-level names: `vpa_drake.robots.g1.G1`, re-exported.

The figures live in vpa_drake/robots/g1.py (a RobotSpec); code written for one robot reads them here. Code that
serves any robot takes a `RobotSpec` (default: the G1) instead; see vpa_drake/robots/.
"""

from __future__ import annotations

import numpy as np

from vpa_drake.robots.g1 import G1
from vpa_drake.robots.spec import (  # noqa: F401 (re-exported)
    GRAVITY,
    KEYPOINT_GROUPS,
    KEYPOINT_NAMES,
    QPOS_ROOT_POS,
    QPOS_ROOT_QUAT,
    QVEL_ROOT_ANGULAR_BODY,
    QVEL_ROOT_LINEAR,
    ROOT_POSITION_NAMES,
)

SPEC = G1
ROBOT_NAME = G1.name
MODEL_FILE = G1.model_file  # relative to vpa_drake.paths.models_dir()
SCENE_FILE = G1.scene_file  # the robot on a floor plane, for MuJoCo

JOINT_NAMES: tuple[str, ...] = G1.joint_names
NUM_JOINTS = G1.num_joints
JOINT_INDEX: dict[str, int] = G1.joint_index
POSITION_LIMITS: dict[str, tuple[float, float]] = dict(G1.position_limits)
POSITION_LOWER = G1.position_lower
POSITION_UPPER = G1.position_upper
EFFORT_LIMIT = dict(G1.effort_limit)
VELOCITY_LIMIT = dict(G1.velocity_limit)
KP = dict(G1.kp)
KD = dict(G1.kd)
ARMATURE = dict(G1.armature)
DEFAULT_POSE = dict(G1.default_pose)
DEFAULT_BASE_HEIGHT = G1.default_base_height

KEYPOINT_BODIES: dict[str, str] = dict(G1.keypoint_bodies)
FOOT_BODIES = dict(G1.foot_bodies)
SOLE_SPHERES = G1.sole_spheres
SOLE_SPHERE_RADIUS = G1.sole_sphere_radius
SOLE_CENTRE = G1.sole_centre

MASS_KG = G1.mass_kg
BODY_WEIGHT_N = G1.body_weight_n

SELF_COLLISION_ARMS = G1.self_collision_arms
SELF_COLLISION_BODY = G1.self_collision_body

CONTROL_RATE_HZ = G1.control_rate_hz
CONTROL_PERIOD_S = G1.control_period_s

QPOS_NAMES: tuple[str, ...] = G1.qpos_names
QPOS_JOINTS = G1.qpos_joints  # joint angles (rad), JOINT_NAMES order
QVEL_JOINTS = G1.qvel_joints


def as_vector(table: dict[str, float], default: float = 0.0) -> np.ndarray:
    """A per-joint table as a vector in JOINT_NAMES order. Shape (23,)."""
    return G1.as_vector(table, default)


def default_qpos() -> np.ndarray:
    """Floating-base configuration of the default pose, in QPOS_NAMES order. Shape (30,)."""
    return G1.default_qpos()
