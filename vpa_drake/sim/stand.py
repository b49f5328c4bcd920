"""The stand scenario in Drake: hold the default pose after a small drop.

It is the tracking diagram (sim/tracking.py) on a standing RobotMotion with `StandBalanceSystem` as the
controller, so the stand run has the same monitors, logs and Meshcat recording as every tracking run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vpa_drake import robot
from vpa_drake.fileio import write_json_atomic
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.sim.balance_system import StandBalanceSystem
from vpa_drake.falls import stand_metrics
from vpa_drake.sim.plant import G1Handles
from vpa_drake.sim.scenario import Scenario
from vpa_drake.sim.tracking import run_drake_tracking

# Frame rate of the standing reference (its frames are all the same pose).
STAND_MOTION_FPS = 50.0


def initial_positions(scenario: Scenario) -> np.ndarray:
    """Default pose raised by the scenario's drop height, in robot.QPOS_NAMES order."""
    q0 = robot.default_qpos()
    q0[2] += scenario.drop_height_m
    return q0


def standing_motion(scenario: Scenario) -> RobotMotion:
    """The stand scenario as a RobotMotion: the dropped default pose held for the scenario's duration."""
    frames = int(round(scenario.duration_s * STAND_MOTION_FPS))  # RobotMotion.duration_s = frames / fps
    return RobotMotion.from_qpos(np.tile(initial_positions(scenario), (frames, 1)), STAND_MOTION_FPS, source="stand")


def make_stand_controller(g1: G1Handles) -> StandBalanceSystem:
    """The tracking diagram's controller factory for the stand scenario."""
    return StandBalanceSystem(g1.plant, g1.model)


def run_stand_drake(scenario: Scenario, output_dir: str | Path) -> dict:
    """Simulate the stand scenario in Drake; write metrics.json (and meshcat.html); return the metrics."""
    output_dir = Path(output_dir)
    html = output_dir / "meshcat.html" if scenario.record_meshcat else None
    _, log = run_drake_tracking(standing_motion(scenario), make_stand_controller, scenario, html_path=html)
    metrics = stand_metrics(log.times, log.pelvis_z, log.pelvis_quat_wxyz, wall_s=log.wall_time_s, simulator="drake")
    metrics.update(time_step_s=scenario.time_step, contact_model=scenario.contact_model)
    if html is not None:
        metrics["meshcat_html"] = html.name
    write_json_atomic(output_dir / "metrics.json", metrics)
    return metrics
