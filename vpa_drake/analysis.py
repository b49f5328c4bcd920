"""Contact and balance analysis of run logs (the notebooks' figures): stance/swing phases, air time and slip per
step, reward terms on logged data, and sim-to-sim divergence. What "in contact" means, the support geometry
and the ZMP are `vpa_drake.contact`'s and `vpa_drake.feasibility`'s, re-exported here for the notebooks.

Numpy on `vpa_drake.evaluation.RunLog` arrays; the reward terms (torch) are imported when called.
"""

from __future__ import annotations

import numpy as np

from vpa_drake import robot
from vpa_drake.contact import SIDES, loaded, polygon_margins, polygon_vertices, runs  # noqa: F401 (re-exported)
from vpa_drake.feasibility import ZMP_SMOOTH_SAMPLES, sample_dt, zmp_xy  # noqa: F401 (re-exported)


def loaded_feet(log) -> np.ndarray:
    """(T, 2) bool: the robot's feet in contact in a RunLog, by the one rule for simulated feet (`contact.loaded`)."""
    weight = log.body_weight_n if log.body_weight_n is not None else robot.BODY_WEIGHT_N
    return loaded(log.foot_force_n, weight, float(np.median(sample_dt(log.times))))


def air_times(contact: np.ndarray, times: np.ndarray) -> dict[str, np.ndarray]:
    """Per foot, the duration (s) of each swing phase that ends in a touchdown (a step), in order.

    A swing still open at the end of the log is not a step and is left out; so is one before the first contact.
    """
    dt, out = sample_dt(times), {}
    for i, side in enumerate(SIDES):
        c = np.asarray(contact[:, i], bool)
        out[side] = np.array([dt[a:b].sum() for a, b in runs(~c) if a > 0 and b < len(c)])
    return out


def stance_phases(contact: np.ndarray, times: np.ndarray) -> dict[str, list[tuple[float, float]]]:
    """Per foot, (start, end) times (s) of each stance phase (for shading plots)."""
    dt = sample_dt(times)
    return {
        side: [(float(times[a]), float(times[b - 1] + dt[b - 1])) for a, b in runs(contact[:, i])]
        for i, side in enumerate(SIDES)
    }


def training_rewards(folder) -> tuple:
    """(RewardScales, RewardWeights, where they come from) that the policy of a `vpa verify` / `vpa run` output
    folder trained with: its metadata's env config when the policy carries one, else the committed teacher
    recipe's (systems/training/teacher.yaml: a student is distilled from that teacher's actions)."""
    import json
    from pathlib import Path

    from vpa_drake.paths import systems_dir
    from vpa_drake.rl.config import EnvConfig, from_dict, load_config

    training = json.loads((Path(folder) / "report.json").read_text()).get("policy_training", {})
    if "env" in training:
        env, source = from_dict(EnvConfig, training["env"], f"{folder}: policy_training.env"), "the policy's metadata"
    else:
        recipe = systems_dir() / "training" / "teacher.yaml"
        env, source = load_config(recipe).env, f"{recipe.name} (the policy carries no env config)"
    return env.reward_scales, env.reward_weights, source


def logged_reward_terms(log, scales) -> dict[str, np.ndarray]:
    """The training reward terms computable from a RunLog, per sample (T,), by vpa_drake.rl.rewards itself,
    with the kernel widths and thresholds `scales` (`training_rewards`: those the policy trained with).

    Contact follows the training rule (the loaded-foot rule for the robot, the reference's stance from the log);
    terms needing actions are not in a log.
    """
    import torch

    from vpa_drake.rl import rewards

    tensor = lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float32)  # noqa: E731
    kp, ref_kp = tensor(log.keypoints), tensor(log.reference_keypoints)
    contact = torch.as_tensor(loaded_feet(log))
    terms = {
        "keypoint_tracking": rewards.keypoint_tracking(kp, ref_kp, scales.keypoint_sigma_m),
        "upper_body_coherence": rewards.upper_body_coherence(kp, ref_kp, scales.upper_body_sigma_m),
        "feet_slip": rewards.feet_slip(contact, tensor(log.foot_velocity)),
    }
    if log.reference_stance is not None:
        terms["feet_air_time"] = rewards.feet_air_time(contact, torch.as_tensor(log.reference_stance))
    if log.foot_force_mean_n is not None:
        terms["feet_impact"] = rewards.feet_impact(
            tensor(log.foot_force_mean_n), robot.BODY_WEIGHT_N, scales.impact_threshold_body_weights
        )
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
    return {
        g: np.asarray(errors)[:, [robot.KEYPOINT_NAMES.index(k) for k in ks]].mean(axis=1)
        for g, ks in robot.KEYPOINT_GROUPS.items()
    }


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
