"""Project-authored parametric lower body: walking (forward or backward) and standing (optionally squatting).

Joint angles come from published normative gait curves (`gait.yaml`). The legs are posed by forward
kinematics in the sagittal plane; the pelvis is moved so that the loaded stance foot rolls on the ground
without slipping (heel rocker, foot flat, forefoot rocker), i.e. the root trajectory is integrated from
stance-foot contact. Each stance foot is then pinned to one footprint and the leg re-solved by analytic
two-link IK, so stance feet neither slide nor sink and bone lengths stay exact.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib.resources import files

import numpy as np
import yaml

from vpa_drake.actions.body import BodyDims
from vpa_drake.actions.kinematics import smoothstep, two_link_ik
from vpa_drake.errors import InputError

LOWER_MODES = ("walk", "walk_backward", "stand")
SIDES: dict[str, int] = {"left": 1, "right": -1}
FADE = 0.08  # fraction of the cycle over which a swing foot leaves / joins its footprint
LIFT_FIRST = 0.04  # the toe rises this much of the cycle before its footprint lets go horizontally


@dataclass(frozen=True)
class FourierCurve:
    """angle(p) = a0 + sum_n a[n] cos(2 pi n p) + b[n] sin(2 pi n p), in degrees."""

    a0: float
    a: tuple[float, ...]
    b: tuple[float, ...]

    def __call__(self, phase: np.ndarray) -> np.ndarray:
        n = np.arange(1, len(self.a) + 1)
        arg = 2.0 * np.pi * np.multiply.outer(phase, n)
        return self.a0 + np.cos(arg) @ np.array(self.a) + np.sin(arg) @ np.array(self.b)


@dataclass(frozen=True)
class GaitData:
    """The contents of `gait.yaml`."""

    curves: dict[str, FourierCurve]
    toe_off: float
    loading_end: float
    pre_swing_start: float
    natural_stride_hz: float
    stand: dict[str, float]
    squat: dict[str, float]
    sway: float
    half_step_width: float


@lru_cache(maxsize=1)
def gait_data() -> GaitData:
    """Load the packaged gait table."""
    raw = yaml.safe_load(files("vpa_drake.actions").joinpath("gait.yaml").read_text())
    curves = {k: FourierCurve(float(v["a0"]), tuple(v["a"]), tuple(v["b"])) for k, v in raw.pop("curves").items()}
    return GaitData(curves=curves, **raw)


@dataclass(frozen=True)
class LowerParams:
    """How the lower body moves.

    mode: "walk", "walk_backward" (the time-reversed cycle, a good approximation of backward walking:
        Thorstensson 1986; Grasso et al. 1998) or "stand".
    stride_hz: gait cycles per second (walks).
    amplitude: scale of the joint excursions about their mean (walks; larger for faster walking).
    phase0: gait phase of the left leg at t = 0.
    cycle_hz: frequency of the standing task cycle (0 = still); its signal drives squat depth and the
        upper-body keyframe blend.
    squat_depth: 0..1, how far toward the `squat` pose the cycle goes.
    """

    mode: str = "walk"
    stride_hz: float = 0.92
    amplitude: float = 1.0
    phase0: float = 0.0
    cycle_hz: float = 0.0
    squat_depth: float = 0.0

    def __post_init__(self) -> None:
        if self.mode not in LOWER_MODES:
            raise InputError(f"lower-body mode {self.mode!r} unknown; expected one of {LOWER_MODES}")


@dataclass(frozen=True)
class LowerBody:
    """Generated lower body: world positions (T, 3) of hips and leg joints, and the task cycle signal."""

    joints: dict[str, np.ndarray]
    cycle: np.ndarray


def _rot2(phi: np.ndarray, x: float, z: float) -> np.ndarray:
    """Sagittal (x, z) offset rotated by foot pitch phi (toe up positive): (T, 2)."""
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([x * c - z * s, x * s + z * c], -1)


def _stance_weight(phase: np.ndarray, g: GaitData) -> np.ndarray:
    """Share of body weight on a leg at this phase; the two legs' shares sum to 1."""
    up = smoothstep(phase / g.loading_end)
    down = smoothstep((g.toe_off - phase) / (g.toe_off - g.pre_swing_start))
    return np.where(phase < g.pre_swing_start, up, down) * (phase < g.toe_off)


def _pin_weight(phase: np.ndarray, g: GaitData, delay: float = 0.0) -> np.ndarray:
    """1 while the foot is on the ground, fading to 0 after toe-off (+ delay) and back in before heel strike."""
    leave = smoothstep(1.0 - (phase - g.toe_off - delay) / FADE)
    join = smoothstep((phase - (1.0 - FADE)) / FADE)
    return np.where(phase <= g.toe_off, 1.0, np.maximum(leave, join))


def _angles(params: LowerParams, t: np.ndarray, side: int, g: GaitData) -> dict[str, np.ndarray]:
    """Hip, knee and ankle angles (radians) of one leg, and its gait phase."""
    if params.mode == "stand":
        s = 0.5 * (1.0 - np.cos(2.0 * np.pi * params.cycle_hz * t)) * params.squat_depth
        out = {k: np.deg2rad(g.stand[k] + s * (g.squat[k] - g.stand[k])) for k in ("hip", "knee", "ankle")}
        out["phase"] = np.full_like(t, g.loading_end + 0.1)  # loaded, mid-stance: both feet pinned
        return out
    direction = 1.0 if params.mode == "walk" else -1.0
    phase = (params.phase0 + (0.0 if side == 1 else 0.5) + direction * params.stride_hz * t) % 1.0
    out = {}
    for k, curve in g.curves.items():
        out[k] = np.deg2rad(curve.a0 + params.amplitude * (curve(phase) - curve.a0))
    out["phase"] = phase
    return out


