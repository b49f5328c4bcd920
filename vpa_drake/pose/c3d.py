"""C3D reader: joint centres from a full-body marker set (Plug-in-Gait style), via ezc3d.

Markers are found by alias (`MARKER_ALIASES`: Plug-in-Gait, Motion Analysis and Vicon variants; a subject
prefix such as "Matt:" is ignored; a duplicated label is also found by its DESCRIPTION). Joint centres:

- hip joints: Harrington et al. (2007) regression from the ASIS and PSIS (or sacrum) markers;
- hips (pelvis centre): midpoint of the hip joint centres;
- knee / ankle: midpoint of lateral and medial markers, else the lateral marker moved medially by
  (joint width + marker diameter) / 2 along the pelvis' left-right axis (Plug-in-Gait's default widths);
- shoulder joint: the acromion marker moved down the trunk by `shoulder_drop_m`; elbow, wrist, toe, neck,
  head: marker midpoints (`MIDPOINT_JOINTS`); spine, thorax, clavicles: `DERIVED` rules.

Marker gaps are bridged linearly; a joint's confidence is 1 where its markers were seen, 0.5 inside gaps
up to `max_gap_s`, 0 in longer gaps. The clip is trimmed to the frames between the first and last where all
required markers are seen. Head and arms are optional: without their markers they are placed by
`TRUNK_FALLBACKS` (along the trunk) with confidence 0. Missing required markers raise an InputError that
names them.
"""

from __future__ import annotations

import os
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HUMAN_JOINTS, JOINT_INDEX, HumanMotion
from vpa_drake.pose.readers import MocapOptions, derive_joints, finish_motion, normalise_name
from vpa_drake.validation import call_isolated, check_fps


@dataclass(frozen=True)
class C3DConfig:
    """Subject constants for joint centres when no medial markers exist (Plug-in-Gait style defaults)."""

    knee_width_m: float = 0.10
    ankle_width_m: float = 0.07
    marker_diameter_m: float = 0.014
    shoulder_drop_m: float = 0.05


# Canonical marker -> labels or descriptions that mean it.
MARKER_ALIASES: dict[str, tuple[str, ...]] = {
    "LASI": ("LASI", "L.ASIS"),
    "RASI": ("RASI", "R.ASIS"),
    "LPSI": ("LPSI", "L.PSIS"),
    "RPSI": ("RPSI", "R.PSIS"),
    "SACR": ("SACR", "VSAC", "V.Sacral", "Sacrum"),
    "C7": ("C7",),
    "CLAV": ("CLAV",),
    "LFHD": ("LFHD",),
    "RFHD": ("RFHD",),
    "LBHD": ("LBHD",),
    "RBHD": ("RBHD",),
    "FHEA": ("FHEA", "Front.Head"),
    "RHEA": ("RHEA", "Rear.Head"),
    **{
        f"{s}{m}": tuple(a.format(s=s) for a in aliases)
        for s in "LR"
        for m, aliases in {
            "SHO": ("{s}SHO", "{s}.Shoulder", "{s}CLA"),
            "ELB": ("{s}ELB", "{s}.Elbow"),
            "ELM": ("{s}ELM", "{s}MEL", "{s}.Elbow.Medial"),
            "WRA": ("{s}WRA",),
            "WRB": ("{s}WRB",),
            "WRI": ("{s}WRI", "{s}.Wrist"),
            "KNE": ("{s}KNE", "{s}.Knee"),
            "KNM": ("{s}KNM", "{s}MKN", "{s}KNEM", "{s}.Knee.Medial"),
            "ANK": ("{s}ANK", "{s}.Ankle"),
            "MED": ("{s}MED", "{s}MMA", "{s}MAL", "{s}.Ankle.Medial"),
            "TOE": ("{s}TOE", "{s}.TO", "{s}.Toe"),
        }.items()
    },
}

