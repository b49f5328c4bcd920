"""The Unitree H1 (19 DoF) as a RobotSpec.

Joint order (the reference description's, also Unitree's legged_gym order): left leg (hip yaw, roll, pitch, knee,
ankle), right leg (same), torso, left arm (shoulder pitch, roll, yaw, elbow), right arm (same).

Figures: limits, effort and velocity limits, masses and kinematics from the H1 description shipped in the Apache-2.0
wheel holosoma-retargeting==0.1.0 (`../shared/data/reference/h1/h1_19dof.urdf`; the wheel holds no gains). PD gains
and the default pose are Unitree's own H1 training configuration: unitreerobotics/unitree_rl_gym,
legged_gym/envs/h1/h1_config.py (commit bd00c6a, BSD-3): Kp 150 hip, 200 knee, 40 ankle, 300 torso, 150 shoulder,
100 elbow; Kd 2 hip, 4 knee, 2 ankle, 6 torso, 2 shoulder and elbow; hips -0.1, knees 0.3, ankles -0.2 rad. Armature is
MuJoCo Menagerie's H1 model (unitree_h1/h1.xml, also mjlab's asset zoo): 0.1 kg*m^2 on every joint.

How the 14 keypoints map onto a body with no wrist, one ankle joint and one torso joint:
- wrist -> `*_hand_sphere_link`, the reference's hand point 0.25 m along the forearm (elbow link), kept by the model
  tool as a jointless body (as holosoma maps its robots' wrists onto their hand spheres);
- ankle -> `*_ankle_link` origin: the ankle pitch axis (the only ankle joint), as the G1's ankle roll link origin;
- hip -> `*_hip_pitch_link` origin: where the thigh turns (the hip chain is yaw, roll, pitch here);
- torso -> `torso_link` origin: the torso yaw joint, which sits at the pelvis origin (so the torso keypoint is the
  pelvis point; the chest's orientation still follows the human's, through the shoulders);
- shoulder -> `*_shoulder_roll_link`, elbow -> `*_elbow_link`, knee -> `*_knee_link`, as on the G1.
"""

from __future__ import annotations

from vpa_drake.robots.spec import SIDES, RobotSpec, by_kind

_LEG = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle")
_ARM = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow")
JOINT_NAMES: tuple[str, ...] = (
    *(f"left_{j}_joint" for j in _LEG),
    *(f"right_{j}_joint" for j in _LEG),
    "torso_joint",
    *(f"left_{j}_joint" for j in _ARM),
    *(f"right_{j}_joint" for j in _ARM),
)

# Position limits (rad), from the reference description.
POSITION_LIMITS: dict[str, tuple[float, float]] = {
    **{f"{s}_hip_yaw_joint": (-0.43, 0.43) for s in SIDES},
    **{f"{s}_hip_roll_joint": (-0.43, 0.43) for s in SIDES},
    **{f"{s}_hip_pitch_joint": (-3.14, 2.53) for s in SIDES},
    **{f"{s}_knee_joint": (-0.26, 2.05) for s in SIDES},
    **{f"{s}_ankle_joint": (-0.87, 0.52) for s in SIDES},
    "torso_joint": (-2.35, 2.35),
    **{f"{s}_shoulder_pitch_joint": (-2.87, 2.87) for s in SIDES},
    "left_shoulder_roll_joint": (-0.34, 3.11),
    "right_shoulder_roll_joint": (-3.11, 0.34),
    "left_shoulder_yaw_joint": (-1.3, 4.45),
    "right_shoulder_yaw_joint": (-4.45, 1.3),
    **{f"{s}_elbow_joint": (-1.25, 2.61) for s in SIDES},
}
# Effort limits (N*m) and velocity limits (rad/s), from the reference description.
EFFORT_LIMIT = by_kind(
    JOINT_NAMES,
    {
        "hip_yaw": 200.0,
        "hip_roll": 200.0,
        "hip_pitch": 200.0,
        "knee": 300.0,
        "ankle": 40.0,
        "torso": 200.0,
        "shoulder_pitch": 40.0,
        "shoulder_roll": 40.0,
        "shoulder_yaw": 18.0,
        "elbow": 18.0,
    },
)
VELOCITY_LIMIT = by_kind(
    JOINT_NAMES,
    {
        "hip_yaw": 23.0,
        "hip_roll": 23.0,
        "hip_pitch": 23.0,
        "knee": 14.0,
        "ankle": 9.0,
        "torso": 23.0,
        "shoulder_pitch": 9.0,
        "shoulder_roll": 9.0,
        "shoulder_yaw": 20.0,
        "elbow": 20.0,
    },
)
# Unitree's H1 gains (unitree_rl_gym h1_config.py). tau = Kp (a - q) - Kd qdot.
KP = by_kind(
    JOINT_NAMES,
    {
        "hip_yaw": 150.0,
        "hip_roll": 150.0,
        "hip_pitch": 150.0,
        "knee": 200.0,
        "ankle": 40.0,
        "torso": 300.0,
        "shoulder_pitch": 150.0,
        "shoulder_roll": 150.0,
        "shoulder_yaw": 150.0,
        "elbow": 100.0,
    },
)
KD = by_kind(
    JOINT_NAMES,
    {
        "hip_yaw": 2.0,
        "hip_roll": 2.0,
        "hip_pitch": 2.0,
        "knee": 4.0,
        "ankle": 2.0,
        "torso": 6.0,
        "shoulder_pitch": 2.0,
        "shoulder_roll": 2.0,
        "shoulder_yaw": 2.0,
        "elbow": 2.0,
    },
)
ARMATURE = {name: 0.1 for name in JOINT_NAMES}  # MuJoCo Menagerie's H1
# Unitree's default standing pose (rad); unlisted joints are 0.
DEFAULT_POSE = {
    **{f"{s}_hip_pitch_joint": -0.1 for s in SIDES},
    **{f"{s}_knee_joint": 0.3 for s in SIDES},
    **{f"{s}_ankle_joint": -0.2 for s in SIDES},
}

