"""What "in contact" and "in stance" mean, and the support geometry built on them: one definition for every user.

Two rules, because there are two kinds of data, and every module takes its rule from here:
- A *simulated* foot (Drake, MuJoCo: the verdict, the env's robot side, the notebooks) is in contact when it is
  **loaded**: its normal force exceeds `LOADED_FRACTION` of body weight. Height and speed do not enter, so a
  foot that slides while it carries weight counts as in contact (and its slide is measured, and penalised).
- A *motion* (a retargeted reference, a human clip) has no forces: a foot is in **stance** when it is low and slow
  (`KinematicStance`: height above the ground and horizontal speed, smoothed; phases shorter than a minimum
  merged away). The robot's references use `ROBOT_SOLE` on the G1's lowest sole sphere (the point that touches
  the ground: a foot rolling over heel or toe keeps it still), human clips `HUMAN_FOOT` (ankle and toe joints).
  Retargeting pins these feet, the env rewards the robot for matching them and `vpa eval-retarget` measures
  their drift.
Slip is the motion of the point that touches the ground, the lowest sole sphere, not of the foot as a whole: a
foot that rolls from heel to toe moves its centre by centimetres without slipping.
One rule must differ: foot planting of monocular video (`pose/contacts.py`) picks the *slower* of two low feet,
because a video's stance feet slide at 0.3-0.7 m/s before planting, so no speed threshold can find them.

Support geometry: the support polygon is the convex hull of the contact points that carry load (each above
`POINT_LOAD_N`). It can have no area (one or two loaded spheres: the foot rests on an edge or a corner); then
`support_margin` is minus the distance to the segment or point, so a point on it has margin 0, and figures that
summarise the CoP margin take only the samples whose polygon has an area (`has_area`), with the share of
edge/point support reported beside them, never a constant artefact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SIDES = ("left", "right")

# A simulated foot is in contact above this share of the robot's weight (about 17 N for the G1): above the few
# newtons of a foot brushing the ground, far below the half body weight each foot carries in double support.
LOADED_FRACTION = 0.05
# Contact and swing phases of a simulated foot shorter than this (s) are merged away (one-sample flicker).
MIN_LOADED_PHASE_S = 0.04
# A contact point counts toward the support polygon above this normal force (N).
POINT_LOAD_N = 1.0
# Collinearity tolerance of a support polygon (m^2 of twice its area): below it, the polygon is a segment.
AREA_EPSILON_M2 = 1e-8


def runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs of True in a (T,) bool array as (first, last + 1) index pairs."""
    padded = np.concatenate([[False], np.asarray(flags, bool), [False]])
    edges = np.flatnonzero(np.diff(padded.astype(int)))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=False))


def merge_short_phases(flags: np.ndarray, min_samples: int) -> np.ndarray:
    """(T,) or (T, K) bool with runs (of True and of False) shorter than `min_samples` flipped, shortest first.

    Interior runs only: a phase cut by the start or end of the record is kept however short.
    """
    flags = np.array(flags, dtype=bool, copy=True)
    if flags.ndim == 2:
        return np.stack([merge_short_phases(flags[:, k], min_samples) for k in range(flags.shape[1])], axis=1)
    if min_samples <= 1:
        return flags
    while True:
        edges = np.flatnonzero(np.diff(flags.astype(int))) + 1
        bounds = np.concatenate([[0], edges, [len(flags)]])
        interior = [
            (a, b)
            for a, b in zip(bounds[:-1], bounds[1:], strict=False)
            if a > 0 and b < len(flags) and b - a < min_samples
        ]
        if not interior:
            return flags
        a, b = min(interior, key=lambda r: r[1] - r[0])
        flags[a:b] = ~flags[a]


def loaded_now(force_n, weight_n: float):
    """Each simulated foot carries more than LOADED_FRACTION of `weight_n` (numpy or torch, elementwise): the
    rule at one instant, as the env applies it every control step."""
    return force_n > LOADED_FRACTION * weight_n


def loaded(force_n: np.ndarray, weight_n: float, sample_dt_s: float) -> np.ndarray:
    """(T, 2) bool: each simulated foot (left, right) is loaded (`loaded_now`) over a logged run.

    force_n: (T, 2) normal force per foot, sampled every `sample_dt_s`; phases shorter than MIN_LOADED_PHASE_S are
    merged away.
    """
    flags = loaded_now(np.asarray(force_n, float), weight_n)
    return merge_short_phases(flags, int(round(MIN_LOADED_PHASE_S / sample_dt_s)))


