"""Project-authored upper body on top of a lower body: trunk lean and twist, task arm postures, arm swing.

The trunk is a chain of rigid offsets (`body.TRUNK_OFFSETS`) rotated by heading, lean and twist; a held
arm reaches a wrist target by analytic two-link IK; a free arm swings with the opposite thigh. Every bone
is built from its length and a direction, so lengths are exact whatever the lower body does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d

from vpa_drake.actions.body import BodyDims
from vpa_drake.actions.kinematics import apply, rot_x, rot_y, rot_z, two_link_ik
from vpa_drake.errors import InputError

ARM_MODES = ("swing", "hold")


@dataclass(frozen=True)
class ArmSpec:
    """One arm's task. Vectors are in the trunk frame (x forward, y toward this arm's side, z up).

    mode: "hold" reaches `hand`; "swing" swings freely with the opposite leg.
    hand: wrist target relative to the shoulder joint, in arm lengths (shoulder to wrist, elbow straight).
    hand_b: second wrist target, blended in by the standing task cycle (0..1); None = no blend.
    elbow: direction the elbow bends toward.
    wave: amplitude (arm lengths) of a sinusoidal wrist motion at `wave_hz` (flag waving, sweeping).
    swing_gain: free-arm shoulder flexion per unit of opposite hip flexion.
    flex_deg, abduct_deg, elbow_deg: free-arm mean shoulder flexion, abduction and elbow flexion.
    """

    mode: str = "swing"
    hand: tuple[float, float, float] = (0.0, 0.0, -1.0)
    hand_b: tuple[float, float, float] | None = None
    elbow: tuple[float, float, float] = (-1.0, 0.3, -0.3)
    wave: tuple[float, float, float] = (0.0, 0.0, 0.0)
    wave_hz: float = 0.0
    swing_gain: float = 0.8
    flex_deg: float = 3.0
    abduct_deg: float = 6.0
    elbow_deg: float = 18.0

    def __post_init__(self) -> None:
        if self.mode not in ARM_MODES:
            raise InputError(f"arm mode {self.mode!r} unknown; expected one of {ARM_MODES}")


@dataclass(frozen=True)
class Posture:
    """An upper-body task posture.

    lean_deg: forward trunk lean (negative: leaning back); lean_b_deg: lean at the top of the task cycle.
    side_lean_deg: lateral trunk lean away from the load side (counterbalance).
    twist_deg: thorax counter-rotation amplitude against the pelvis while walking.
    load: the arm on the load side; other: the opposite arm (ignored when the load is carried with both).
    """

    load: ArmSpec
    other: ArmSpec
    lean_deg: float = 2.0
    lean_b_deg: float | None = None
    side_lean_deg: float = 0.0
    twist_deg: float = 4.0


@dataclass(frozen=True)
class UpperParams:
    """Per-trial upper-body parameters."""

    load_side: str  # "left", "right" or "both"
    lean_offset_deg: float = 0.0
    hand_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    wave_phase: float = 0.0


SIDE_SIGN: dict[str, int] = {"left": 1, "right": -1}


def heading(joints: dict[str, np.ndarray], fps: float) -> np.ndarray:
    """Facing direction (radians about z) from the hip joints, unwrapped and smoothed over 0.1 s."""
    lateral = joints["left_up_leg"] - joints["right_up_leg"]
    psi = np.unwrap(np.arctan2(-lateral[:, 0], lateral[:, 1]))
    return gaussian_filter1d(psi, sigma=max(0.1 * fps, 1e-3), mode="nearest")


def _thigh_flexion(joints: dict[str, np.ndarray], side: str, psi: np.ndarray) -> np.ndarray:
    """Thigh inclination from vertical in the walking plane (radians, + forward)."""
    d = joints[f"{side}_leg"] - joints[f"{side}_up_leg"]
    forward = d[:, 0] * np.cos(psi) + d[:, 1] * np.sin(psi)
    return np.arctan2(forward, -d[:, 2])


def _swing_arm(
    shoulder: np.ndarray, rot: np.ndarray, spec: ArmSpec, sign: int, drive: np.ndarray, dims: BodyDims
) -> tuple[np.ndarray, np.ndarray]:
    """Elbow and wrist of a freely swinging arm; `drive` is the opposite thigh's flexion (radians)."""
    flex = np.deg2rad(spec.flex_deg) + spec.swing_gain * (drive - drive.mean())
    abd = np.deg2rad(spec.abduct_deg)
    upper = np.stack(
        [np.sin(flex) * np.cos(abd), np.full_like(flex, sign * np.sin(abd)), -np.cos(flex) * np.cos(abd)], -1
    )
    bend = np.deg2rad(spec.elbow_deg) + 0.5 * np.maximum(flex - np.deg2rad(spec.flex_deg), 0.0)
    fwd = np.array([1.0, 0.0, 0.0]) - upper[:, :1] * upper
    fwd /= np.linalg.norm(fwd, axis=-1, keepdims=True)
    fore = np.cos(bend)[:, None] * upper + np.sin(bend)[:, None] * fwd
    elbow = shoulder + dims.length("upper_arm") * apply(rot, upper)
    return elbow, elbow + dims.length("forearm") * apply(rot, fore)