def lower_body(dims: BodyDims, params: LowerParams, duration_s: float, fps: float) -> LowerBody:
    """Generate the lower body for `duration_s` seconds, walking along +x (backward: -x) from x = 0."""
    g = gait_data()
    t = np.arange(int(round(duration_s * fps))) / fps
    thigh, shank = dims.length("thigh"), dims.length("shank")
    ah, hb, bf, bh = (dims.length(k) for k in ("ankle_height", "heel_back", "ball_front", "ball_height"))
    hip_z = -dims.length("pelvis_above_hip")

    legs = {}
    for name, side in SIDES.items():
        a = _angles(params, t, side, g)
        shank_angle = a["hip"] - a["knee"]
        knee = thigh * np.stack([np.sin(a["hip"]), -np.cos(a["hip"])], -1)
        ankle = knee + shank * np.stack([np.sin(shank_angle), -np.cos(shank_angle)], -1)
        ankle[:, 1] += hip_z
        phi = shank_angle + a["ankle"]
        legs[name] = {
            "side": side,
            "phase": a["phase"],
            "phi": phi,
            "ankle": ankle,  # relative to the root (x, z)
            "heel": ankle + _rot2(phi, -hb, -ah),
            "ball": ankle + _rot2(phi, bf, bh - ah) - [0.0, bh],  # ground point under the toe_base joint
            "weight": 0.5 * np.ones_like(t) if params.mode == "stand" else _stance_weight(a["phase"], g),
            "pin": np.ones_like(t) if params.mode == "stand" else _pin_weight(a["phase"], g),
            "pin_x": np.ones_like(t) if params.mode == "stand" else _pin_weight(a["phase"], g, LIFT_FIRST),
        }

    # Root trajectory from stance contact: each loaded foot's lowest sole point stays put.
    # Height: the weighted stance legs, lowered where a landing or stance foot would otherwise float.
    root = np.zeros((len(t), 3))
    reach = []
    for leg in legs.values():
        pivot = np.where((leg["phi"] >= 0)[:, None], leg["heel"], leg["ball"])
        prev = np.where((leg["phi"][1:] >= 0)[:, None], leg["heel"][:-1], leg["ball"][:-1])
        w = leg["weight"]
        root[1:, 0] -= np.cumsum(w[1:] * (pivot[1:, 0] - prev[:, 0]))
        root[:, 2] -= w * pivot[:, 1]
        reach.append((leg["pin"], -pivot[:, 1]))
    root[:, 2] -= np.max([pin * np.maximum(root[:, 2] - z, 0.0) for pin, z in reach], axis=0)
    if params.mode == "stand":
        root[:, 1] = 0.5 * g.sway * dims.height * np.sin(2.0 * np.pi * (0.25 * t + params.phase0))
    else:
        phase_l = legs["left"]["phase"]
        root[:, 1] = g.sway * dims.height * np.sin(2.0 * np.pi * (phase_l - g.loading_end / 2))

    joints = {"hips": root}
    for name, leg in legs.items():
        side, phi = leg["side"], leg["phi"]
        hip = root + np.array([0.0, side * dims.length("hip_half_width"), hip_z])
        fk_ankle = root[:, [0, 2]] + leg["ankle"]
        ankle_target = _pinned_ankle(leg, root, fk_ankle, hb, bf, ah, bh)
        target = np.stack(
            [ankle_target[:, 0], np.full_like(t, side * g.half_step_width * dims.height), ankle_target[:, 1]], -1
        )
        hint = np.broadcast_to([1.0, 0.0, 0.0], target.shape)
        knee, ankle = two_link_ik(hip, target, thigh, shank, hint)
        toe = ankle.copy()
        toe[:, [0, 2]] += _rot2(phi, bf, bh - ah)
        joints[f"{name}_up_leg"], joints[f"{name}_leg"] = hip, knee
        joints[f"{name}_foot"], joints[f"{name}_toe_base"] = ankle, toe
    s = 0.5 * (1.0 - np.cos(2.0 * np.pi * params.cycle_hz * t)) if params.mode == "stand" else np.zeros_like(t)
    return LowerBody(joints=joints, cycle=s)


def _pinned_ankle(
    leg: dict, root: np.ndarray, fk_ankle: np.ndarray, hb: float, bf: float, ah: float, bh: float
) -> np.ndarray:
    """Ankle (x, z) of a foot on one fixed footprint per stance, blended with free swing by `pin`.

    The foot turns about its heel while toe-up and about the toe_base joint while heel-up (forefoot rocker),
    so that joint stays exactly still from foot-flat to toe-off.
    """
    phi, pin, w = leg["phi"], leg["pin"], leg["weight"]
    heel_x = root[:, 0] + leg["heel"][:, 0]
    ball_x = root[:, 0] + leg["ball"][:, 0]
    implied = np.where(phi >= 0, heel_x, ball_x - hb - bf)  # heel x of a flat foot on that footprint
    footprint = np.zeros_like(phi)
    on = leg["pin_x"] > 0
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
    for start, stop in zip(edges[::2], edges[1::2], strict=False):
        weights = w[start:stop] + 1e-6
        footprint[start:stop] = np.sum(weights * implied[start:stop]) / np.sum(weights)
    heel_pivot = np.stack([footprint, np.zeros_like(phi)], -1) + _rot2(phi, hb, ah)
    ball_pivot = np.stack([footprint + hb + bf, np.full_like(phi, bh)], -1) + _rot2(phi, -bf, ah - bh)
    pinned = np.where((phi >= 0)[:, None], heel_pivot, ball_pivot)
    return fk_ankle + np.stack([leg["pin_x"], pin], -1) * (pinned - fk_ankle)
