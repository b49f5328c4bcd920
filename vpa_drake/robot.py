"""Every Unitree G1 (23 DoF) fact the project uses, in one place.

Joint order ("G1-23 SDK order", the paper's): left leg (hip pitch, roll, yaw, knee, ankle pitch, roll),
right leg (same), waist (yaw, roll, pitch), left arm (shoulder pitch, roll, yaw, elbow), right arm (same).
It is the Unitree SDK's 29-DoF order with the six wrist joints removed (locked at zero).

Figures (limits, masses via models/g1/) come from the Unitree G1 29-DoF description; gains are the
paper's; armature (reflected rotor inertia) follows the motor data used by mjlab's G1 constants.
"""

from __future__ import annotations

import numpy as np

ROBOT_NAME = "g1_23dof"
MODEL_FILE = "g1/g1_23dof.xml"  # relative to vpa_drake.paths.models_dir()
SCENE_FILE = "g1/scene.xml"  # the robot on a floor plane, for MuJoCo

_LEG = ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")
_ARM = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow")
JOINT_NAMES: tuple[str, ...] = (
    *(f"left_{j}_joint" for j in _LEG),
    *(f"right_{j}_joint" for j in _LEG),
    "waist_yaw_joint",
    "waist_roll_joint",
    "waist_pitch_joint",
    *(f"left_{j}_joint" for j in _ARM),
    *(f"right_{j}_joint" for j in _ARM),
)
NUM_JOINTS = len(JOINT_NAMES)
JOINT_INDEX: dict[str, int] = {name: i for i, name in enumerate(JOINT_NAMES)}

# Position limits (rad), from the reference description.
POSITION_LIMITS: dict[str, tuple[float, float]] = {
    **{f"{s}_hip_pitch_joint": (-2.5307, 2.8798) for s in ("left", "right")},
    "left_hip_roll_joint": (-0.5236, 2.9671),
    "right_hip_roll_joint": (-2.9671, 0.5236),
    **{f"{s}_hip_yaw_joint": (-2.7576, 2.7576) for s in ("left", "right")},
    **{f"{s}_knee_joint": (-0.087267, 2.8798) for s in ("left", "right")},
    **{f"{s}_ankle_pitch_joint": (-0.87267, 0.5236) for s in ("left", "right")},
    **{f"{s}_ankle_roll_joint": (-0.2618, 0.2618) for s in ("left", "right")},
    "waist_yaw_joint": (-2.618, 2.618),
    "waist_roll_joint": (-0.52, 0.52),
    "waist_pitch_joint": (-0.52, 0.52),
    **{f"{s}_shoulder_pitch_joint": (-3.0892, 2.6704) for s in ("left", "right")},
    "left_shoulder_roll_joint": (-1.5882, 2.2515),
    "right_shoulder_roll_joint": (-2.2515, 1.5882),
    **{f"{s}_shoulder_yaw_joint": (-2.618, 2.618) for s in ("left", "right")},
    **{f"{s}_elbow_joint": (-1.0472, 2.0944) for s in ("left", "right")},
}
# The same limits as vectors in JOINT_NAMES order (rad).
POSITION_LOWER = np.array([POSITION_LIMITS[n][0] for n in JOINT_NAMES])
POSITION_UPPER = np.array([POSITION_LIMITS[n][1] for n in JOINT_NAMES])


def _by_kind(values: dict[str, float]) -> dict[str, float]:
    """Expand a table keyed by joint kind (e.g. "hip_pitch", "waist_roll") to every joint name."""
    out = {}
    for name in JOINT_NAMES:
        kind = name.removeprefix("left_").removeprefix("right_").removesuffix("_joint")
        out[name] = values[kind]
    return out


# Effort limits (N*m), from the reference description.
EFFORT_LIMIT = _by_kind({
    "hip_pitch": 88.0, "hip_roll": 88.0, "hip_yaw": 88.0, "knee": 139.0, "ankle_pitch": 50.0, "ankle_roll": 50.0,
    "waist_yaw": 88.0, "waist_roll": 50.0, "waist_pitch": 50.0,
    "shoulder_pitch": 25.0, "shoulder_roll": 25.0, "shoulder_yaw": 25.0, "elbow": 25.0,
})

