"""Source skeletons as data: how each one's joint names map onto the 21 `HUMAN_JOINTS`.

Pure data, no logic (the logic is `vpa_drake.pose.readers.map_skeleton`). Each table has:

- `joints`: human joint -> source joint name. Names are matched after normalisation (namespace prefix
  such as "mixamorig:" or "Subject:" dropped, case, "_", "." and spaces ignored).
- `derived`: human joints the source lacks (or has only degenerately, e.g. a clavicle joint that sits on
  the spine), each as `(a, b, t)`: the point `a + t * (b - a)` between two human joints already known.
  Rules are applied in order, so a rule may use a joint derived by an earlier one.
- `marks` (optional): extra source names typical of the skeleton; they break ties in auto-detection.
- `fps` (optional): the frame rate to assume when a file of this skeleton does not store one.

BVH end sites are named "<parent> End" (e.g. "LeftAnkle End").
Auto-detection picks, among the tables whose every `joints` name is present, the one with the most
`joints` + `marks` names present.
"""

from __future__ import annotations

from vpa_drake.pose.motion import HUMAN_JOINTS

# Clavicle joints that sit on the spine (CMU, many BVH rigs) give a zero-length thorax->shoulder bone;
# put the shoulder girdle point halfway along the clavicle instead.
_SHOULDERS_HALFWAY = {
    "left_shoulder": ("thorax", "left_arm", 0.5),
    "right_shoulder": ("thorax", "right_arm", 0.5),
}

_LIMBS_LEFT_RIGHT_NAMED = {  # Mixamo / MotionBuilder / Motive "FBX" limb names
    "left_arm": "LeftArm",
    "left_forearm": "LeftForeArm",
    "left_hand": "LeftHand",
    "right_arm": "RightArm",
    "right_forearm": "RightForeArm",
    "right_hand": "RightHand",
    "left_up_leg": "LeftUpLeg",
    "left_leg": "LeftLeg",
    "left_foot": "LeftFoot",
    "left_toe_base": "LeftToeBase",
    "right_up_leg": "RightUpLeg",
    "right_leg": "RightLeg",
    "right_foot": "RightFoot",
    "right_toe_base": "RightToeBase",
}

_LIMBS_BIOVISION_NAMED = {  # CMU / Biovision joint names (LeftShoulder is the upper arm's joint, LeftHip the thigh's)
    "left_arm": "LeftShoulder",
    "left_forearm": "LeftElbow",
    "left_hand": "LeftWrist",
    "right_arm": "RightShoulder",
    "right_forearm": "RightElbow",
    "right_hand": "RightWrist",
    "left_up_leg": "LeftHip",
    "left_leg": "LeftKnee",
    "left_foot": "LeftAnkle",
    "right_up_leg": "RightHip",
    "right_leg": "RightKnee",
    "right_foot": "RightAnkle",
}

_LIMBS_LOWER_NAMED = {  # SMPL / DeepMimic lower-case limb names
    "left_arm": "left_shoulder",
    "left_forearm": "left_elbow",
    "left_hand": "left_wrist",
    "right_arm": "right_shoulder",
    "right_forearm": "right_elbow",
    "right_hand": "right_wrist",
    "left_up_leg": "left_hip",
    "left_leg": "left_knee",
    "left_foot": "left_ankle",
    "right_up_leg": "right_hip",
    "right_leg": "right_knee",
    "right_foot": "right_ankle",
}