# Joint -> alternative marker sets (first complete one wins); the joint is their mean.
MIDPOINT_JOINTS: dict[str, tuple[tuple[str, ...], ...]] = {
    "neck": (("C7", "CLAV"), ("LSHO", "RSHO")),
    "head": (("LFHD", "RFHD", "LBHD", "RBHD"), ("FHEA", "RHEA")),
    **{
        f"{side}_{joint}": tuple(tuple(f"{s}{m}" for m in alt) for alt in alts)
        for side, s in (("left", "L"), ("right", "R"))
        for joint, alts in {
            "forearm": (("ELB", "ELM"), ("ELB",)),
            "hand": (("WRA", "WRB"), ("WRI",)),
            "leg": (("KNE", "KNM"),),
            "foot": (("ANK", "MED"),),
            "toe_base": (("TOE",),),
        }.items()
    },
}
# Joint -> (lateral marker, width field of C3DConfig, +1 if medial is the body's left): used when the
# medial marker is missing.
MEDIAL_OFFSET_JOINTS: dict[str, tuple[str, str, float]] = {
    "left_leg": ("LKNE", "knee_width_m", -1.0),
    "right_leg": ("RKNE", "knee_width_m", 1.0),
    "left_foot": ("LANK", "ankle_width_m", -1.0),
    "right_foot": ("RANK", "ankle_width_m", 1.0),
}
SHOULDER_MARKERS = {"left_arm": "LSHO", "right_arm": "RSHO"}
# Joints derived from others: (a, b, t) -> a + t (b - a).
DERIVED: dict[str, tuple[str, str, float]] = {
    "spine": ("hips", "neck", 0.35),
    "thorax": ("hips", "neck", 0.75),
    "left_shoulder": ("thorax", "left_arm", 0.5),
    "right_shoulder": ("thorax", "right_arm", 0.5),
}
# Optional joints without markers: base + t * (neck - hips), confidence 0.
TRUNK_FALLBACKS: dict[str, tuple[str, float]] = {
    "head": ("neck", 0.35),
    "left_forearm": ("left_arm", -0.6),
    "left_hand": ("left_forearm", -0.5),
    "right_forearm": ("right_arm", -0.6),
    "right_hand": ("right_forearm", -0.5),
}
# ezc3d hangs on some damaged parameter sections: a parse taking longer than this (s, plus 1 s per MB) is stopped.
PARSE_TIMEOUT_S = 10.0
PARSE_BYTES_PER_S = float(1 << 20)
REQUIRED_JOINTS = tuple(j for j in HUMAN_JOINTS if j not in TRUNK_FALLBACKS)
_PELVIS_BACK = (("LPSI", "RPSI"), ("SACR",))


@dataclass(frozen=True)
class Markers:
    """Gap-filled marker trajectories (T, 3) in file units, with per-frame confidence (T,)."""

    positions: dict[str, np.ndarray]
    confidence: dict[str, np.ndarray]


def check_c3d_header(path: Path) -> int | None:
    """The frame count the C3D header declares (None beyond 65535 frames, where the parameters hold it), after
    checking the header against the file: the 0x50 key, a known processor, the parameter and data sections inside
    the file and the declared frames' bytes present (a cut file is an error, not a shorter clip)."""
    size = path.stat().st_size
    with open(path, "rb") as f:
        head = f.read(512)
        if len(head) < 512 or head[1] != 0x50 or head[0] < 2 or head[0] * 512 > size:
            raise InputError(f"{path}: not a C3D file (header block missing or damaged)")
        f.seek((head[0] - 1) * 512 + 3)
        processor = f.read(1)[0]
    if processor not in (84, 85, 86):  # Intel, DEC, MIPS
        raise InputError(f"{path}: not a C3D file (unknown processor type {processor} in the parameter section)")
    endian = ">" if processor == 86 else "<"
    points, analog, first, last = struct.unpack(endian + "4H", head[2:10])
    raw = head[12:16]
    scale = struct.unpack("<f", raw[2:4] + raw[0:2])[0] / 4 if processor == 85 else struct.unpack(endian + "f", raw)[0]
    (data_start,) = struct.unpack(endian + "H", head[16:18])
    if data_start <= head[0] or (data_start - 1) * 512 > size:
        raise InputError(f"{path}: C3D data section (block {data_start}) outside the file or before its parameters")
    if last == 65535 or last < first:
        return None
    frames = last - first + 1
    word = 4 if scale < 0 else 2  # a negative scale factor: float samples
    needed = (data_start - 1) * 512 + frames * (4 * points * word + analog * word)
    if needed > size:
        raise InputError(
            f"{path}: truncated: the header declares {frames} frames of {points} markers ({needed} bytes) "
            f"but the file holds {size} bytes"
        )
    return frames