def _held_arm(
    shoulder: np.ndarray,
    rot: np.ndarray,
    spec: ArmSpec,
    sign: int,
    cycle: np.ndarray,
    t: np.ndarray,
    params: UpperParams,
    dims: BodyDims,
) -> tuple[np.ndarray, np.ndarray]:
    """Elbow and wrist of an arm holding a load: IK to the (blended, waving) wrist target."""
    hand = np.asarray(spec.hand) + np.asarray(params.hand_offset)
    target = np.broadcast_to(hand, (len(t), 3)).copy()
    if spec.hand_b is not None:
        target += cycle[:, None] * (np.asarray(spec.hand_b) - np.asarray(spec.hand))
    target += np.multiply.outer(np.sin(2.0 * np.pi * spec.wave_hz * t + params.wave_phase), spec.wave)
    mirror = np.array([1.0, sign, 1.0])
    wrist_goal = shoulder + dims.arm_length * apply(rot, target * mirror)
    hint = apply(rot, np.asarray(spec.elbow) * mirror)
    return two_link_ik(shoulder, wrist_goal, dims.length("upper_arm"), dims.length("forearm"), hint)


def upper_body(
    lower: dict[str, np.ndarray],
    cycle: np.ndarray,
    fps: float,
    dims: BodyDims,
    posture: Posture,
    params: UpperParams,
) -> dict[str, np.ndarray]:
    """Trunk, head and arm joints (world, (T, 3) each) for a lower body given as joint trajectories."""
    t = np.arange(len(cycle)) / fps
    psi = heading(lower, fps)
    hips = lower["hips"]
    lean = posture.lean_deg + params.lean_offset_deg
    if posture.lean_b_deg is not None:
        lean = lean + cycle * (posture.lean_b_deg - posture.lean_deg)
    lean = np.deg2rad(np.broadcast_to(lean, t.shape))
    roll = np.deg2rad(posture.side_lean_deg * SIDE_SIGN.get(params.load_side, 0)) * np.ones_like(t)
    thigh = {s: _thigh_flexion(lower, s, psi) for s in SIDE_SIGN}
    twist = np.deg2rad(posture.twist_deg) * np.tanh(2.0 * (thigh["right"] - thigh["left"]))

    def frame(share: float) -> np.ndarray:
        return rot_z(psi) @ rot_y(share * lean) @ rot_x(share * roll) @ rot_z(share * twist)

    low, mid, top = frame(0.35), frame(0.7), frame(1.0)
    out = {"spine": hips + apply(low, dims.offset("spine"))}
    out["thorax"] = out["spine"] + apply(mid, dims.offset("thorax"))
    out["neck"] = out["thorax"] + apply(top, dims.offset("neck"))
    out["head"] = out["neck"] + apply(top, dims.offset("head"))
    for side, sign in SIDE_SIGN.items():
        girdle = out["thorax"] + apply(top, dims.offset("shoulder", sign))
        shoulder = girdle + apply(top, dims.offset("arm", sign))
        loaded = params.load_side in (side, "both")
        spec = posture.load if loaded else posture.other
        if spec.mode == "hold":
            elbow, wrist = _held_arm(shoulder, top, spec, sign, cycle, t, params, dims)
        else:
            opposite = "right" if side == "left" else "left"
            elbow, wrist = _swing_arm(shoulder, top, spec, sign, thigh[opposite], dims)
        out[f"{side}_shoulder"], out[f"{side}_arm"] = girdle, shoulder
        out[f"{side}_forearm"], out[f"{side}_hand"] = elbow, wrist
    return out