SKELETONS: dict[str, dict] = {
    # Already the 21 human joints, by name (e.g. another tool's export of this project's skeleton).
    "human": {"joints": {j: j for j in HUMAN_JOINTS}, "derived": {}, "fps": 30.0},
    # CMU mocap BVH as converted from the ASF files (e.g. subject 131): lowerback/Chest/Chest2, LeftHip...
    "cmu": {
        "joints": {
            "hips": "Hips",
            "spine": "Chest",
            "thorax": "Chest2",
            "neck": "Neck",
            "head": "Head",
            **_LIMBS_BIOVISION_NAMED,
            "left_toe_base": "LeftToe",
            "right_toe_base": "RightToe",
        },
        "derived": _SHOULDERS_HALFWAY,
        "marks": ("lowerback", "lowerneck", "LeftCollar", "RightCollar", "LHipJoint", "RHipJoint"),
        "fps": 120.0,
    },
    # CMU data renamed for MotionBuilder (the styled-walk BVHs): LowerBack, Spine, Spine1, Neck, Neck1, Head.
    # Neck sits on Spine1, so Neck1 is the neck.
    "cmu_motionbuilder": {
        "joints": {
            "hips": "Hips",
            "spine": "Spine",
            "thorax": "Spine1",
            "neck": "Neck1",
            "head": "Head",
            **_LIMBS_LEFT_RIGHT_NAMED,
        },
        "derived": _SHOULDERS_HALFWAY,
        "marks": ("LowerBack", "Neck", "LHipJoint", "RHipJoint", "LeftFingerBase", "RightFingerBase"),
        "fps": 120.0,
    },
    # Mixamo rigs ("mixamorig:" prefix): Spine, Spine1, Spine2, real clavicle joints.
    "mixamo": {
        "joints": {
            "hips": "Hips",
            "spine": "Spine1",
            "thorax": "Spine2",
            "neck": "Neck",
            "head": "Head",
            "left_shoulder": "LeftShoulder",
            "right_shoulder": "RightShoulder",
            **_LIMBS_LEFT_RIGHT_NAMED,
        },
        "derived": {},
        "marks": ("Spine", "HeadTop_End", "LeftToe_End", "RightToe_End"),
        "fps": 30.0,
    },
    # OptiTrack Motive with FBX-compatible names (the climb npz files): Hips, Spine, Spine1, Neck, Head.
    "motive": {
        "joints": {
            "hips": "Hips",
            "spine": "Spine",
            "thorax": "Spine1",
            "neck": "Neck",
            "head": "Head",
            "left_shoulder": "LeftShoulder",
            "right_shoulder": "RightShoulder",
            **_LIMBS_LEFT_RIGHT_NAMED,
        },
        "derived": {},
        "marks": ("LeftFootMod", "RightFootMod"),
        "fps": 120.0,
    },
    # OptiTrack Motive native names (Motive BVH export): Hip, Ab, Chest, LUArm, LFArm, LThigh, LShin...
    "motive_native": {
        "joints": {
            "hips": "Hip",
            "spine": "Ab",
            "thorax": "Chest",
            "neck": "Neck",
            "head": "Head",
            "left_shoulder": "LShoulder",
            "left_arm": "LUArm",
            "left_forearm": "LFArm",
            "left_hand": "LHand",
            "right_shoulder": "RShoulder",
            "right_arm": "RUArm",
            "right_forearm": "RFArm",
            "right_hand": "RHand",
            "left_up_leg": "LThigh",
            "left_leg": "LShin",
            "left_foot": "LFoot",
            "left_toe_base": "LToe",
            "right_up_leg": "RThigh",
            "right_leg": "RShin",
            "right_foot": "RFoot",
            "right_toe_base": "RToe",
        },
        "derived": {},
        "fps": 120.0,
    },
    # A small 23-joint rig (walk_meredith.bvh): Hips, Spine, Head; both clavicle joints start at one point,
    # the thorax; "Head" is the skull base, so the neck is halfway from thorax to head.
    "biped_simple": {
        "joints": {
            "hips": "Hips",
            "spine": "Spine",
            "thorax": "LeftShoulder",
            "head": "Head",
            **_LIMBS_LEFT_RIGHT_NAMED,
        },
        "derived": {
            **_SHOULDERS_HALFWAY,
            "neck": ("thorax", "head", 0.5),
        },
        "marks": ("RightShoulder", "LeftHand_End", "RightHand_End"),
        "fps": 120.0,
    },
    # Biovision-style rig without toes (crouch_mocapbank.bvh): Chest, Chest2, LeftCollar, LeftShoulder,
    # LeftElbow, LeftWrist, LeftHip, LeftKnee, LeftAnkle; the toe base is the ankle's end site.
    "biovision": {
        "joints": {
            "hips": "Hips",
            "spine": "Chest",
            "thorax": "Chest2",
            "neck": "Neck",
            "head": "Head",
            **_LIMBS_BIOVISION_NAMED,
            "left_toe_base": "LeftAnkle End",
            "right_toe_base": "RightAnkle End",
        },
        "derived": _SHOULDERS_HALFWAY,
        "marks": ("LeftCollar", "RightCollar"),
        "fps": 30.0,
    },
    # Biovision-style rig with an abdomen joint and toes (assimp's Boxing_Toes.bvh test model): Hips, Ab, Chest,
    # Neck, Head; LeftCollar sits on the spine at the neck, so the shoulder girdle point is halfway from thorax to arm.
    "biovision_ab": {
        "joints": {
            "hips": "Hips",
            "spine": "Ab",
            "thorax": "Chest",
            "neck": "Neck",
            "head": "Head",
            **_LIMBS_BIOVISION_NAMED,
            "left_toe_base": "LeftToes",
            "right_toe_base": "RightToes",
        },
        "derived": _SHOULDERS_HALFWAY,
        "marks": ("LeftCollar", "RightCollar"),
        "fps": 30.0,
    },
    # DeepMimic's humanoid3d character (`vpa_drake.pose.deepmimic`): one chest link from the lumbar joint to
    # the neck, so the thorax is halfway along it; wrists, head and toes are points fixed in their links.
    "deepmimic": {
        "joints": {
            "hips": "root",
            "spine": "chest",
            "neck": "neck",
            "head": "head",
            **_LIMBS_LOWER_NAMED,
            "left_toe_base": "left_toe",
            "right_toe_base": "right_toe",
        },
        "derived": {"thorax": ("spine", "neck", 0.5), **_SHOULDERS_HALFWAY},
        "fps": 30.0,
    },
    # SMPL-family names as in OMOMO (holosoma): Pelvis, Torso, Spine, Chest, L_Thorax (clavicle)...
    "smpl_omomo": {
        "joints": {
            "hips": "Pelvis",
            "spine": "Torso",
            "thorax": "Chest",
            "neck": "Neck",
            "head": "Head",
            "left_shoulder": "L_Thorax",
            "left_arm": "L_Shoulder",
            "left_forearm": "L_Elbow",
            "left_hand": "L_Wrist",
            "right_shoulder": "R_Thorax",
            "right_arm": "R_Shoulder",
            "right_forearm": "R_Elbow",
            "right_hand": "R_Wrist",
            "left_up_leg": "L_Hip",
            "left_leg": "L_Knee",
            "left_foot": "L_Ankle",
            "left_toe_base": "L_Toe",
            "right_up_leg": "R_Hip",
            "right_leg": "R_Knee",
            "right_foot": "R_Ankle",
            "right_toe_base": "R_Toe",
        },
        "derived": {},
        "marks": ("Spine",),
        "fps": 30.0,
    },
    # SMPL / SMPL-X standard lower-case names (pelvis, spine1..3, left_collar...).
    "smpl": {
        "joints": {
            "hips": "pelvis",
            "spine": "spine1",
            "thorax": "spine3",
            "neck": "neck",
            "head": "head",
            "left_shoulder": "left_collar",
            "right_shoulder": "right_collar",
            **_LIMBS_LOWER_NAMED,
            "left_toe_base": "left_foot",
            "right_toe_base": "right_foot",
        },
        "derived": {},
        "marks": ("spine2",),
        "fps": 30.0,
    },
}

# Length units a source may use, in metres per unit. "cmu" is the CMU mocap BVH unit
# (1/0.45 inch * 2.54 cm / 100 = 0.056444 m).
UNIT_SCALES: dict[str, float] = {
    "m": 1.0,
    "cm": 0.01,
    "mm": 0.001,
    "inch": 0.0254,
    "cmu": 0.056444,
}

# Up-axis override -> rotation (rows) taking the source frame to z-up, right-handed.
UP_AXIS_ROTATIONS: dict[str, tuple[tuple[float, float, float], ...]] = {
    "z": ((1, 0, 0), (0, 1, 0), (0, 0, 1)),
    "-z": ((1, 0, 0), (0, -1, 0), (0, 0, -1)),
    "y": ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
    "-y": ((1, 0, 0), (0, 0, 1), (0, -1, 0)),
    "x": ((0, 0, -1), (0, 1, 0), (1, 0, 0)),
    "-x": ((0, 0, 1), (0, 1, 0), (-1, 0, 0)),
}

# Length of the chain left ankle -> knee -> hip joint -> pelvis -> spine -> thorax -> neck -> head of an
# adult of typical height (about 1.7 m), used to guess a source's length unit.
TYPICAL_ANKLE_TO_HEAD_M = 1.45
