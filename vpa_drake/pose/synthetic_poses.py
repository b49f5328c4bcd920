"""Procedurally composed human poses on the 21-joint skeleton, for poses the mocap lacks (sitting, kneeling,
squatting, bending, reaching, arms raised).

A pose = a real mocap torso (a "donor" frame: hips, spine, thorax, neck, head, clavicles, shoulder and hip
joints, with that clip's limb lengths) + a trunk rotation about the hips + limbs placed by forward
kinematics from joint angles drawn from the ranges of a body-pose family (`BODY_POSES`, `LEG_POSES`,
`ARM_POSES`, degrees, uniform). A window either holds one pose or moves smoothly between two poses of the
same family, so the temporal lifter sees both still images and motion. Output frame: x forward, y left,
z up, hips at the origin (yaw, mirroring and cameras are added by the training sampler).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vpa_drake.pose.motion import JOINT_INDEX

Ranges = dict[str, tuple[float, float]]

# Leg angles in the upright body frame: hip flexion (thigh forward from hanging), abduction (outward),
# internal rotation of the thigh, knee flexion, ankle (toe below the shin's normal, 25 = neutral stance).
LEG_POSES: dict[str, Ranges] = {
    "stand": {"hip": (-25, 40), "abduct": (-8, 20), "rot": (-25, 35), "knee": (0, 45), "ankle": (5, 45)},
    "sit": {"hip": (65, 115), "abduct": (-5, 30), "rot": (-30, 30), "knee": (55, 130), "ankle": (0, 50)},
    "kneel": {"hip": (-15, 50), "abduct": (-5, 25), "rot": (-20, 30), "knee": (80, 155), "ankle": (0, 80)},
    "squat": {"hip": (60, 130), "abduct": (0, 40), "rot": (-20, 40), "knee": (70, 150), "ankle": (-10, 40)},
    "step": {"hip": (20, 100), "abduct": (-5, 25), "rot": (-20, 30), "knee": (15, 110), "ankle": (0, 50)},
    "free": {"hip": (-30, 130), "abduct": (-10, 45), "rot": (-40, 40), "knee": (0, 150), "ankle": (-10, 70)},
}
# Arm angles in the trunk frame: elevation of the upper arm (0 hanging, 180 overhead), its azimuth
# (0 out to the side, 90 forward, above 90 across the body, below 0 behind), humeral rotation, elbow flexion.
ARM_POSES: dict[str, Ranges] = {
    "hang": {"elev": (0, 35), "azim": (-30, 100), "rot": (-30, 60), "elbow": (0, 50)},
    "reach": {"elev": (40, 120), "azim": (20, 110), "rot": (-40, 60), "elbow": (0, 70)},
    "raise": {"elev": (110, 180), "azim": (-30, 110), "rot": (-60, 60), "elbow": (0, 100)},
    "lap": {"elev": (10, 70), "azim": (60, 115), "rot": (-30, 60), "elbow": (40, 130)},
    "free": {"elev": (0, 180), "azim": (-60, 120), "rot": (-60, 80), "elbow": (0, 150)},
}
ARM_WEIGHTS: dict[str, float] = {"hang": 0.25, "reach": 0.2, "raise": 0.15, "lap": 0.15, "free": 0.25}


@dataclass(frozen=True)
class BodyPose:
    """A body-pose family: trunk ranges (forward pitch, side lean, twist about the hips), the two legs'
    families (assigned to left/right at random) and how often it is drawn."""

    trunk: Ranges
    legs: tuple[str, str]
    weight: float


BODY_POSES: dict[str, BodyPose] = {
    "stand": BodyPose({"pitch": (-10, 20), "side": (-10, 10), "twist": (-30, 30)}, ("stand", "stand"), 0.1),
    "sit": BodyPose({"pitch": (-20, 35), "side": (-10, 10), "twist": (-25, 25)}, ("sit", "sit"), 0.2),
    "kneel": BodyPose({"pitch": (-10, 40), "side": (-10, 10), "twist": (-25, 25)}, ("kneel", "kneel"), 0.1),
    "half_kneel": BodyPose({"pitch": (-10, 35), "side": (-10, 10), "twist": (-25, 25)}, ("kneel", "step"), 0.1),
    "squat": BodyPose({"pitch": (10, 60), "side": (-10, 10), "twist": (-25, 25)}, ("squat", "squat"), 0.15),
    "bend": BodyPose({"pitch": (30, 100), "side": (-15, 15), "twist": (-30, 30)}, ("stand", "stand"), 0.1),
    "lunge": BodyPose({"pitch": (-10, 30), "side": (-10, 10), "twist": (-30, 30)}, ("step", "stand"), 0.1),
    "free": BodyPose({"pitch": (-20, 90), "side": (-20, 20), "twist": (-40, 40)}, ("free", "free"), 0.15),
}

TORSO: tuple[str, ...] = ("hips", "left_up_leg", "right_up_leg")  # kept upright; the rest turns with the trunk
UPPER: tuple[str, ...] = (
    "spine", "thorax", "neck", "head", "left_shoulder", "left_arm", "right_shoulder", "right_arm",
)  # fmt: skip
# Limb bones (parent, child) whose lengths come from the donor's clip, averaged left/right.
LIMB_LENGTHS: tuple[tuple[str, str], ...] = (
    ("up_leg", "leg"),
    ("leg", "foot"),
    ("foot", "toe_base"),
    ("arm", "forearm"),
    ("forearm", "hand"),
)
SIDES: tuple[tuple[str, float], ...] = (("left", 1.0), ("right", -1.0))
FORWARD, LEFT, UP = np.eye(3)
MAX_DONOR_LEAN_DEG = 20.0  # donor frames whose neck leans further from the vertical are not used


@dataclass(frozen=True)
class Donors:
    """Upright mocap torsos in the body frame (N, 21, 3; only TORSO and UPPER joints meaningful) and the
    limb lengths of their clips (N, len(LIMB_LENGTHS))."""

    torsos: np.ndarray
    limbs: np.ndarray


def body_frame(joints: np.ndarray) -> np.ndarray:
    """Rotations (T, 3, 3) whose rows are the body's forward, left and up axes (z-up world)."""
    left = joints[:, JOINT_INDEX["left_up_leg"]] - joints[:, JOINT_INDEX["right_up_leg"]]
    left[:, 2] = 0.0
    left /= np.maximum(np.linalg.norm(left, axis=-1, keepdims=True), 1e-9)
    up = np.broadcast_to(UP, left.shape)
    return np.stack([np.cross(left, up), left, up], axis=1)