def _parse_c3d(path: str) -> tuple[list[str], list[str], np.ndarray, str | None, float]:
    """ezc3d's reading of a C3D file as plain data: labels, descriptions, points (4, M, T), units, point rate.
    Runs in a child process (`call_isolated`): ezc3d can crash on a damaged parameter section."""
    import ezc3d

    try:
        c3d = ezc3d.c3d(path)
    except Exception as err:  # ezc3d raises plain RuntimeError/IOError for unreadable files
        raise InputError(f"{path}: cannot read as C3D ({str(err).split('.')[0][:160]})") from None
    point = c3d["parameters"]["POINT"]
    labels = [str(v) for v in point["LABELS"]["value"]]
    descriptions = [str(v) for v in point.get("DESCRIPTIONS", {}).get("value", [])]
    units = str(point.get("UNITS", {}).get("value", [""])[0]).strip().lower() or None
    rates = point["RATE"]["value"]
    return (
        labels,
        descriptions,
        np.asarray(c3d["data"]["points"], dtype=float),
        units,
        float(rates[0]) if len(rates) else 0.0,
    )


def _load_points(path: Path) -> tuple[dict[str, np.ndarray], float, str | None]:
    """Raw canonical markers (T, 3) with NaN where unseen, the point rate and the declared unit."""
    declared = check_c3d_header(path)
    labels, descriptions, raw, units, rate = call_isolated(
        _parse_c3d, str(path), what=str(path), timeout_s=PARSE_TIMEOUT_S + path.stat().st_size / PARSE_BYTES_PER_S
    )
    if raw.ndim != 3 or raw.shape[0] < 3 or raw.shape[1] < len(labels):
        raise InputError(f"{path}: C3D points ({raw.shape}) do not match its {len(labels)} POINT:LABELS")
    if declared is not None and raw.shape[2] != declared:
        raise InputError(
            f"{path}: truncated or damaged: the header declares {declared} frames, {raw.shape[2]} were read"
        )
    check_fps(rate, f"{path}: POINT:RATE")
    points = raw[:3].transpose(2, 1, 0)  # (T, M, 3)
    if points.shape[0] == 0 or points.shape[1] == 0:
        raise InputError(f"{path}: the C3D file holds no marker frames")
    points[np.all(points == 0.0, axis=-1)] = np.nan  # C3D writes invalid samples as zeros
    seen = np.isfinite(points).all(axis=-1)
    by_name: dict[str, int] = {}
    for names in (labels, descriptions):  # labels first; descriptions resolve duplicated labels
        for i, name in enumerate(names[: len(labels)]):
            key = normalise_name(name)
            if seen[:, i].any() and key not in by_name:
                by_name[key] = i
    markers = {}
    for canonical, aliases in MARKER_ALIASES.items():
        hit = next((by_name[normalise_name(a)] for a in aliases if normalise_name(a) in by_name), None)
        if hit is not None:
            markers[canonical] = points[:, hit]
    return markers, rate, units


