"""Foundation benchmark: MuJoCo physics limit of the G1 model and Drake's real-time factor, one run.

    python bench/bench_foundation.py

Prints raw `mj_step` steps/s (single thread, robot standing under PD), the derived 50 Hz control
steps/s, and the Drake stand scenario's real-time factor (2 ms SAP, point and hydroelastic feet).
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from vpa_drake import robot
from vpa_drake.rl.mujoco_model import control_substeps, load_model
from vpa_drake.sim.scenario import MujocoPhysics, load_scenario
from vpa_drake.sim.stand import run_stand_drake


def mujoco_raw_steps_per_s(seconds: float = 3.0) -> float:
    """Raw mj_step rate with the robot standing on the default-pose PD targets."""
    model = load_model(MujocoPhysics())
    data = mujoco.MjData(model)
    data.qpos[:] = robot.default_qpos()
    data.ctrl[:] = robot.as_vector(robot.DEFAULT_POSE)
    mujoco.mj_step(model, data, nstep=200)  # settle into contact
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        mujoco.mj_step(model, data, nstep=500)
        steps += 500
        if data.qpos[2] < 0.5:  # fell (PD alone does not balance): restart standing
            data.qpos[:], data.qvel[:] = robot.default_qpos(), 0.0
    return steps / (time.perf_counter() - start)


def main() -> None:
    raw = mujoco_raw_steps_per_s()
    substeps = control_substeps(MujocoPhysics())
    print(f"MuJoCo raw mj_step (1 thread):        {raw:10.0f} steps/s")
    print(f"MuJoCo 50 Hz control steps (x{substeps} substeps): {raw / substeps:10.0f} control steps/s per core")
    mujoco_rtf = raw * MujocoPhysics().time_step
    for contact in ("point", "hydroelastic_feet"):
        metrics = run_stand_drake(load_scenario(contact_model=contact, record_meshcat=False), "out/bench_stand")
        print(
            f"Drake stand, 2 ms SAP, {contact:18s} real-time factor {metrics['realtime_factor']:6.2f}x"
            f" (fell: {metrics['fell']}); MuJoCo raw physics is {mujoco_rtf / metrics['realtime_factor']:.0f}x faster"
        )


if __name__ == "__main__":
    np.set_printoptions(precision=3)
    main()