def make_donors(clips: list[np.ndarray], per_clip: int, rng: np.random.Generator) -> Donors:
    """Up to `per_clip` upright frames of every clip, canonicalized (hips at the origin, facing +x)."""
    torsos, limbs = [], []
    for clip in clips:
        neck = clip[:, JOINT_INDEX["neck"]] - clip[:, JOINT_INDEX["hips"]]
        lean = np.degrees(np.arccos(np.clip(neck[:, 2] / np.maximum(np.linalg.norm(neck, axis=-1), 1e-9), -1, 1)))
        upright = np.flatnonzero(lean < MAX_DONOR_LEAN_DEG)
        if len(upright) == 0:
            continue
        frames = clip[rng.choice(upright, size=min(per_clip, len(upright)), replace=False)]
        centred = frames - frames[:, JOINT_INDEX["hips"], None]
        torsos.append(np.einsum("tij,tkj->tki", body_frame(frames), centred))
        lengths = [
            np.median(np.linalg.norm(clip[:, JOINT_INDEX[f"{s}_{c}"]] - clip[:, JOINT_INDEX[f"{s}_{p}"]], axis=-1))
            for p, c in LIMB_LENGTHS
            for s, _ in SIDES
        ]
        limbs.append(np.repeat(np.reshape(lengths, (1, -1, 2)).mean(-1), len(frames), axis=0))
    return Donors(np.concatenate(torsos), np.concatenate(limbs))


