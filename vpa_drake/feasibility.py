"""Dynamic-feasibility figures of a run, the same code for every simulator's log: contact integrity (stance slip,
touchdown impacts), actuator and joint limits, self-collision, and balance (CoP and ZMP against the support
polygon of the loaded contact points).

What "in contact" means is `vpa_drake.contact`'s rule for simulated feet (`loaded`); the figures are read from a
`vpa_drake.evaluation.RunLog`'s arrays, so they need no simulator.
"""

from __future__ import annotations

import numpy as np

from vpa_drake import robot
from vpa_drake.contact import (
    loaded,
    lowest_point_motion,
    polygon_has_area,
    polygon_margins,
    stance_phases,
)
from vpa_drake.rotations import quat_to_matrix, yaw_of_quat

# A touchdown's impact is the largest normal force on the foot within this long after it became loaded (s), the
# force averaged over each control period (`RunLog.foot_force_mean_n`): the instantaneous peak of a stiff contact
# lasts a few milliseconds and is set by the contact model's stiffness and time step, not by the gait.
TOUCHDOWN_WINDOW_S = 0.1
# An actuator is at its effort limit when its torque is within this fraction of it (the simulators clamp to it).
SATURATION_FRACTION = 0.999
# A joint touches its position limit within this much of it (rad).
JOINT_LIMIT_MARGIN_RAD = 0.01
# The ZMP uses the centre of mass averaged over this many samples (the log's finite differences are noisy).
ZMP_SMOOTH_SAMPLES = 3


def sample_dt(times: np.ndarray) -> np.ndarray:
    """Per-sample duration (T,): the step to the next sample (the last repeats the previous step)."""
    dt = np.diff(np.asarray(times, float))
    return np.append(dt, dt[-1] if len(dt) else 0.0)


def sole_sphere_centres(foot_pos: np.ndarray, foot_quat_wxyz: np.ndarray) -> np.ndarray:
    """World centres (T, 2, S, 3) of each foot's sole spheres (robot.SOLE_SPHERES in the foot frame) from foot
    poses (T, 2, 3) and (T, 2, 4)."""
    rotation = quat_to_matrix(np.asarray(foot_quat_wxyz, float))  # (T, 2, 3, 3)
    offsets = np.asarray(robot.SOLE_SPHERES, float)  # (S, 3)
    return np.asarray(foot_pos, float)[:, :, None] + np.einsum("tkij,sj->tksi", rotation, offsets)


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
    return com[:, :2] - (com[:, 2:3] - ground_z) / robot.GRAVITY * acc


def _percentile(values, q: float) -> float | None:
    values = np.asarray(values, float)
    values = values[np.isfinite(values)]
    return float(np.percentile(values, q)) if len(values) else None


def _max(values) -> float | None:
    values = np.asarray(values, float)
    return float(values.max()) if len(values) else None


def touchdown_peaks(stance: np.ndarray, force_n: np.ndarray, dt: float) -> tuple[list[int], list[float]]:
    """Each touchdown (a stance phase that starts after the log's first sample): its sample, and the largest normal
    force (N) within TOUCHDOWN_WINDOW_S of it. stance (T, 2) bool; force_n (T, 2): the force over each sample
    period."""
    window = max(1, int(round(TOUCHDOWN_WINDOW_S / dt)))
    samples, peaks = [], []
    for k in range(2):
        starts = np.flatnonzero(stance[1:, k] & ~stance[:-1, k]) + 1
        samples += starts.tolist()
        peaks += [float(force_n[a : a + window, k].max()) for a in starts]
    return samples, peaks