def _required_sets() -> dict[str, tuple[tuple[str, ...], ...]]:
    """Required joint -> alternative marker sets, for the report of what is missing."""
    pelvis = tuple(("LASI", "RASI", *back) for back in _PELVIS_BACK)
    sets = {j: MIDPOINT_JOINTS[j] for j in REQUIRED_JOINTS if j in MIDPOINT_JOINTS}
    for joint, (lateral, _, _) in MEDIAL_OFFSET_JOINTS.items():
        sets[joint] = sets[joint] + ((lateral,),)
    sets.update({j: ((m,),) for j, m in SHOULDER_MARKERS.items()})
    sets.update({"left_up_leg": pelvis, "right_up_leg": pelvis})
    return sets


def check_markers(available: set[str], *, what: str) -> None:
    """Raise InputError naming, per joint, the markers missing for every way of placing it."""
    problems = []
    for joint, alternatives in _required_sets().items():
        if not any(set(alt) <= available for alt in alternatives):
            options = " or ".join("+".join(sorted(set(alt) - available)) for alt in alternatives)
            problems.append(f"{joint} (missing {options})")
    if problems:
        raise InputError(
            f"{what}: marker set not enough for a full-body skeleton: "
            + "; ".join(problems)
            + f". Markers found: {sorted(available) or 'none'}"
        )


