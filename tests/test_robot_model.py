"""The one G1 model: robot.py, the MuJoCo model and the Drake plant agree."""

import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.common.eigen_geometry import Quaternion
from pydrake.systems.framework import DiagramBuilder

from vpa_drake import robot
from vpa_drake.paths import models_dir
from vpa_drake.rl.mujoco_model import body_ids, joint_names, load_model
from vpa_drake.sim.plant import AddG1, actuated_joint_names, qpos_to_drake_order
from vpa_drake.sim.scenario import MujocoPhysics, Scenario

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def mj_model():
    return load_model(MujocoPhysics())


@pytest.fixture(scope="module")
def drake_g1():
    return AddG1(DiagramBuilder(), Scenario())


def random_qpos(rng: np.random.Generator) -> np.ndarray:
    """A random in-limit configuration with a random base pose."""
    lo, hi = np.array([robot.POSITION_LIMITS[n] for n in robot.JOINT_NAMES]).T
    quat = rng.normal(size=4)
    return np.concatenate([rng.uniform(-2, 2, 3), quat / np.linalg.norm(quat), rng.uniform(lo, hi)])


def test_keypoint_forward_kinematics_agree_between_mujoco_and_drake(mj_model, drake_g1):
    plant, model = drake_g1.plant, drake_g1.model
    context = plant.CreateDefaultContext()
    to_drake = qpos_to_drake_order(plant, model)
    data = mujoco.MjData(mj_model)
    mj_bodies = body_ids(mj_model, list(robot.KEYPOINT_BODIES.values()))
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(20):
        qpos = random_qpos(rng)
        data.qpos[:] = qpos
        mujoco.mj_kinematics(mj_model, data)
        plant.SetPositions(context, model, qpos[to_drake])
        for body_name, mj_id in zip(robot.KEYPOINT_BODIES.values(), mj_bodies):
            p_drake = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(body_name, model)).translation()
            worst = max(worst, np.linalg.norm(p_drake - data.xpos[mj_id]))
    assert worst < 1e-4, f"keypoint FK differs by {worst * 1000:.4f} mm"


def test_total_mass_matches_reference_and_both_simulators(mj_model, drake_g1, shared_data):
    ref = ET.parse(shared_data / "reference/g1/g1_29dof.xml").getroot()
    ref_mass = sum(float(i.get("mass")) for i in ref.iter("inertial"))
    mj_mass = float(mj_model.body_mass.sum())
    drake_mass = drake_g1.plant.CalcTotalMass(drake_g1.plant.CreateDefaultContext())
    assert abs(mj_mass - ref_mass) / ref_mass < 0.01
    assert drake_mass == pytest.approx(mj_mass, rel=1e-9)


def test_joint_names_order_and_limits_agree(mj_model, drake_g1):
    plant, model = drake_g1.plant, drake_g1.model
    assert len(robot.JOINT_NAMES) == 23
    assert joint_names(mj_model) == robot.JOINT_NAMES
    assert actuated_joint_names(plant, model) == robot.JOINT_NAMES
    for name in robot.JOINT_NAMES:
        lo, hi = robot.POSITION_LIMITS[name]
        jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, name)
        assert np.allclose(mj_model.jnt_range[jid], (lo, hi))
        joint = plant.GetJointByName(name, model)
        assert np.allclose([joint.position_lower_limits()[0], joint.position_upper_limits()[0]], (lo, hi))
        actuator = plant.GetJointActuatorByName(name.removesuffix("_joint"), model)
        assert actuator.effort_limit() == pytest.approx(robot.EFFORT_LIMIT[name])
        gains = actuator.get_controller_gains()
        assert (gains.p, gains.d) == (robot.KP[name], robot.KD[name])
        aid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_ACTUATOR, name.removesuffix("_joint"))
        assert mj_model.actuator_gainprm[aid, 0] == robot.KP[name]
        assert mj_model.actuator_biasprm[aid, 2] == -robot.KD[name]
        assert mj_model.actuator_forcerange[aid, 1] == pytest.approx(robot.EFFORT_LIMIT[name])


def test_velocity_limits_are_the_reference_descriptions(shared_data):
    urdf = ET.parse(shared_data / "reference/g1/g1_29dof.urdf").getroot()
    limits = {j.get("name"): float(j.find("limit").get("velocity")) for j in urdf.iter("joint")
              if j.find("limit") is not None}
    assert {n: limits[n] for n in robot.JOINT_NAMES} == robot.VELOCITY_LIMIT


def test_sole_spheres_and_mass_in_robot_py_are_the_models(mj_model):
    spheres = [g for g in range(mj_model.ngeom) if (mj_model.geom(g).name or "").startswith("left_foot_contact")]
    assert np.allclose(mj_model.geom_pos[spheres], robot.SOLE_SPHERES)
    assert np.allclose(mj_model.geom_size[spheres, 0], robot.SOLE_SPHERE_RADIUS)
    assert robot.MASS_KG == pytest.approx(float(mj_model.body_mass.sum()), rel=1e-6)


def test_default_pose_soles_touch_the_ground(mj_model):
    data = mujoco.MjData(mj_model)
    data.qpos[:] = robot.default_qpos()
    mujoco.mj_kinematics(mj_model, data)
    contacts = [g for g in range(mj_model.ngeom) if "foot_contact" in (mj_model.geom(g).name or "")]
    bottoms = [data.geom_xpos[g][2] - mj_model.geom_size[g][0] for g in contacts]
    assert len(contacts) == 8
    assert np.allclose(bottoms, 0.0, atol=1e-3)


def test_wrists_are_locked_and_collision_is_primitive(mj_model):
    assert mj_model.nu == 23 and mj_model.nq == 30
    assert not any("wrist" in mj_model.joint(j).name for j in range(mj_model.njnt))
    assert mj_model.nmesh == 0
    collision = [g for g in range(mj_model.ngeom) if mj_model.geom_contype[g]]
    assert all(mj_model.geom_conaffinity[g] == 0 for g in collision)  # robot never collides with itself


def test_model_file_is_what_the_generator_writes(shared_data, tmp_path):
    out = tmp_path / "g1.xml"
    subprocess.run([sys.executable, str(REPO / "tools/make_g1_model.py"),
                    str(shared_data / "reference/g1/g1_29dof.xml"), str(out)], check=True)
    assert out.read_text() == (models_dir() / robot.MODEL_FILE).read_text()


def test_drake_and_mujoco_default_free_body_pose_agree(drake_g1):
    """Drake's default base pose is the MJCF's: standing height, upright."""
    plant, model = drake_g1.plant, drake_g1.model
    pose = plant.EvalBodyPoseInWorld(plant.CreateDefaultContext(), plant.GetBodyByName("pelvis", model))
    expected = RigidTransform(Quaternion(1, 0, 0, 0), [0, 0, robot.DEFAULT_BASE_HEIGHT])
    assert pose.IsNearlyEqualTo(expected, 1e-9)
