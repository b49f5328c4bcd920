"""Feasibility figures from run logs: sole centres, touchdown windows, the period-averaged foot force."""

import numpy as np
import pytest

from vpa_drake import robot
from vpa_drake.feasibility import sole_sphere_centres, touchdown_peaks
from vpa_drake.paths import models_dir
from vpa_drake.retarget.feet import sole_sphere_centres as sphere_centres_from_model
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.sim.tracking import means_since_previous


def test_sole_spheres_from_foot_poses_match_the_model():
    motion = RobotMotion.load(models_dir() / "motions/eight/pipe_carry.npz")
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(models_dir() / robot.MODEL_FILE))
    data = mujoco.MjData(model)
    feet = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.FOOT_BODIES[s]) for s in ("left", "right")]
    pos, quat = [], []
    for q in motion.qpos[::25]:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        pos.append(data.xpos[feet].copy())
        quat.append(data.xquat[feet].copy())
    ours = sole_sphere_centres(np.array(pos), np.array(quat))
    assert np.abs(ours - sphere_centres_from_model(motion.qpos[::25])).max() < 1e-6


def test_touchdown_peak_is_the_largest_force_within_the_window_after_each_touchdown():
    stance = np.zeros((20, 2), bool)
    stance[5:15, 0] = True
    stance[:10, 1] = True  # loaded from the first sample: not a touchdown
    force = np.zeros((20, 2))
    force[5:15, 0] = [900, 700, 400, 350, 350, 2000, 350, 350, 350, 350]  # 2000 N is after the 0.1 s window
    assert touchdown_peaks(stance, force, dt=0.02) == ([5], [pytest.approx(900.0)])


def test_period_average_of_finely_sampled_forces():
    times = np.array([0.0, 0.02, 0.04])
    fine_times = np.arange(0, 0.041, 0.002)
    fine = np.where(fine_times < 0.021, 100.0, 300.0)[:, None]
    means = means_since_previous(times, fine_times, fine)
    assert means[:, 0] == pytest.approx([100.0, 100.0, 300.0])