# Velocity limits (rad/s), from the reference description.
VELOCITY_LIMIT = _by_kind({
    "hip_pitch": 32.0, "hip_roll": 32.0, "hip_yaw": 32.0, "knee": 20.0, "ankle_pitch": 37.0, "ankle_roll": 37.0,
    "waist_yaw": 32.0, "waist_roll": 37.0, "waist_pitch": 37.0,
    "shoulder_pitch": 37.0, "shoulder_roll": 37.0, "shoulder_yaw": 37.0, "elbow": 37.0,
})

# The paper's PD gains: Kp 200 hip/knee, 300 torso (waist), 40 ankle/shoulder/elbow (N*m/rad);
# Kd 5 hip, 10 knee, 6 torso, 2 ankle/shoulder/elbow (N*m*s/rad). tau = Kp (a - q) - Kd qdot.
KP = _by_kind({
    "hip_pitch": 200.0, "hip_roll": 200.0, "hip_yaw": 200.0, "knee": 200.0, "ankle_pitch": 40.0, "ankle_roll": 40.0,
    "waist_yaw": 300.0, "waist_roll": 300.0, "waist_pitch": 300.0,
    "shoulder_pitch": 40.0, "shoulder_roll": 40.0, "shoulder_yaw": 40.0, "elbow": 40.0,
})
KD = _by_kind({
    "hip_pitch": 5.0, "hip_roll": 5.0, "hip_yaw": 5.0, "knee": 10.0, "ankle_pitch": 2.0, "ankle_roll": 2.0,
    "waist_yaw": 6.0, "waist_roll": 6.0, "waist_pitch": 6.0,
    "shoulder_pitch": 2.0, "shoulder_roll": 2.0, "shoulder_yaw": 2.0, "elbow": 2.0,
})

# Reflected rotor inertia (kg*m^2) by motor: 7520-14, 7520-22, 5020, and two 5020 on the parallel ankle/waist.
_A7520_14, _A7520_22, _A5020 = 0.010177520, 0.025101925, 0.003609725
ARMATURE = _by_kind({
    "hip_pitch": _A7520_14, "hip_roll": _A7520_22, "hip_yaw": _A7520_14, "knee": _A7520_22,
    "ankle_pitch": 2 * _A5020, "ankle_roll": 2 * _A5020,
    "waist_yaw": _A7520_14, "waist_roll": 2 * _A5020, "waist_pitch": 2 * _A5020,
    "shoulder_pitch": _A5020, "shoulder_roll": _A5020, "shoulder_yaw": _A5020, "elbow": _A5020,
})

# Default standing pose (rad): knees slightly bent, arms relaxed; unlisted joints are 0.
DEFAULT_POSE = {
    **{f"{s}_hip_pitch_joint": -0.1 for s in ("left", "right")},
    **{f"{s}_knee_joint": 0.3 for s in ("left", "right")},
    **{f"{s}_ankle_pitch_joint": -0.2 for s in ("left", "right")},
    **{f"{s}_shoulder_pitch_joint": 0.2 for s in ("left", "right")},
    "left_shoulder_roll_joint": 0.2,
    "right_shoulder_roll_joint": -0.2,
    **{f"{s}_elbow_joint": 0.9 for s in ("left", "right")},
}
# Pelvis height (m) at which the default pose's soles touch z = 0 (tests check it against both simulators).
DEFAULT_BASE_HEIGHT = 0.78422

