"""The Unitree G1 (23 DoF) as a RobotSpec.

Joint order ("G1-23 SDK order", the paper's): left leg (hip pitch, roll, yaw, knee, ankle pitch, roll),
right leg (same), waist (yaw, roll, pitch), left arm (shoulder pitch, roll, yaw, elbow), right arm (same).
It is the Unitree SDK's 29-DoF order with the six wrist joints removed (locked at zero).

Figures (limits, masses via models/g1/) come from the Unitree G1 29-DoF description; gains are the
paper's; armature (reflected rotor inertia) follows the motor data used by mjlab's G1 constants.
"""

from __future__ import annotations

from vpa_drake.robots.spec import SIDES, RobotSpec, by_kind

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

# Position limits (rad), from the reference description.
POSITION_LIMITS: dict[str, tuple[float, float]] = {
    **{f"{s}_hip_pitch_joint": (-2.5307, 2.8798) for s in SIDES},
    "left_hip_roll_joint": (-0.5236, 2.9671),
    "right_hip_roll_joint": (-2.9671, 0.5236),
    **{f"{s}_hip_yaw_joint": (-2.7576, 2.7576) for s in SIDES},
    **{f"{s}_knee_joint": (-0.087267, 2.8798) for s in SIDES},
    **{f"{s}_ankle_pitch_joint": (-0.87267, 0.5236) for s in SIDES},
    **{f"{s}_ankle_roll_joint": (-0.2618, 0.2618) for s in SIDES},
    "waist_yaw_joint": (-2.618, 2.618),
    "waist_roll_joint": (-0.52, 0.52),
    "waist_pitch_joint": (-0.52, 0.52),
    **{f"{s}_shoulder_pitch_joint": (-3.0892, 2.6704) for s in SIDES},
    "left_shoulder_roll_joint": (-1.5882, 2.2515),
    "right_shoulder_roll_joint": (-2.2515, 1.5882),
    **{f"{s}_shoulder_yaw_joint": (-2.618, 2.618) for s in SIDES},
    **{f"{s}_elbow_joint": (-1.0472, 2.0944) for s in SIDES},
}

# Effort limits (N*m), from the reference description.
EFFORT_LIMIT = by_kind(
    JOINT_NAMES,
    {
        "hip_pitch": 88.0,
        "hip_roll": 88.0,
        "hip_yaw": 88.0,
        "knee": 139.0,
        "ankle_pitch": 50.0,
        "ankle_roll": 50.0,
        "waist_yaw": 88.0,
        "waist_roll": 50.0,
        "waist_pitch": 50.0,
        "shoulder_pitch": 25.0,
        "shoulder_roll": 25.0,
        "shoulder_yaw": 25.0,
        "elbow": 25.0,
    },
)

# Velocity limits (rad/s), from the reference description.
VELOCITY_LIMIT = by_kind(
    JOINT_NAMES,
    {
        "hip_pitch": 32.0,
        "hip_roll": 32.0,
        "hip_yaw": 32.0,
        "knee": 20.0,
        "ankle_pitch": 37.0,
        "ankle_roll": 37.0,
        "waist_yaw": 32.0,
        "waist_roll": 37.0,
        "waist_pitch": 37.0,
        "shoulder_pitch": 37.0,
        "shoulder_roll": 37.0,
        "shoulder_yaw": 37.0,
        "elbow": 37.0,
    },
)

# The paper's PD gains: Kp 200 hip/knee, 300 torso (waist), 40 ankle/shoulder/elbow (N*m/rad);
# Kd 5 hip, 10 knee, 6 torso, 2 ankle/shoulder/elbow (N*m*s/rad). tau = Kp (a - q) - Kd qdot.
KP = by_kind(
    JOINT_NAMES,
    {
        "hip_pitch": 200.0,
        "hip_roll": 200.0,
        "hip_yaw": 200.0,
        "knee": 200.0,
        "ankle_pitch": 40.0,
        "ankle_roll": 40.0,
        "waist_yaw": 300.0,
        "waist_roll": 300.0,
        "waist_pitch": 300.0,
        "shoulder_pitch": 40.0,
        "shoulder_roll": 40.0,
        "shoulder_yaw": 40.0,
        "elbow": 40.0,
    },
)
KD = by_kind(
    JOINT_NAMES,
    {
        "hip_pitch": 5.0,
        "hip_roll": 5.0,
        "hip_yaw": 5.0,
        "knee": 10.0,
        "ankle_pitch": 2.0,
        "ankle_roll": 2.0,
        "waist_yaw": 6.0,
        "waist_roll": 6.0,
        "waist_pitch": 6.0,
        "shoulder_pitch": 2.0,
        "shoulder_roll": 2.0,
        "shoulder_yaw": 2.0,
        "elbow": 2.0,
    },
)

# Reflected rotor inertia (kg*m^2) by motor: 7520-14, 7520-22, 5020, and two 5020 on the parallel ankle/waist.
_A7520_14, _A7520_22, _A5020 = 0.010177520, 0.025101925, 0.003609725
ARMATURE = by_kind(
    JOINT_NAMES,
    {
        "hip_pitch": _A7520_14,
        "hip_roll": _A7520_22,
        "hip_yaw": _A7520_14,
        "knee": _A7520_22,
        "ankle_pitch": 2 * _A5020,
        "ankle_roll": 2 * _A5020,
        "waist_yaw": _A7520_14,
        "waist_roll": 2 * _A5020,
        "waist_pitch": 2 * _A5020,
        "shoulder_pitch": _A5020,
        "shoulder_roll": _A5020,
        "shoulder_yaw": _A5020,
        "elbow": _A5020,
    },
)