@dataclass(frozen=True)
class KinematicStance:
    """When a foot of a motion (no forces) is in stance: low and slow.

    Attributes:
        height_m: The foot point's height above the ground below which the foot can be in stance.
        speed_mps: Horizontal speed below which it is.
        smooth_s: Window of the moving average on the speed before the threshold.
        min_phase_s: Stance and swing phases shorter than this are merged away.
    """

    height_m: float
    speed_mps: float
    smooth_s: float = 0.05
    min_phase_s: float = 0.06


# The G1's references: the lowest sole sphere within 2 cm of the ground (a flat foot is at 0) and slower than
# 0.2 m/s (4 mm per frame at 50 fps; a swing foot moves at 1-4 m/s).
ROBOT_SOLE = KinematicStance(height_m=0.02, speed_mps=0.2)
# Human clips: the lower of the ankle and toe joints within 5 cm of its own stance level (the clip's ground) and the
# foot slower than 0.5 m/s at human scale (a swing foot moves at 2-5 m/s). At 0.3 m/s a landing foot was taken for
# stance two or three frames late, and the retargeted G1 foot slid 8-11 mm on touching down; at 0.5, 2-4 mm.
HUMAN_FOOT = KinematicStance(height_m=0.05, speed_mps=0.5)


def kinematic_stance(height_m: np.ndarray, speed_mps: np.ndarray, fps: float, rule: KinematicStance) -> np.ndarray:
    """(T, 2) bool stance of each foot of a motion from its height above the ground (T, 2) and horizontal speed
    (T, 2) at `fps`, by `rule`."""
    height_m, speed = np.asarray(height_m, float), np.asarray(speed_mps, float)
    if len(height_m) < 2:
        return height_m < rule.height_m
    window = min(len(speed), max(1, int(round(rule.smooth_s * fps))))
    speed = np.stack([np.convolve(speed[:, k], np.ones(window) / window, mode="same") for k in range(2)], axis=1)
    flags = (height_m < rule.height_m) & (speed < rule.speed_mps)
    return merge_short_phases(flags, int(round(rule.min_phase_s * fps)))