# The 14 humanoid keypoints used by retargeting and MPJPE: keypoint name -> body whose origin it is.
KEYPOINT_BODIES: dict[str, str] = {
    "pelvis": "pelvis",
    "torso": "torso_link",
    "left_hip": "left_hip_roll_link",
    "left_knee": "left_knee_link",
    "left_ankle": "left_ankle_roll_link",
    "right_hip": "right_hip_roll_link",
    "right_knee": "right_knee_link",
    "right_ankle": "right_ankle_roll_link",
    "left_shoulder": "left_shoulder_roll_link",
    "left_elbow": "left_elbow_link",
    "left_wrist": "left_wrist_roll_link",
    "right_shoulder": "right_shoulder_roll_link",
    "right_elbow": "right_elbow_link",
    "right_wrist": "right_wrist_roll_link",
}
KEYPOINT_NAMES: tuple[str, ...] = tuple(KEYPOINT_BODIES)
# The paper's per-group MPJPE columns (Tables 3 and 4), named after the human skeleton's segments, and the
# keypoints each averages (left and right together).
KEYPOINT_GROUPS: dict[str, tuple[str, ...]] = {
    "arm": ("left_shoulder", "right_shoulder"),
    "forearm": ("left_elbow", "right_elbow"),
    "hand": ("left_wrist", "right_wrist"),
    "spine": ("torso",),
    "hip": ("pelvis",),
    "up_leg": ("left_hip", "right_hip"),
    "leg": ("left_knee", "right_knee"),
    "foot": ("left_ankle", "right_ankle"),
}
FOOT_BODIES = {"left": "left_ankle_roll_link", "right": "right_ankle_roll_link"}
# The foot's contact spheres in the foot body frame (m): centres (toe left, toe right, heel left, heel right) and
# radius, as the model defines them (tests check it). A foot touches the ground at its lowest sphere.
SOLE_SPHERES = ((0.12, 0.03, -0.025), (0.12, -0.03, -0.025), (-0.05, 0.025, -0.025), (-0.05, -0.025, -0.025))
SOLE_SPHERE_RADIUS = 0.01
# The sole's centre in the foot body frame (m): the mean of the sphere centres.
SOLE_CENTRE = tuple(float(sum(c[i] for c in SOLE_SPHERES) / len(SOLE_SPHERES)) for i in range(3))

# Total mass (kg) of the model (tests check it against both simulators), and its weight (N).
MASS_KG = 35.525142
GRAVITY = 9.81
BODY_WEIGHT_N = MASS_KG * GRAVITY

# Self-collision that the verdict checks: an arm (upper arm, forearm) against the trunk, head or legs. Body names;
# their collision geometry is the model's. The simulators themselves let the robot pass through itself (as
# MuJoCo's contype/conaffinity and Drake's filters are set), so a run that does is flagged, not prevented.
SELF_COLLISION_ARMS = tuple(f"{s}_{link}" for s in ("left", "right") for link in ("shoulder_yaw_link", "elbow_link"))
SELF_COLLISION_BODY = ("pelvis", "torso_link", *(f"{s}_{link}" for s in ("left", "right")
                                                 for link in ("hip_yaw_link", "knee_link")))

CONTROL_RATE_HZ = 50.0
CONTROL_PERIOD_S = 1.0 / CONTROL_RATE_HZ


# Names of a floating-base configuration `qpos` as the project stores it (MuJoCo's order).
ROOT_POSITION_NAMES = ("root_x", "root_y", "root_z", "root_qw", "root_qx", "root_qy", "root_qz")
QPOS_NAMES: tuple[str, ...] = (*ROOT_POSITION_NAMES, *JOINT_NAMES)
QPOS_ROOT_POS = slice(0, 3)  # root xyz (m)
QPOS_ROOT_QUAT = slice(3, 7)  # root orientation, quaternion wxyz
QPOS_JOINTS = slice(7, 7 + NUM_JOINTS)  # joint angles (rad), JOINT_NAMES order
# Velocities `qvel` (MuJoCo's free-joint convention): root linear velocity in the world frame, root angular
# velocity in the body frame, joint velocities.
QVEL_ROOT_LINEAR = slice(0, 3)
QVEL_ROOT_ANGULAR_BODY = slice(3, 6)
QVEL_JOINTS = slice(6, 6 + NUM_JOINTS)


def as_vector(table: dict[str, float], default: float = 0.0) -> np.ndarray:
    """A per-joint table as a vector in JOINT_NAMES order. Shape (23,)."""
    return np.array([table.get(name, default) for name in JOINT_NAMES])


def default_qpos() -> np.ndarray:
    """Floating-base configuration of the default pose, in QPOS_NAMES order. Shape (30,)."""
    return np.concatenate([[0.0, 0.0, DEFAULT_BASE_HEIGHT, 1.0, 0.0, 0.0, 0.0], as_vector(DEFAULT_POSE)])