# Default standing pose (rad): knees slightly bent, arms relaxed; unlisted joints are 0.
DEFAULT_POSE = {
    **{f"{s}_hip_pitch_joint": -0.1 for s in SIDES},
    **{f"{s}_knee_joint": 0.3 for s in SIDES},
    **{f"{s}_ankle_pitch_joint": -0.2 for s in SIDES},
    **{f"{s}_shoulder_pitch_joint": 0.2 for s in SIDES},
    "left_shoulder_roll_joint": 0.2,
    "right_shoulder_roll_joint": -0.2,
    **{f"{s}_elbow_joint": 0.9 for s in SIDES},
}

# The 14 keypoints: keypoint -> body whose origin it is. The wrist keypoint is the locked wrist chain, folded into
# one jointless body by the model tool.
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
# Human keypoint joint for each keypoint (for MPJPE-style comparisons and the network's inputs).
HUMAN_KEYPOINTS: dict[str, str] = {
    "pelvis": "hips",
    "torso": "spine",
    "left_hip": "left_up_leg",
    "left_knee": "left_leg",
    "left_ankle": "left_foot",
    "right_hip": "right_up_leg",
    "right_knee": "right_leg",
    "right_ankle": "right_foot",
    "left_shoulder": "left_arm",
    "left_elbow": "left_forearm",
    "left_wrist": "left_hand",
    "right_shoulder": "right_arm",
    "right_elbow": "right_forearm",
    "right_wrist": "right_hand",
}
# The body each limb bone (child keypoint) is fixed in: the last body of the chain above it.
LIMB_BODIES: dict[str, str] = {
    "left_knee": "left_hip_yaw_link",
    "left_ankle": "left_knee_link",
    "right_knee": "right_hip_yaw_link",
    "right_ankle": "right_knee_link",
    "left_elbow": "left_shoulder_yaw_link",
    "left_wrist": "left_elbow_link",
    "right_elbow": "right_shoulder_yaw_link",
    "right_wrist": "right_elbow_link",
}
LIMB_CHAINS = {
    "leg": tuple(tuple(f"{s}_{j}_joint" for j in ("hip_pitch", "hip_roll", "hip_yaw", "knee")) for s in SIDES),
    "arm": tuple(tuple(f"{s}_{j}_joint" for j in _ARM) for s in SIDES),
}

G1 = RobotSpec(
    name="g1_23dof",
    model_file="g1/g1_23dof.xml",
    scene_file="g1/scene.xml",
    joint_names=JOINT_NAMES,
    position_limits=POSITION_LIMITS,
    effort_limit=EFFORT_LIMIT,
    velocity_limit=VELOCITY_LIMIT,
    kp=KP,
    kd=KD,
    armature=ARMATURE,
    default_pose=DEFAULT_POSE,
    default_base_height=0.78422,
    root_body="pelvis",
    keypoint_bodies=KEYPOINT_BODIES,
    human_keypoints=HUMAN_KEYPOINTS,
    limb_bodies=LIMB_BODIES,
    oriented_bodies={"pelvis": "pelvis", "chest": "torso_link"},
    limb_chains=LIMB_CHAINS,
    leg_joints=tuple(n for n in JOINT_NAMES if n.split("_")[1] in ("hip", "knee", "ankle")),
    ankle_joints=tuple(n for n in JOINT_NAMES if "_ankle_" in n),
    ik_posture_weights={},
    balance_pitch_joints=tuple(f"{s}_ankle_pitch_joint" for s in SIDES),
    balance_roll_joints=tuple(f"{s}_ankle_roll_joint" for s in SIDES),
    balance_lean="pelvis",
    balance_gains=(4.0, 0.3, 1.0),
    mirror_negated=("hip_roll", "hip_yaw", "ankle_roll", "waist_yaw", "waist_roll", "shoulder_roll", "shoulder_yaw"),
    foot_bodies={"left": "left_ankle_roll_link", "right": "right_ankle_roll_link"},
    # Centres (toe left, toe right, heel left, heel right), from the reference's sole markers; sole at z = -0.035.
    sole_spheres=((0.12, 0.03, -0.025), (0.12, -0.03, -0.025), (-0.05, 0.025, -0.025), (-0.05, -0.025, -0.025)),
    sole_sphere_radius=0.01,
    foot_sole_size=(0.19, 0.07, 0.02),  # spans the contact spheres, bottom at the sole
    foot_sole_center=(0.035, 0.0, -0.025),
    palm_offset=(0.08, 0.0, 0.0),
    mass_kg=35.525142,
    self_collision_arms=tuple(f"{s}_{link}" for s in SIDES for link in ("shoulder_yaw_link", "elbow_link")),
    self_collision_body=(
        "pelvis",
        "torso_link",
        *(f"{s}_{link}" for s in SIDES for link in ("hip_yaw_link", "knee_link")),
    ),
    control_rate_hz=50.0,
    retarget_weights="retarget/retarget_net.pt",
)
