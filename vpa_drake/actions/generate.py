"""Turn catalogue entries into `HumanMotion`s: per-trial parameters from one seed, parametric or recorded."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vpa_drake.actions.body import BodyDims
from vpa_drake.actions.catalogue import Action, catalogue
from vpa_drake.actions.gait import LowerParams, gait_data, lower_body
from vpa_drake.actions.upper import UpperParams, upper_body
from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HUMAN_JOINTS, HumanMotion

LEG_JOINTS = ("hips",) + tuple(
    f"{side}_{j}" for side in ("left", "right") for j in ("up_leg", "leg", "foot", "toe_base")
)
# Subject heights: adult mean and spread (m), clipped to a plausible working range.
HEIGHT_MEAN_SD_RANGE = (1.74, 0.07, 1.55, 1.95)


@dataclass(frozen=True)
class Trial:
    """Sampled parameters of one generated trial."""

    height: float
    pace: float
    duration_s: float
    load_side: str
    phase0: float
    lean_offset_deg: float
    hand_offset: tuple[float, float, float]


def sample_trial(action: Action, subject_rng: np.random.Generator, rep_rng: np.random.Generator) -> Trial:
    """Draw a subject (height) and a repetition (pace, duration, load side, phase, small posture jitter)."""
    mean, sd, lo, hi = HEIGHT_MEAN_SD_RANGE
    height = float(np.clip(subject_rng.normal(mean, sd), lo, hi))
    side = action.load_side if action.load_side != "random" else ("left", "right")[int(rep_rng.integers(2))]
    return Trial(
        height=height,
        pace=float(rep_rng.uniform(*action.lower.pace)),
        duration_s=float(rep_rng.uniform(*action.duration_s)),
        load_side=side,
        phase0=float(rep_rng.uniform()),
        lean_offset_deg=float(rep_rng.uniform(-2.0, 2.0)),
        hand_offset=tuple(float(v) for v in rep_rng.uniform(-0.03, 0.03, 3)),
    )


def _assemble(parts: dict[str, np.ndarray], fps: float, source: str) -> HumanMotion:
    joints = np.stack([parts[name] for name in HUMAN_JOINTS], axis=1)
    return HumanMotion(joints, fps, np.ones(joints.shape[:2], np.float32), source)


def _parametric_lower(action: Action, trial: Trial, fps: float, dims: BodyDims) -> tuple[dict, np.ndarray]:
    spec = action.lower
    params = LowerParams(
        mode=spec.mode,
        stride_hz=gait_data().natural_stride_hz * trial.pace,
        amplitude=spec.amplitude * (1.0 + 0.8 * (trial.pace - 1.0)),
        phase0=trial.phase0,
        cycle_hz=spec.cycle_hz * trial.pace,
        squat_depth=spec.squat_depth,
    )
    lower = lower_body(dims, params, trial.duration_s, fps)
    return lower.joints, lower.cycle


def _read_recording(action: Action, data_dir: Path, fps: float) -> HumanMotion:
    """The action's recording, cropped and resampled to `fps` (InputError if the file is absent)."""
    from vpa_drake.pose.readers import read_motion

    path = data_dir / action.recording.file
    if not path.is_file():
        raise InputError(f"action {action.name}: recording {path} not found (is the shared data folder there?)")
    motion = read_motion(path)
    t_src = np.arange(motion.num_frames) / motion.fps
    end = min(action.recording.end_s or t_src[-1], t_src[-1])
    t = np.arange(action.recording.start_s, end, 1.0 / fps)
    if len(t) < 2:
        raise InputError(f"action {action.name}: recording window {action.recording.start_s}-{end} s is empty")
    return motion.at_times(t, fps, f"{path} ({action.name})")


def _recorded_height(motion: HumanMotion) -> float:
    """Subject height estimated from the recorded leg length (thigh + shank = 0.491 H, Winter 2009)."""
    legs = [
        np.linalg.norm(motion.joint(f"{s}_leg") - motion.joint(f"{s}_up_leg"), axis=-1)
        + np.linalg.norm(motion.joint(f"{s}_foot") - motion.joint(f"{s}_leg"), axis=-1)
        for s in ("left", "right")
    ]
    return float(np.median(np.concatenate(legs))) / 0.491


def generate(action: Action, trial: Trial, *, real: bool | None = None, data_dir: Path | None = None) -> HumanMotion:
    """One trial of `action`.

    real: None = the catalogue's `source` (a recording falls back to the parametric stand-in when the file
    or `data_dir` is absent); True = the recording (InputError if unavailable); False = parametric.
    """
    cat = catalogue()
    fps = cat.fps
    have = data_dir is not None and action.recording is not None and (data_dir / action.recording.file).is_file()
    use_real = (action.source == "recording" and have) if real is None else real
    if use_real and action.recording is None:
        raise InputError(f"action {action.name} has no recording; it is parametric only")
    if use_real and data_dir is None:
        raise InputError(f"action {action.name}: a recording was requested but no data folder was given")
    posture = cat.postures[action.posture]
    upper_params = UpperParams(trial.load_side, trial.lean_offset_deg, trial.hand_offset, 2 * np.pi * trial.phase0)
    if use_real:
        motion = _read_recording(action, data_dir, fps)
        if action.recording.use == "whole":
            return motion
        keep = min(motion.num_frames, int(round(trial.duration_s * fps)))
        lower = {j: motion.joint(j)[:keep].astype(float) for j in LEG_JOINTS}
        dims = BodyDims(_recorded_height(motion))
        cycle = np.zeros(keep)
        source = f"{motion.source}: recorded lower body + '{action.posture}' posture"
    else:
        dims = BodyDims(trial.height)
        lower, cycle = _parametric_lower(action, trial, fps, dims)
        source = f"vpa_drake.actions parametric {action.name} (height {trial.height:.2f} m, pace {trial.pace:.2f})"
    parts = dict(lower, **upper_body(lower, cycle, fps, dims, posture, upper_params))
    return _assemble(parts, fps, source)


def make_action(
    name: str, seed: int = 0, *, real: bool | None = None, data_dir: str | Path | None = None
) -> HumanMotion:
    """Generate catalogue action `name`; one seed drives every sampled parameter."""
    action = catalogue().action(name)
    rng = np.random.default_rng(seed)
    trial = sample_trial(action, rng, rng)
    return generate(action, trial, real=real, data_dir=Path(data_dir) if data_dir is not None else None)


def suite(
    name: str = "eight", seed: int = 0, *, real: bool | None = None, data_dir: str | Path | None = None
) -> dict[str, HumanMotion]:
    """Every action of a named suite, generated with the same seed."""
    return {a: make_action(a, seed, real=real, data_dir=data_dir) for a in catalogue().suite(name)}


def trials(
    name: str,
    subjects: int = 5,
    reps: int = 3,
    seed: int = 0,
    *,
    real: bool | None = None,
    data_dir: str | Path | None = None,
) -> dict[tuple[int, int], HumanMotion]:
    """The paper's design: `subjects` bodies x `reps` repetitions of one action, keyed (subject, rep)."""
    action = catalogue().action(name)
    out = {}
    for s in range(subjects):
        for r in range(reps):
            trial = sample_trial(action, np.random.default_rng([seed, s]), np.random.default_rng([seed, s, r]))
            out[(s, r)] = generate(action, trial, real=real, data_dir=Path(data_dir) if data_dir else None)
    return out