def lowest_point_motion(sphere_centres: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Height (T, 2) of each foot's lowest sole point above z = 0, and that point's horizontal displacement since
    the previous sample (T, 2, 2; zero at the first): the same sphere's move, so a foot rolling from one sphere to
    another does not count. sphere_centres: (T, 2, S, 3) world centres of the sole spheres of both feet."""
    from vpa_drake.robot import SOLE_SPHERE_RADIUS

    centres = np.asarray(sphere_centres, float)
    lowest = centres[..., 2].argmin(axis=2)  # (T, 2)
    height = np.take_along_axis(centres[..., 2], lowest[..., None], axis=2)[..., 0] - SOLE_SPHERE_RADIUS
    moves = np.zeros(centres.shape[:2] + (2,))
    if len(centres) > 1:
        now = np.take_along_axis(centres[1:, ..., :2], lowest[1:, :, None, None], axis=2)[:, :, 0]
        before = np.take_along_axis(centres[:-1, ..., :2], lowest[1:, :, None, None], axis=2)[:, :, 0]
        moves[1:] = now - before
    return height, moves


@dataclass(frozen=True)
class StancePhase:
    """One stance phase of one foot: sample range and what the foot did meanwhile.

    Attributes:
        side: "left" or "right".
        start, stop: Sample indices [start, stop).
        slip_m: Largest horizontal distance the ground-contact point travelled from where the phase began.
        yaw_slip_rad: Largest heading change from the first sample.
    """

    side: str
    start: int
    stop: int
    slip_m: float
    yaw_slip_rad: float


def stance_phases(stance: np.ndarray, point_moves: np.ndarray, foot_yaw: np.ndarray | None = None) -> list[StancePhase]:
    """Every stance phase of both feet with its slip. stance (T, 2) bool; point_moves (T, 2, 2): each foot's contact
    point displacement since the previous sample (`lowest_point_motion`); foot_yaw (T, 2)."""
    out = []
    for k, side in enumerate(SIDES):
        for a, b in runs(stance[:, k]):
            travelled = np.cumsum(point_moves[a + 1 : b, k], axis=0)
            slip = float(np.linalg.norm(travelled, axis=-1).max()) if len(travelled) else 0.0
            yaw = 0.0
            if foot_yaw is not None:
                turn = np.angle(np.exp(1j * (foot_yaw[a:b, k] - foot_yaw[a, k])))
                yaw = float(np.abs(turn).max())
            out.append(StancePhase(side, a, b, slip, yaw))
    return out


# ----- support geometry (numpy; the Drake and MuJoCo monitors and the analysis share it) -----


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z component of the cross product of 2D vectors (broadcasts)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def convex_hull(points: np.ndarray) -> np.ndarray:
    """2D convex hull, counter-clockwise (Andrew's monotone chain). points: (N, 2) -> (H, 2).

    Collinear input gives its two end points; a single point itself.
    """
    pts = np.unique(np.asarray(points, dtype=float).reshape(-1, 2), axis=0)
    if len(pts) < 3:
        return pts

    def half(sequence: np.ndarray) -> list:
        chain: list = []
        for p in sequence:
            while len(chain) >= 2 and cross2(chain[-1] - chain[-2], p - chain[-2]) <= AREA_EPSILON_M2:
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(pts[::-1])
    hull = np.array(lower[:-1] + upper[:-1])
    return hull if len(hull) >= 3 else np.array([pts[0], pts[-1]])


def has_area(hull: np.ndarray) -> bool:
    """Whether a hull (H, 2) from `convex_hull` is a polygon with an area (not a point or a segment)."""
    return len(hull) >= 3


def support_margin(point: np.ndarray, hull: np.ndarray) -> float:
    """Signed distance (m) from `point` to the support polygon `hull` (positive inside); NaN without a hull.

    A polygon with an area: distance to its boundary, positive inside. A segment or a point (no area): minus the
    distance to it, so a point on it scores 0 (it is at the edge: the support resists no moment across it).
    """
    hull = np.asarray(hull, float).reshape(-1, 2)
    point = np.asarray(point, float)
    if len(hull) == 0 or not np.isfinite(point).all():
        return float("nan")
    if len(hull) == 1:
        return -float(np.linalg.norm(point - hull[0]))
    edges = np.roll(hull, -1, axis=0) - hull
    rel = point - hull
    t = np.clip(np.einsum("ij,ij->i", rel, edges) / np.einsum("ij,ij->i", edges, edges), 0.0, 1.0)
    distance = float(np.min(np.linalg.norm(rel - t[:, None] * edges, axis=1)))
    inside = has_area(hull) and bool(np.all(cross2(edges, rel) >= 0))
    return distance if inside else -distance


def polygon_vertices(polygon: np.ndarray) -> np.ndarray:
    """The finite rows of one NaN-padded support polygon (V, 2) -> (H, 2)."""
    polygon = np.asarray(polygon, float)
    return polygon[np.isfinite(polygon).all(axis=1)]


def polygon_margins(points: np.ndarray, polygons: np.ndarray) -> np.ndarray:
    """Signed distance (m, positive inside) of each point (T, 2) to its support polygon (T, V, 2); NaN without one."""
    return np.array([support_margin(p, polygon_vertices(poly)) for p, poly in zip(points, polygons, strict=False)])


def polygon_has_area(polygons: np.ndarray) -> np.ndarray:
    """(T,) bool: each logged support polygon (T, V, 2, NaN-padded) has an area."""
    return np.isfinite(np.asarray(polygons, float)).all(axis=-1).sum(axis=-1) >= 3


def centre_of_pressure(points: np.ndarray, forces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(CoP (2,), support hull (H, 2)) of the loaded contact points (N, 2) with their normal forces (N,): the
    simulators' monitors pass the points loaded above POINT_LOAD_N. Without any: (NaN, NaN) and an empty hull."""
    points, forces = np.asarray(points, float).reshape(-1, 2), np.asarray(forces, float).reshape(-1)
    if len(points) == 0:
        return np.full(2, np.nan), np.zeros((0, 2))
    return (forces[:, None] * points).sum(axis=0) / forces.sum(), convex_hull(points)


# The support polygon is logged as up to this many hull vertices (NaN padding); four spheres per foot give <= 8.
SUPPORT_VERTICES = 16


def padded_polygon(hull: np.ndarray) -> np.ndarray:
    """(SUPPORT_VERTICES, 2) hull vertices, NaN-padded; a larger hull keeps every k-th vertex (still convex)."""
    if len(hull) > SUPPORT_VERTICES:
        hull = hull[np.linspace(0, len(hull), SUPPORT_VERTICES, endpoint=False).astype(int)]
    out = np.full((SUPPORT_VERTICES, 2), np.nan)
    out[: len(hull)] = hull
    return out