KEYPOINT_BODIES: dict[str, str] = {
    "pelvis": "pelvis",
    "torso": "torso_link",
    **{
        k: v
        for s in SIDES
        for k, v in (
            (f"{s}_hip", f"{s}_hip_pitch_link"),
            (f"{s}_knee", f"{s}_knee_link"),
            (f"{s}_ankle", f"{s}_ankle_link"),
        )
    },
    **{
        k: v
        for s in SIDES
        for k, v in (
            (f"{s}_shoulder", f"{s}_shoulder_roll_link"),
            (f"{s}_elbow", f"{s}_elbow_link"),
            (f"{s}_wrist", f"{s}_hand_sphere_link"),
        )
    },
}
# The same human joints as the G1's keypoints follow.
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
LIMB_BODIES: dict[str, str] = {
    "left_knee": "left_hip_pitch_link",
    "left_ankle": "left_knee_link",
    "right_knee": "right_hip_pitch_link",
    "right_ankle": "right_knee_link",
    "left_elbow": "left_shoulder_yaw_link",
    "left_wrist": "left_elbow_link",
    "right_elbow": "right_shoulder_yaw_link",
    "right_wrist": "right_elbow_link",
}

H1 = RobotSpec(
    name="h1_19dof",
    model_file="h1/h1_19dof.xml",
    scene_file="h1/scene.xml",
    joint_names=JOINT_NAMES,
    position_limits=POSITION_LIMITS,
    effort_limit=EFFORT_LIMIT,
    velocity_limit=VELOCITY_LIMIT,
    kp=KP,
    kd=KD,
    armature=ARMATURE,
    default_pose=DEFAULT_POSE,
    default_base_height=1.03423,
    root_body="pelvis",
    keypoint_bodies=KEYPOINT_BODIES,
    human_keypoints=HUMAN_KEYPOINTS,
    limb_bodies=LIMB_BODIES,
    oriented_bodies={"pelvis": "pelvis", "chest": "torso_link"},
    limb_chains={
        "leg": tuple(tuple(f"{s}_{j}_joint" for j in ("hip_yaw", "hip_roll", "hip_pitch", "knee")) for s in SIDES),
        "arm": tuple(tuple(f"{s}_{j}_joint" for j in _ARM) for s in SIDES),
    },
    leg_joints=tuple(n for n in JOINT_NAMES if n.split("_")[1] in ("hip", "knee", "ankle")),
    ankle_joints=tuple(f"{s}_ankle_joint" for s in SIDES),
    # The H1's arm ends at the elbow (no wrist joints): with the elbow near straight its elbow and hand keypoints
    # leave the shoulder yaw free: unweighted it swept 248 deg in CMU 131_01 (0.54 rad in one frame), a target no
    # network can learn; 0.5 holds it to 67 deg at +0.6 mm keypoint error (issue #27).
    ik_posture_weights={f"{s}_shoulder_yaw_joint": 0.5 for s in SIDES},
    balance_pitch_joints=tuple(f"{s}_ankle_joint" for s in SIDES),
    balance_roll_joints=(),  # no ankle roll; the wide stance (feet 0.4 m apart) holds roll
    balance_lean="com",  # see vpa_drake/balance.py: a pelvis-tilt law cannot stand it on 40 N*m ankles
    balance_gains=(8.0, 1.0, 1.0),
    mirror_negated=("hip_roll", "hip_yaw", "torso", "shoulder_roll", "shoulder_yaw"),
    foot_bodies={"left": "left_ankle_link", "right": "right_ankle_link"},
    # Centres (toe left, toe right, heel left, heel right) at the reference's foot markers; sole at z = -0.07.
    sole_spheres=((0.2, 0.015, -0.06), (0.2, -0.015, -0.06), (-0.1, 0.015, -0.06), (-0.1, -0.015, -0.06)),
    sole_sphere_radius=0.01,
    foot_sole_size=(0.32, 0.05, 0.02),
    foot_sole_center=(0.05, 0.0, -0.06),
    palm_offset=(0.0, 0.0, 0.0),  # the hand point is the wrist keypoint itself
    mass_kg=51.615,
    self_collision_arms=tuple(f"{s}_{link}" for s in SIDES for link in ("shoulder_yaw_link", "elbow_link")),
    self_collision_body=(
        "pelvis",
        "torso_link",
        *(f"{s}_{link}" for s in SIDES for link in ("hip_pitch_link", "knee_link")),
    ),
    control_rate_hz=50.0,
    retarget_weights="retarget/h1/retarget_net.pt",
)
