"""The stand scenario in MuJoCo, with the same controller and metrics as the Drake one."""

from __future__ import annotations

import time
from pathlib import Path

import mujoco
import numpy as np

from vpa_drake.balance import BalanceGains, com_lean, heading_yaw, lean_targets, stand_targets
from vpa_drake.falls import stand_metrics
from vpa_drake.fileio import write_json_atomic
from vpa_drake.rl.mujoco_model import control_substeps, load_model
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.robots.spec import QPOS_ROOT_POS, QPOS_ROOT_QUAT, QVEL_ROOT_ANGULAR_BODY
from vpa_drake.sim.scenario import Scenario


def run_stand_mujoco(scenario: Scenario, output_dir: str | Path, spec: RobotSpec = G1) -> dict:
    """Simulate the stand scenario with the robot `spec` in MuJoCo; write metrics.json; return the metrics."""
    model = load_model(
        scenario.mujoco, friction=scenario.friction, kp_scale=scenario.kp_scale, kd_scale=scenario.kd_scale, spec=spec
    )
    data = mujoco.MjData(model)
    data.qpos[:] = spec.default_qpos()
    data.qpos[QPOS_ROOT_POS][2] += scenario.drop_height_m
    mujoco.mj_forward(model, data)
    substeps = control_substeps(scenario.mujoco, spec)
    steps = int(round(scenario.duration_s / spec.control_period_s))
    times, heights, quats = [0.0], [data.qpos[2]], [data.qpos[QPOS_ROOT_QUAT].copy()]
    tilt_integral = np.zeros(2)
    gains = BalanceGains.of(spec)
    feet = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in spec.foot_bodies.values()]
    default_lean = _com_lean(model, _default_pose_data(model, spec), feet)[0] if spec.balance_lean == "com" else None
    start = time.perf_counter()
    for _ in range(steps):
        if spec.balance_lean == "pelvis":
            data.ctrl[:], tilt_integral = stand_targets(
                data.qpos[QPOS_ROOT_QUAT],
                data.qvel[QVEL_ROOT_ANGULAR_BODY],
                tilt_integral,
                spec.control_period_s,
                gains,
                spec,
            )
        else:
            lean, rate = _com_lean(model, data, feet)
            data.ctrl[:], tilt_integral = lean_targets(
                lean - default_lean, rate, tilt_integral, spec.control_period_s, gains, spec
            )
        mujoco.mj_step(model, data, nstep=substeps)
        times.append(data.time)
        heights.append(data.qpos[2])
        quats.append(data.qpos[QPOS_ROOT_QUAT].copy())
    wall_s = time.perf_counter() - start
    metrics = stand_metrics(
        np.array(times),
        np.array(heights),
        np.array(quats),
        wall_s=wall_s,
        simulator="mujoco",
        standing_height_m=spec.default_base_height,
    )
    metrics.update(robot=spec.name, time_step_s=scenario.mujoco.time_step, substeps=substeps)
    write_json_atomic(Path(output_dir) / "metrics.json", metrics)
    return metrics


def _default_pose_data(model: mujoco.MjModel, spec: RobotSpec) -> mujoco.MjData:
    """MjData at the standing default pose (kinematics computed)."""
    data = mujoco.MjData(model)
    data.qpos[:] = spec.default_qpos()
    mujoco.mj_forward(model, data)
    return data


def _com_lean(model: mujoco.MjModel, data: mujoco.MjData, feet: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """The COM's lean over the feet and its rate (`balance.com_lean`) in `data` (after a step or mj_forward)."""
    mujoco.mj_subtreeVel(model, data)
    root = model.body_rootid[feet[0]]
    yaw = heading_yaw(data.qpos[QPOS_ROOT_QUAT])
    return com_lean(data.subtree_com[root], data.subtree_linvel[root], data.xpos[feet], yaw)
