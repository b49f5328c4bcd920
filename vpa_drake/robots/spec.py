"""`RobotSpec`: every fact the project uses about one humanoid, as data (one frozen instance per robot).

A spec names its joints (and their order: the order of actuators, policy outputs and `qpos`), their limits, gains
and armature, the default pose, the 14 retargeting keypoints (which body each is the origin of, and which human
joint it follows), the limbs the retargeter aligns, the feet, the control period and the model file. The compiled
model is checked against its spec by a test per robot (tests/test_robot_model.py), so the two cannot drift.

Configurations are stored in MuJoCo's order for every robot: `qpos` = root xyz, root quaternion wxyz, the joints
in `joint_names` order; `qvel` = root linear velocity (world), root angular velocity (body), joint velocities.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

# The 14 humanoid keypoints used by retargeting and MPJPE, the same for every robot (the network's features and the
# paper's Table 3 groups are defined on them); a spec says which body of its robot each one is.
KEYPOINT_NAMES: tuple[str, ...] = (
    "pelvis",
    "torso",
    "left_hip",
    "left_knee",
    "left_ankle",
    "right_hip",
    "right_knee",
    "right_ankle",
    "left_shoulder",
    "left_elbow",
    "left_wrist",
    "right_shoulder",
    "right_elbow",
    "right_wrist",
)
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
# The limb bones the retargeter aligns with the human's: child keypoint -> parent keypoint (parents first).
LIMB_BONES: dict[str, str] = {
    "left_knee": "left_hip",
    "left_ankle": "left_knee",
    "right_knee": "right_hip",
    "right_ankle": "right_knee",
    "left_elbow": "left_shoulder",
    "left_wrist": "left_elbow",
    "right_elbow": "right_shoulder",
    "right_wrist": "right_elbow",
}
# The human body frames whose orientation a robot body follows (a spec's `oriented_bodies` keys).
ORIENTED_FRAMES = ("pelvis", "chest")
# Names of the floating base's seven position coordinates in `qpos` (MuJoCo's order).
ROOT_POSITION_NAMES = ("root_x", "root_y", "root_z", "root_qw", "root_qx", "root_qy", "root_qz")
QPOS_ROOT_POS = slice(0, 3)  # root xyz (m)
QPOS_ROOT_QUAT = slice(3, 7)  # root orientation, quaternion wxyz
QVEL_ROOT_LINEAR = slice(0, 3)  # root linear velocity, world frame
QVEL_ROOT_ANGULAR_BODY = slice(3, 6)  # root angular velocity, body frame
SIDES = ("left", "right")
GRAVITY = 9.81  # m/s^2, as both simulators are set up
BALANCE_LEANS = ("pelvis", "com")


@dataclass(frozen=True, eq=False)
class RobotSpec:
    """One humanoid's facts. There is one instance per robot (vpa_drake.robots); specs compare by identity.

    Attributes:
        name: Model name, also the `robot` field of policy metadata and retargeting checkpoints ("g1_23dof").
        model_file: The MJCF, relative to vpa_drake.paths.models_dir() (MuJoCo and Drake both parse it).
        scene_file: The MJCF on a floor plane, for MuJoCo.
        joint_names: Actuated joints in their order (actuators, policy outputs, qpos after the root).
        position_limits: Joint name -> (lower, upper) (rad), from the reference description.
        effort_limit: Joint name -> torque limit (N*m), from the reference description.
        velocity_limit: Joint name -> speed limit (rad/s), from the reference description.
        kp: Joint name -> PD stiffness (N*m/rad); tau = kp (a - q) - kd qdot.
        kd: Joint name -> PD damping (N*m*s/rad).
        armature: Joint name -> reflected rotor inertia (kg*m^2), written into the model.
        default_pose: Joint name -> standing angle (rad); unlisted joints are 0.
        default_base_height: Root height (m) at which the default pose's soles touch z = 0.
        root_body: The floating base body.
        keypoint_bodies: KEYPOINT_NAMES -> body whose origin the keypoint is.
        human_keypoints: KEYPOINT_NAMES -> the human joint (pose.motion.HUMAN_JOINTS) it follows: the human->robot
            keypoint map of retargeting and of MPJPE-style comparisons.
        limb_bodies: LIMB_BONES child keypoint -> the body the bone is fixed in (the bone-direction cost's body).
        oriented_bodies: ORIENTED_FRAMES -> the body whose orientation follows that human body frame.
        limb_chains: "leg" / "arm" -> per side (left, right) the four joints (a serial chain) that place the limb's
            two distal keypoints (the network's limb stage moves them).
        leg_joints: Joints the IK leaves unsmoothed in time (they carry the feet's ground constraints).
        ankle_joints: Joints with the IK's ankle temporal weight.
        ik_posture_weights: Joint name -> weight (rad^-2) of an IK cost that draws it toward the default pose:
            for joints the 14 keypoints leave unobservable, which would otherwise wander from frame to frame.
        balance_pitch_joints: Joints the stand controller turns with the body's pitch lean (the ankles' pitch).
        balance_roll_joints: Joints it turns with the roll lean (the ankles' roll; () where there is none).
        balance_lean: What the stand controller balances (one of BALANCE_LEANS): "pelvis" (its tilt) or "com"
            (the centre of mass's lean over the feet); see vpa_drake/balance.py.
        balance_gains: The stand controller's gains on the lean, its rate and its integral (balance.BalanceGains).
        mirror_negated: Joint kinds (name without side and "_joint") whose angle changes sign in a left-right mirror
            (rotations about x or z).
        foot_bodies: Side -> foot body (carries the contact spheres).
        sole_spheres: Contact sphere centres in the foot body frame (m), as the model defines them.
        sole_sphere_radius: Their radius (m).
        foot_sole_size: The compliant hydroelastic sole box that replaces the spheres (m, full sizes).
        foot_sole_center: Its centre in the foot body frame (m).
        palm_offset: Where a carried payload sits in each wrist keypoint body's frame (m).
        mass_kg: Total mass of the model (kg).
        self_collision_arms: Bodies of the arms checked against `self_collision_body` by the verdict.
        self_collision_body: Trunk, head and leg bodies the arms must not enter.
        control_rate_hz: Policy / retargeting rate (Hz).
        retarget_weights: The committed retargeting network, relative to models_dir().
    """

    name: str
    model_file: str
    scene_file: str
    joint_names: tuple[str, ...]
    position_limits: Mapping[str, tuple[float, float]]
    effort_limit: Mapping[str, float]
    velocity_limit: Mapping[str, float]
    kp: Mapping[str, float]
    kd: Mapping[str, float]
    armature: Mapping[str, float]
    default_pose: Mapping[str, float]
    default_base_height: float
    root_body: str
    keypoint_bodies: Mapping[str, str]
    human_keypoints: Mapping[str, str]
    limb_bodies: Mapping[str, str]
    oriented_bodies: Mapping[str, str]
    limb_chains: Mapping[str, tuple[tuple[str, ...], tuple[str, ...]]]
    leg_joints: tuple[str, ...]
    ankle_joints: tuple[str, ...]
    ik_posture_weights: Mapping[str, float]
    balance_pitch_joints: tuple[str, ...]
    balance_roll_joints: tuple[str, ...]
    balance_lean: str
    balance_gains: tuple[float, float, float]
    mirror_negated: tuple[str, ...]
    foot_bodies: Mapping[str, str]
    sole_spheres: tuple[tuple[float, float, float], ...]
    sole_sphere_radius: float
    foot_sole_size: tuple[float, float, float]
    foot_sole_center: tuple[float, float, float]
    palm_offset: tuple[float, float, float]
    mass_kg: float
    self_collision_arms: tuple[str, ...]
    self_collision_body: tuple[str, ...]
    control_rate_hz: float
    retarget_weights: str

    def __post_init__(self) -> None:
        joints = set(self.joint_names)
        tables = ("position_limits", "effort_limit", "velocity_limit", "kp", "kd", "armature")
        for table in tables:
            if set(getattr(self, table)) != joints:
                raise ValueError(f"{self.name}: {table} must cover exactly the joints of joint_names")
        named = {
            "default_pose": set(self.default_pose),
            "leg_joints": set(self.leg_joints),
            "ankle_joints": set(self.ankle_joints),
            "ik_posture_weights": set(self.ik_posture_weights),
            "balance joints": {*self.balance_pitch_joints, *self.balance_roll_joints},
            "limb_chains": {j for chains in self.limb_chains.values() for chain in chains for j in chain},
        }
        for what, names in named.items():
            if not names <= joints:
                raise ValueError(f"{self.name}: {what} names joints not in joint_names: {sorted(names - joints)}")
        if self.balance_lean not in BALANCE_LEANS:
            raise ValueError(f"{self.name}: balance_lean must be one of {BALANCE_LEANS}, got {self.balance_lean!r}")
        for what, keys in (
            ("keypoint_bodies", KEYPOINT_NAMES),
            ("human_keypoints", KEYPOINT_NAMES),
            ("limb_bodies", tuple(LIMB_BONES)),
            ("oriented_bodies", ORIENTED_FRAMES),
            ("foot_bodies", SIDES),
        ):
            if tuple(getattr(self, what)) != keys:
                raise ValueError(f"{self.name}: {what} must have the keys {keys} in that order")

    @property
    def num_joints(self) -> int:
        """Number of actuated joints."""
        return len(self.joint_names)

    @property
    def joint_index(self) -> dict[str, int]:
        """Joint name -> its index in joint_names."""
        return {name: i for i, name in enumerate(self.joint_names)}

    @property
    def position_lower(self) -> np.ndarray:
        """Lower position limits in joint_names order (rad). Shape (num_joints,)."""
        return np.array([self.position_limits[n][0] for n in self.joint_names])

    @property
    def position_upper(self) -> np.ndarray:
        """Upper position limits in joint_names order (rad). Shape (num_joints,)."""
        return np.array([self.position_limits[n][1] for n in self.joint_names])

    @property
    def qpos_names(self) -> tuple[str, ...]:
        """Names of a floating-base configuration qpos: ROOT_POSITION_NAMES, then joint_names."""
        return (*ROOT_POSITION_NAMES, *self.joint_names)

    @property
    def qpos_joints(self) -> slice:
        """Joint angles (rad) in qpos, joint_names order."""
        return slice(7, 7 + self.num_joints)

    @property
    def qvel_joints(self) -> slice:
        """Joint velocities (rad/s) in qvel."""
        return slice(6, 6 + self.num_joints)

    @property
    def sole_centre(self) -> tuple[float, float, float]:
        """The sole's centre in the foot body frame (m): the mean of the sphere centres."""
        return tuple(float(sum(c[i] for c in self.sole_spheres) / len(self.sole_spheres)) for i in range(3))

    @property
    def control_period_s(self) -> float:
        """Control period (s)."""
        return 1.0 / self.control_rate_hz

    @property
    def body_weight_n(self) -> float:
        """Weight (N) of the model under GRAVITY."""
        return self.mass_kg * GRAVITY

    def as_vector(self, table: Mapping[str, float], default: float = 0.0) -> np.ndarray:
        """A per-joint table as a vector in joint_names order. Shape (num_joints,)."""
        return np.array([table.get(name, default) for name in self.joint_names])

    def default_qpos(self) -> np.ndarray:
        """Floating-base configuration of the default pose, in qpos_names order. Shape (7 + num_joints,)."""
        return np.concatenate(
            [[0.0, 0.0, self.default_base_height, 1.0, 0.0, 0.0, 0.0], self.as_vector(self.default_pose)]
        )


def by_kind(joint_names: tuple[str, ...], values: Mapping[str, float]) -> dict[str, float]:
    """Expand a table keyed by joint kind (the name without side and "_joint", e.g. "hip_pitch") to every joint."""
    return {name: values[joint_kind(name)] for name in joint_names}


def joint_kind(name: str) -> str:
    """A joint's kind: its name without the side prefix and the "_joint" suffix."""
    return name.removeprefix("left_").removeprefix("right_").removesuffix("_joint")
