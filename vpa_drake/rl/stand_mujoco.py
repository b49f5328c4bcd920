"""The stand scenario in MuJoCo, with the same controller and metrics as the Drake one."""

from __future__ import annotations

import time
from pathlib import Path

import mujoco
import numpy as np

from vpa_drake import robot
from vpa_drake.balance import stand_targets
from vpa_drake.fileio import write_json_atomic
from vpa_drake.rl.mujoco_model import control_substeps, load_model
from vpa_drake.falls import stand_metrics
from vpa_drake.sim.scenario import Scenario


def run_stand_mujoco(scenario: Scenario, output_dir: str | Path) -> dict:
    """Simulate the stand scenario in MuJoCo; write metrics.json; return the metrics."""
    model = load_model(scenario.mujoco, friction=scenario.friction, kp_scale=scenario.kp_scale,
                       kd_scale=scenario.kd_scale)
    data = mujoco.MjData(model)
    data.qpos[:] = robot.default_qpos()
    data.qpos[robot.QPOS_ROOT_POS][2] += scenario.drop_height_m
    mujoco.mj_forward(model, data)
    substeps = control_substeps(scenario.mujoco)
    steps = int(round(scenario.duration_s / robot.CONTROL_PERIOD_S))
    times, heights, quats = [0.0], [data.qpos[2]], [data.qpos[robot.QPOS_ROOT_QUAT].copy()]
    tilt_integral = np.zeros(2)
    start = time.perf_counter()
    for _ in range(steps):
        data.ctrl[:], tilt_integral = stand_targets(
            data.qpos[robot.QPOS_ROOT_QUAT], data.qvel[robot.QVEL_ROOT_ANGULAR_BODY], tilt_integral, robot.CONTROL_PERIOD_S
        )
        mujoco.mj_step(model, data, nstep=substeps)
        times.append(data.time)
        heights.append(data.qpos[2])
        quats.append(data.qpos[robot.QPOS_ROOT_QUAT].copy())
    wall_s = time.perf_counter() - start
    metrics = stand_metrics(np.array(times), np.array(heights), np.array(quats), wall_s=wall_s, simulator="mujoco")
    metrics.update(time_step_s=scenario.mujoco.time_step, substeps=substeps)
    write_json_atomic(Path(output_dir) / "metrics.json", metrics)
    return metrics