def fill_gaps(raw: dict[str, np.ndarray], max_gap: int) -> Markers:
    """Linear interpolation across gaps (held at the ends); confidence 1 seen, 0.5 short gap, 0 long gap."""
    positions, confidence = {}, {}
    frames = np.arange(next(iter(raw.values())).shape[0])
    for name, traj in raw.items():
        seen = np.isfinite(traj).all(axis=1)
        filled = np.stack([np.interp(frames, frames[seen], traj[seen, k]) for k in range(3)], axis=1)
        conf = seen.astype(np.float32)
        # Label runs of unseen frames; interior runs up to max_gap frames count as short gaps.
        edges = np.flatnonzero(np.diff(np.r_[0, (~seen).astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2], strict=False):
            if start > 0 and stop < len(seen) and stop - start <= max_gap:
                conf[start:stop] = 0.5
        positions[name], confidence[name] = filled, conf
    return Markers(positions, confidence)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def hip_joint_centres(m: Markers, scale_mm: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Left and right hip joint centres (Harrington 2007) and their confidence, in file units.

    Pelvis frame: origin mid-ASIS, y to the left ASIS, x anterior (from mid-PSIS/sacrum), z up. With pelvis
    width PW (inter-ASIS) and depth PD (mid-ASIS to mid-PSIS) in mm: x = -0.24 PD - 9.9,
    z = -0.30 PW - 10.9, lateral = 0.33 PW + 7.3.
    """
    p = m.positions
    back_names = next(alt for alt in _PELVIS_BACK if set(alt) <= set(p))
    back = np.mean([p[n] for n in back_names], axis=0)
    origin = 0.5 * (p["LASI"] + p["RASI"])
    y = _unit(p["LASI"] - p["RASI"])
    x = origin - back
    x = _unit(x - np.sum(x * y, axis=1, keepdims=True) * y)
    z = np.cross(x, y)
    pw = np.linalg.norm(p["LASI"] - p["RASI"], axis=1, keepdims=True) / scale_mm
    pd = np.linalg.norm(origin - back, axis=1, keepdims=True) / scale_mm
    ap = (-0.24 * pd - 9.9) * scale_mm
    vert = (-0.30 * pw - 10.9) * scale_mm
    lat = (0.33 * pw + 7.3) * scale_mm
    centre = origin + ap * x + vert * z
    conf = np.min([m.confidence[n] for n in ("LASI", "RASI", *back_names)], axis=0)
    return centre + lat * y, centre - lat * y, conf


def joint_centres(m: Markers, config: C3DConfig, scale_mm: float) -> tuple[np.ndarray, np.ndarray]:
    """All 21 joint centres (T, 21, 3) in file units and their confidence (T, 21)."""
    p, c = m.positions, m.confidence
    t = next(iter(p.values())).shape[0]
    joints = np.full((t, len(HUMAN_JOINTS), 3), np.nan)
    conf = np.zeros((t, len(HUMAN_JOINTS)), dtype=np.float32)

    def put(name: str, value: np.ndarray, confidence: np.ndarray) -> None:
        joints[:, JOINT_INDEX[name]], conf[:, JOINT_INDEX[name]] = value, confidence

    left_hip, right_hip, hip_conf = hip_joint_centres(m, scale_mm)
    put("left_up_leg", left_hip, hip_conf)
    put("right_up_leg", right_hip, hip_conf)
    put("hips", 0.5 * (left_hip + right_hip), hip_conf)
    for joint, alternatives in MIDPOINT_JOINTS.items():
        alt = next((a for a in alternatives if set(a) <= set(p)), None)
        if alt is not None:
            put(joint, np.mean([p[n] for n in alt], axis=0), np.min([c[n] for n in alt], axis=0))
    pelvis_left = _unit(p["LASI"] - p["RASI"])
    for joint, (lateral, width_field, medial_sign) in MEDIAL_OFFSET_JOINTS.items():
        if np.isnan(joints[0, JOINT_INDEX[joint], 0]):
            offset = 0.5 * (getattr(config, width_field) + config.marker_diameter_m) * 1000.0 * scale_mm
            put(joint, p[lateral] + medial_sign * offset * pelvis_left, c[lateral])
    trunk = joints[:, JOINT_INDEX["neck"]] - joints[:, JOINT_INDEX["hips"]]
    drop = config.shoulder_drop_m * 1000.0 * scale_mm
    for joint, marker in SHOULDER_MARKERS.items():
        put(joint, p[marker] - drop * _unit(trunk), c[marker])
    for joint, (base, along) in TRUNK_FALLBACKS.items():
        if np.isnan(joints[0, JOINT_INDEX[joint], 0]):
            put(joint, joints[:, JOINT_INDEX[base]] + along * trunk, np.zeros(t, dtype=np.float32))
    derive_joints(joints, DERIVED)
    for name, (a, b, _) in DERIVED.items():
        conf[:, JOINT_INDEX[name]] = np.minimum(conf[:, JOINT_INDEX[a]], conf[:, JOINT_INDEX[b]])
    return joints, conf


def read_c3d(
    path: str | os.PathLike,
    options: MocapOptions = MocapOptions(),
    *,
    config: C3DConfig = C3DConfig(),
    progress: bool = False,
) -> HumanMotion:
    """Read a C3D marker file into a `HumanMotion` of joint centres."""
    path = Path(path)
    raw, rate, file_units = _load_points(path)
    check_markers(set(raw), what=str(path))
    fps = options.fps or rate
    units = options.units or file_units
    if units is None or units not in ("mm", "cm", "m"):
        raise InputError(f"{path}: POINT:UNITS is {file_units!r}; pass units (mm, cm or m)")
    scale_mm = {"mm": 1.0, "cm": 0.1, "m": 0.001}[units]  # file units per millimetre
    required = {m for alts in _required_sets().values() for m in next(a for a in alts if set(a) <= set(raw))}
    all_seen = np.all([np.isfinite(raw[n]).all(axis=1) for n in sorted(required)], axis=0)
    if not all_seen.any():
        raise InputError(f"{path}: the required markers {sorted(required)} are never all seen in one frame")
    first, last = int(np.argmax(all_seen)), len(all_seen) - int(np.argmax(all_seen[::-1]))
    markers = fill_gaps(
        {k: v[first:last] for k, v in raw.items() if np.isfinite(v[first:last]).any()},
        max_gap=int(round(options.max_gap_s * rate)),
    )
    joints, conf = joint_centres(markers, config, scale_mm)
    source = f"{path} [c3d, frames {first}-{last - 1} of {len(all_seen)}]"
    return finish_motion(joints, fps=fps, source=source, options=options, file_units=units, confidence=conf)