def feasibility_figures(log, stop: int | None = None, *, self_collision_depth_m: float = 0.01) -> dict:
    """Contact, limit, self-collision and balance figures of a RunLog up to sample `stop` (inclusive; default the
    end). Figures the log cannot give (an older log without foot poses or torques) are None.

    `self_collision_depth_m`: penetration that counts as self-collision (the primitive capsules and boxes are
    fitted to the meshes within about a centimetre, so an arm resting on the body touches them by a few mm).
    """
    end = len(log.times) if stop is None else stop + 1
    times = np.asarray(log.times, float)[:end]
    dt_all = sample_dt(times)
    dt = float(np.median(dt_all)) if len(dt_all) else robot.CONTROL_PERIOD_S
    weight = float(log.body_weight_n) if log.body_weight_n is not None else robot.BODY_WEIGHT_N
    force = np.asarray(log.foot_force_n, float)[:end]
    stance = loaded(force, weight, dt)
    out: dict = {"body_weight_n": weight, "loaded_fraction": [float(v) for v in stance.mean(axis=0)]}

    if log.foot_pos is not None and log.foot_quat_wxyz is not None:
        _, moves = lowest_point_motion(sole_sphere_centres(log.foot_pos[:end], log.foot_quat_wxyz[:end]))
        phases = stance_phases(stance, moves, yaw_of_quat(log.foot_quat_wxyz[:end]))
        slips = np.array([p.slip_m for p in phases]) * 1000
        yaws = np.degrees([p.yaw_slip_rad for p in phases])
        out.update(
            stance_phases=len(phases),
            stance_slip_mm_p95=_percentile(slips, 95),
            stance_slip_mm_max=_max(slips),
            stance_yaw_slip_deg_p95=_percentile(yaws, 95),
            stance_yaw_slip_deg_max=_max(yaws),
            stance_slip_mm=[float(s) for s in slips],
            stance_start_s=[float(times[p.start]) for p in phases],
        )
    else:
        out.update(
            stance_phases=None,
            stance_slip_mm_p95=None,
            stance_slip_mm_max=None,
            stance_yaw_slip_deg_p95=None,
            stance_yaw_slip_deg_max=None,
            stance_slip_mm=None,
            stance_start_s=None,
        )

    period_force = log.foot_force_mean_n if log.foot_force_mean_n is not None else log.foot_force_n
    starts, peaks = touchdown_peaks(stance, np.asarray(period_force, float)[:end], dt)
    peaks = np.array(peaks) / weight
    out.update(
        touchdowns=len(peaks),
        touchdown_peak_body_weights_p99=_percentile(peaks, 99),
        touchdown_peak_body_weights_max=_max(peaks),
        touchdown_peak_body_weights=[float(p) for p in peaks],
        touchdown_s=[float(times[a]) for a in starts],
    )

    if log.torque is not None:
        saturated = np.abs(log.torque[:end]) >= SATURATION_FRACTION * robot.as_vector(robot.EFFORT_LIMIT)
        per_joint = saturated.mean(axis=0)
        out.update(
            torque_saturation_fraction=float(per_joint.max()) if len(per_joint) else 0.0,
            torque_saturation_by_joint={
                n: float(v) for n, v in zip(robot.JOINT_NAMES, per_joint, strict=False) if v > 0
            },
        )
    else:
        out.update(torque_saturation_fraction=None, torque_saturation_by_joint=None)

    if log.joint_pos is not None:
        q = np.asarray(log.joint_pos, float)[:end]
        at_limit = (q <= robot.POSITION_LOWER + JOINT_LIMIT_MARGIN_RAD) | (
            q >= robot.POSITION_UPPER - JOINT_LIMIT_MARGIN_RAD
        )
        out.update(
            joint_limit_s=float((at_limit.any(axis=1) * dt_all).sum()),
            joint_limit_by_joint={
                n: float(v) for n, v in zip(robot.JOINT_NAMES, at_limit.mean(axis=0), strict=False) if v > 0
            },
        )
    else:
        out.update(joint_limit_s=None, joint_limit_by_joint=None)

    if log.self_collision_m is not None:
        depth = np.asarray(log.self_collision_m, float)[:end]
        out.update(
            self_collision_s=float(((depth > self_collision_depth_m) * dt_all).sum()),
            self_collision_depth_mm_max=float(depth.max() * 1000) if len(depth) else 0.0,
        )
    else:
        out.update(self_collision_s=None, self_collision_depth_mm_max=None)

    margins = np.asarray(log.support_margin_m, float)[:end]
    supported = np.isfinite(margins)
    if log.support_polygon_xy is not None:
        area = polygon_has_area(log.support_polygon_xy[:end]) & supported
        out["edge_or_point_support_fraction"] = float((supported & ~area).sum() / max(supported.sum(), 1))
    else:
        area = supported
        out["edge_or_point_support_fraction"] = None
    out.update(
        support_margin_p5_m=_percentile(margins[area], 5),
        support_margin_median_m=_percentile(margins[area], 50),
        min_support_margin_m=_percentile(margins[area], 0),
    )
    if log.com is not None and log.support_polygon_xy is not None and end >= 3:
        zmp = zmp_xy(times, log.com[:end], smooth_samples=ZMP_SMOOTH_SAMPLES)
        zmp_margin = polygon_margins(zmp, log.support_polygon_xy[:end])
        out.update(
            zmp_margin_p5_m=_percentile(zmp_margin, 5),
            zmp_outside_fraction=float((zmp_margin[supported] < 0).mean()) if supported.any() else None,
        )
    else:
        out.update(zmp_margin_p5_m=None, zmp_outside_fraction=None)
    return out
