"""Contact and balance analysis of run logs (the notebooks' figures): zero-moment point, support polygons,
stance/swing phases, air time and slip per step, reward terms on logged data, and sim-to-sim divergence.

Numpy on `vpa_drake.evaluation.RunLog` arrays; the functions that reuse other modules' code (support
margin: pydrake; reward terms: torch) import them when called, so the module itself stays light.
"""

from __future__ import annotations

import numpy as np

from vpa_drake import robot
from vpa_drake.evaluation import CONTACT_FORCE_N

GRAVITY = 9.81
SIDES = ("left", "right")
_ANKLES = [robot.KEYPOINT_NAMES.index(f"{s}_ankle") for s in SIDES]


def moving_average(x: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average over `window` samples along axis 0 (edges repeat the end samples)."""
    from scipy.ndimage import uniform_filter1d

    return uniform_filter1d(np.asarray(x, float), max(int(window), 1), axis=0, mode="nearest")


def zmp_xy(times: np.ndarray, com: np.ndarray, *, ground_z: float = 0.0, smooth_samples: int = 1) -> np.ndarray:
    """Zero-moment point of the cart-table model: CoM_xy - (CoM_z - ground) / g * CoM_acc_xy. (T, 3) -> (T, 2).

    The acceleration is the second finite difference of the (optionally smoothed) CoM, so the ZMP is only as
    clean as the log's sampling; `smooth_samples` > 1 averages the CoM over that many samples first.
    """
    times = np.asarray(times, float)
    com = moving_average(com, smooth_samples)
    acc = np.gradient(np.gradient(com[:, :2], times, axis=0), times, axis=0)
    return com[:, :2] - (com[:, 2:3] - ground_z) / GRAVITY * acc


def polygon_vertices(polygon: np.ndarray) -> np.ndarray:
    """The finite rows of one NaN-padded support polygon (V, 2) -> (H, 2)."""
    polygon = np.asarray(polygon, float)
    return polygon[np.isfinite(polygon).all(axis=1)]


def polygon_margins(points: np.ndarray, polygons: np.ndarray) -> np.ndarray:
    """Signed distance (m, positive inside) of each point (T, 2) to its support polygon (T, V, 2); NaN without one."""
    from vpa_drake.sim.monitors import support_margin  # the monitors' own definition (imports pydrake)

    return np.array([support_margin(np.asarray(p, float), polygon_vertices(poly)) for p, poly in zip(points, polygons)])


def contact_from_force(foot_force_n: np.ndarray, threshold_n: float = CONTACT_FORCE_N) -> np.ndarray:
    """(T, 2) bool: a foot is in contact above `threshold_n` of normal force (the evaluation's rule)."""
    return np.asarray(foot_force_n, float) > threshold_n


def contact_from_height(keypoints: np.ndarray, height_m: float) -> np.ndarray:
    """(T, 2) bool: a foot is in contact while its ankle keypoint is below `height_m` (the reward's rule)."""
    return np.asarray(keypoints)[:, _ANKLES, 2] < height_m


def runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs of True in a (T,) bool array as (first, last + 1) index pairs."""
    padded = np.concatenate([[False], np.asarray(flags, bool), [False]])
    edges = np.flatnonzero(np.diff(padded.astype(int)))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def _sample_dt(times: np.ndarray) -> np.ndarray:
    """Per-sample duration (T,): the step to the next sample (the last repeats the previous step)."""
    dt = np.diff(np.asarray(times, float))
    return np.append(dt, dt[-1] if len(dt) else 0.0)


def air_times(contact: np.ndarray, times: np.ndarray) -> dict[str, np.ndarray]:
    """Per foot, the duration (s) of each swing phase that ends in a touchdown (a step), in order.

    A swing still open at the end of the log is not a step and is left out; so is one before the first contact.
    """
    dt, out = _sample_dt(times), {}
    for i, side in enumerate(SIDES):
        c = np.asarray(contact[:, i], bool)
        out[side] = np.array([dt[a:b].sum() for a, b in runs(~c) if a > 0 and b < len(c)])
    return out


def slip_per_step(contact: np.ndarray, foot_velocity: np.ndarray, times: np.ndarray) -> dict[str, np.ndarray]:
    """Per foot, the horizontal distance (m) the foot slid during each stance phase, in order."""
    dt = _sample_dt(times)
    speed = np.linalg.norm(np.asarray(foot_velocity)[..., :2], axis=-1)  # (T, 2)
    return {side: np.array([(speed[a:b, i] * dt[a:b]).sum() for a, b in runs(contact[:, i])])
            for i, side in enumerate(SIDES)}


def stance_phases(contact: np.ndarray, times: np.ndarray) -> dict[str, list[tuple[float, float]]]:
    """Per foot, (start, end) times (s) of each stance phase (for shading plots)."""
    dt = _sample_dt(times)
    return {side: [(float(times[a]), float(times[b - 1] + dt[b - 1])) for a, b in runs(contact[:, i])]
            for i, side in enumerate(SIDES)}


def logged_reward_terms(log, contact_height_m: float | None = None) -> dict[str, np.ndarray]:
    """The training reward terms computable from a RunLog, per sample (T,), by vpa_drake.rl.rewards itself.

    Contact follows the training rule (ankle keypoint below `contact_height_m`, default the env config's), for
    the robot and for the reference alike. Terms needing joint angles, actions or torques are not in a log.
    """
    import torch

    from vpa_drake.rl import rewards
    from vpa_drake.rl.config import EnvConfig

    cfg = EnvConfig()
    scales = cfg.reward_scales
    h = scales.contact_height_m if contact_height_m is None else contact_height_m
    tensor = lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float32)  # noqa: E731
    kp, ref_kp = tensor(log.keypoints), tensor(log.reference_keypoints)
    contact = torch.as_tensor(contact_from_height(log.keypoints, h))
    ref_contact = torch.as_tensor(contact_from_height(log.reference_keypoints, h))
    terms = {
        "keypoint_tracking": rewards.keypoint_tracking(kp, ref_kp, scales.keypoint_sigma_m),
        "upper_body_coherence": rewards.upper_body_coherence(kp, ref_kp, scales.upper_body_sigma_m),
        "feet_air_time": rewards.feet_air_time(contact, ref_contact),
        "feet_slip": rewards.feet_slip(contact, tensor(log.foot_velocity)),
    }
    return {name: value.numpy().astype(float) for name, value in terms.items()}


def resample(times: np.ndarray, source_times: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Linearly interpolate `values` (S, ...) sampled at `source_times` onto `times`; NaN outside their span."""
    values = np.asarray(values, float)
    flat = values.reshape(len(values), -1)
    out = np.stack([np.interp(times, source_times, col, left=np.nan, right=np.nan) for col in flat.T], axis=1)
    return out.reshape(len(times), *values.shape[1:])


def first_exceedance(times: np.ndarray, values: np.ndarray, threshold: float) -> float | None:
    """The first time `values` exceeds `threshold` (e.g. when two simulators diverge), or None if never."""
    above = np.flatnonzero(np.nan_to_num(np.asarray(values, float), nan=-np.inf) > threshold)
    return float(times[above[0]]) if len(above) else None


def group_errors(errors: np.ndarray) -> dict[str, np.ndarray]:
    """Per-frame error of each robot.KEYPOINT_GROUPS group (the paper's Table 3/4 columns). (T, 14) -> (T,) each."""
    return {g: np.asarray(errors)[:, [robot.KEYPOINT_NAMES.index(k) for k in ks]].mean(axis=1)
            for g, ks in robot.KEYPOINT_GROUPS.items()}


def verify_outputs(folder, action: str | None = None) -> tuple[str, dict, dict]:
    """Read a `vpa verify` / `vpa run` output folder: (action, its report.json entry, {simulator: RunLog | None}).

    `action` defaults to the report's first; a simulator whose log is absent (not run, or its rollout kept
    no log) maps to None, so callers can say so instead of failing.
    """
    import json
    from pathlib import Path

    from vpa_drake.errors import InputError
    from vpa_drake.evaluation import RunLog

    folder = Path(folder)
    report_path = folder / "report.json"
    if not report_path.exists():
        raise InputError(f"{folder}: no report.json; write one with `vpa verify ... --output {folder}`")
    actions = json.loads(report_path.read_text())["actions"]
    action = action or next(iter(actions))
    if action not in actions:
        raise InputError(f"{report_path}: no action {action!r}; it has {sorted(actions)}")
    logs = {}
    for sim in ("drake", "mujoco"):
        path = folder / f"{action}_{sim}_log.npz"
        logs[sim] = RunLog.load(path) if path.exists() else None
    return action, actions[action], logs


def retarget_errors(human, motion) -> np.ndarray:
    """Per-frame keypoint error (m) of a RobotMotion against the G1-scale targets of its HumanMotion. (T, 14).

    The human is resampled to the robot's rate first (as the IK retargeter does); frames beyond the shorter of
    the two are dropped.
    """
    from vpa_drake.evaluation import keypoint_errors
    from vpa_drake.retarget.targets import make_targets

    targets = make_targets(human.resample(motion.fps)).keypoints
    n = min(len(targets), motion.num_frames)
    return keypoint_errors(motion.keypoints[:n], targets[:n])