def rotate(axis: np.ndarray, angle: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """`vector` (N, 3) turned about unit `axis` (N, 3) by `angle` (N,) radians (Rodrigues)."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return vector * c + np.cross(axis, vector) * s + axis * (axis * vector).sum(-1, keepdims=True) * (1 - c)


def _draw(table: list[Ranges], family: np.ndarray, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Angles (radians) per sample, each uniform in the ranges of that sample's family (`family` indexes `table`)."""
    keys = list(table[0])
    lo, hi = np.radians(np.array([[ranges[k] for k in keys] for ranges in table])).transpose(2, 0, 1)
    values = rng.uniform(lo[family], hi[family])
    return {k: values[:, i] for i, k in enumerate(keys)}


def _families(weights: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """`count` family indices drawn with probabilities proportional to `weights`."""
    return rng.choice(len(weights), size=count, p=weights / weights.sum())


def _params(bodies: np.ndarray, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """One set of angles per sample (radians), keyed 'trunk.pitch', 'left_leg.hip', 'right_arm.elbow', ...;
    `bodies` indexes BODY_POSES."""
    count = len(bodies)
    body_poses, leg_names, arm_weights = (
        list(BODY_POSES.values()),
        list(LEG_POSES),
        np.array(list(ARM_WEIGHTS.values())),
    )
    legs = np.array([[leg_names.index(leg) for leg in body.legs] for body in body_poses])[bodies]
    swap = rng.random(count) < 0.5
    legs[swap] = legs[swap, ::-1]
    first, second = _families(arm_weights, count, rng), _families(arm_weights, count, rng)
    arms = np.stack([first, np.where(rng.random(count) < 0.5, first, second)], axis=1)
    groups = {
        "trunk": ([b.trunk for b in body_poses], bodies),
        "left_leg": (list(LEG_POSES.values()), legs[:, 0]),
        "right_leg": (list(LEG_POSES.values()), legs[:, 1]),
        "left_arm": (list(ARM_POSES.values()), arms[:, 0]),
        "right_arm": (list(ARM_POSES.values()), arms[:, 1]),
    }
    return {
        f"{group}.{k}": v for group, (table, family) in groups.items() for k, v in _draw(table, family, rng).items()
    }


def _leg(hip: np.ndarray, lengths: np.ndarray, p: dict[str, np.ndarray], side: float) -> tuple[np.ndarray, ...]:
    """Knee, ankle, toe (N, 3) from the hip joint, thigh/shank/foot lengths (N, 3) and the angles."""
    hf = p["hip"][:, None]
    thigh = -UP * np.cos(hf) + FORWARD * np.sin(hf)
    front = FORWARD * np.cos(hf) + UP * np.sin(hf)
    ab = p["abduct"][:, None]
    thigh = thigh * np.cos(ab) + side * LEFT * np.sin(ab)
    front = rotate(thigh, side * p["rot"], front)
    kn = p["knee"][:, None]
    shank = thigh * np.cos(kn) - front * np.sin(kn)
    shin = front * np.cos(kn) + thigh * np.sin(kn)
    an = p["ankle"][:, None]
    toe = shin * np.cos(an) + shank * np.sin(an)
    knee = hip + lengths[:, :1] * thigh
    ankle = knee + lengths[:, 1:2] * shank
    return knee, ankle, ankle + lengths[:, 2:3] * toe


def _arm(lengths: np.ndarray, p: dict[str, np.ndarray], side: float) -> tuple[np.ndarray, np.ndarray]:
    """Elbow and wrist offsets (N, 3) from the shoulder joint in the trunk frame."""
    az = p["azim"][:, None]
    out = side * LEFT * np.cos(az) + FORWARD * np.sin(az)
    axis = np.cross(-UP, out)
    upper = rotate(axis, p["elev"], np.broadcast_to(-UP, out.shape))
    anterior = rotate(upper, p["rot"], rotate(axis, p["elev"], np.broadcast_to(FORWARD, out.shape)))
    el = p["elbow"][:, None]
    forearm = upper * np.cos(el) + anterior * np.sin(el)
    elbow = lengths[:, :1] * upper
    return elbow, elbow + lengths[:, 1:2] * forearm


def trunk_rotation(p: dict[str, np.ndarray]) -> np.ndarray:
    """Rotations (N, 3, 3): twist about up, then side lean about forward, then forward pitch about left."""
    n = len(p["pitch"])

    def about(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
        return np.stack(
            [rotate(np.broadcast_to(axis, (n, 3)), angle, np.broadcast_to(e, (n, 3))) for e in np.eye(3)], -1
        )

    return about(LEFT, p["pitch"]) @ about(FORWARD, p["side"]) @ about(UP, p["twist"])


def compose(torsos: np.ndarray, limbs: np.ndarray, params: dict[str, np.ndarray]) -> np.ndarray:
    """Joints (N, 21, 3) from donor torsos (N, 21, 3), limb lengths (N, 5) and angles (see `_params`)."""
    group = {g: {k.split(".")[1]: v for k, v in params.items() if k.startswith(g + ".")}
             for g in ("trunk", "left_leg", "right_leg", "left_arm", "right_arm")}  # fmt: skip
    out = torsos.copy()
    rotation = trunk_rotation(group["trunk"])
    upper = [JOINT_INDEX[n] for n in UPPER]
    out[:, upper] = np.einsum("nij,nkj->nki", rotation, torsos[:, upper])
    for side, sign in SIDES:
        knee, ankle, toe = _leg(out[:, JOINT_INDEX[f"{side}_up_leg"]], limbs[:, :3], group[f"{side}_leg"], sign)
        (
            out[:, JOINT_INDEX[f"{side}_leg"]],
            out[:, JOINT_INDEX[f"{side}_foot"]],
            out[:, JOINT_INDEX[f"{side}_toe_base"]],
        ) = knee, ankle, toe
        elbow, wrist = _arm(limbs[:, 3:], group[f"{side}_arm"], sign)
        shoulder = out[:, JOINT_INDEX[f"{side}_arm"]]
        out[:, JOINT_INDEX[f"{side}_forearm"]] = shoulder + np.einsum("nij,nj->ni", rotation, elbow)
        out[:, JOINT_INDEX[f"{side}_hand"]] = shoulder + np.einsum("nij,nj->ni", rotation, wrist)
    return out


def synthetic_windows(
    donors: Donors, batch: int, window: int, moving_fraction: float, rng: np.random.Generator
) -> np.ndarray:
    """Windows (batch, window, 21, 3) of composed poses: still, or (`moving_fraction`) a smooth move
    between two poses of one family, covering a random part of the move within the window."""
    bodies = _families(np.array([b.weight for b in BODY_POSES.values()]), batch, rng)
    start, end = _params(bodies, rng), _params(bodies, rng)
    moving = rng.random(batch) < moving_fraction
    span = np.where(moving, rng.uniform(0.2, 1.0, batch), 0.0)
    offset = rng.uniform(0.0, 1.0 - span)
    s = offset[:, None] + span[:, None] * np.linspace(0.0, 1.0, window)[None]  # (batch, window)
    s = s * s * (3 - 2 * s)
    params = {k: (start[k][:, None] + (end[k] - start[k])[:, None] * s).reshape(-1) for k in start}
    pick = rng.integers(0, len(donors.torsos), batch)
    torsos = np.repeat(donors.torsos[pick], window, axis=0)
    limbs = np.repeat(donors.limbs[pick], window, axis=0)
    return compose(torsos, limbs, params).reshape(batch, window, -1, 3)
