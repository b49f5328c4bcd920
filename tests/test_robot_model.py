"""Each robot's model: its spec (vpa_drake/robots/), the MuJoCo model and the Drake plant agree (mjlab's pattern)."""

import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder

from vpa_drake import robot
from vpa_drake.paths import models_dir
from vpa_drake.rl.mujoco_model import body_ids, joint_names, load_model
from vpa_drake.robots import G1, H1, ROBOTS
from vpa_drake.sim.plant import AddRobot, actuated_joint_names, qpos_to_drake_order
from vpa_drake.sim.scenario import MujocoPhysics, Scenario

REPO = Path(__file__).resolve().parents[1]
# Robot -> (its key for the model tool, reference description under ../shared/data/reference, the reference file
# that carries velocity limits).
REFERENCES = {G1: ("g1", "g1/g1_29dof.xml", "g1/g1_29dof.urdf"), H1: ("h1", "h1/h1_19dof.urdf", "h1/h1_19dof.urdf")}


@pytest.fixture(scope="module", params=list(ROBOTS.values()), ids=list(ROBOTS))
def spec(request):
    return request.param


@pytest.fixture(scope="module")
def mj_model(spec):
    return load_model(MujocoPhysics(), spec=spec)


@pytest.fixture(scope="module")
def drake_robot(spec):
    return AddRobot(DiagramBuilder(), Scenario(), spec)


def random_qpos(spec, rng: np.random.Generator) -> np.ndarray:
    """A random in-limit configuration with a random base pose."""
    quat = rng.normal(size=4)
    return np.concatenate(
        [rng.uniform(-2, 2, 3), quat / np.linalg.norm(quat), rng.uniform(spec.position_lower, spec.position_upper)]
    )


def test_keypoint_forward_kinematics_agree_between_mujoco_and_drake(spec, mj_model, drake_robot):
    plant, model = drake_robot.plant, drake_robot.model
    context = plant.CreateDefaultContext()
    to_drake = qpos_to_drake_order(plant, model, spec)
    data = mujoco.MjData(mj_model)
    mj_bodies = body_ids(mj_model, list(spec.keypoint_bodies.values()))
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(20):
        qpos = random_qpos(spec, rng)
        data.qpos[:] = qpos
        mujoco.mj_kinematics(mj_model, data)
        plant.SetPositions(context, model, qpos[to_drake])
        for body_name, mj_id in zip(spec.keypoint_bodies.values(), mj_bodies, strict=False):
            p_drake = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(body_name, model)).translation()
            worst = max(worst, np.linalg.norm(p_drake - data.xpos[mj_id]))
    assert worst < 1e-4, f"keypoint FK differs by {worst * 1000:.4f} mm"


def reference_mass(shared_data: Path, spec) -> float:
    """Total mass of the reference description (MJCF <inertial mass> or URDF <mass value>)."""
    root = ET.parse(shared_data / "reference" / REFERENCES[spec][1]).getroot()
    if root.tag == "robot":
        return sum(float(m.get("value")) for m in root.iter("mass"))
    return sum(float(i.get("mass")) for i in root.iter("inertial"))


def test_total_mass_matches_reference_and_both_simulators(spec, mj_model, drake_robot, shared_data):
    ref_mass = reference_mass(shared_data, spec)
    mj_mass = float(mj_model.body_mass.sum())
    drake_mass = drake_robot.plant.CalcTotalMass(drake_robot.plant.CreateDefaultContext())
    assert abs(mj_mass - ref_mass) / ref_mass < 0.01
    assert drake_mass == pytest.approx(mj_mass, rel=1e-9)
    assert spec.mass_kg == pytest.approx(mj_mass, rel=1e-6)


def test_joint_names_order_limits_gains_and_armature_agree(spec, mj_model, drake_robot):
    plant, model = drake_robot.plant, drake_robot.model
    assert joint_names(mj_model) == spec.joint_names
    assert actuated_joint_names(plant, model) == spec.joint_names
    for name in spec.joint_names:
        lo, hi = spec.position_limits[name]
        jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, name)
        assert np.allclose(mj_model.jnt_range[jid], (lo, hi))
        assert mj_model.dof_armature[mj_model.jnt_dofadr[jid]] == pytest.approx(spec.armature[name])
        joint = plant.GetJointByName(name, model)
        assert np.allclose([joint.position_lower_limits()[0], joint.position_upper_limits()[0]], (lo, hi))
        actuator = plant.GetJointActuatorByName(name.removesuffix("_joint"), model)
        assert actuator.effort_limit() == pytest.approx(spec.effort_limit[name])
        gains = actuator.get_controller_gains()
        assert (gains.p, gains.d) == (spec.kp[name], spec.kd[name])
        aid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_ACTUATOR, name.removesuffix("_joint"))
        assert mj_model.actuator_gainprm[aid, 0] == spec.kp[name]
        assert mj_model.actuator_biasprm[aid, 2] == -spec.kd[name]
        assert mj_model.actuator_forcerange[aid, 1] == pytest.approx(spec.effort_limit[name])


def test_limits_are_the_reference_descriptions(spec, shared_data):
    urdf = ET.parse(shared_data / "reference" / REFERENCES[spec][2]).getroot()
    limits = {j.get("name"): j.find("limit") for j in urdf.iter("joint") if j.find("limit") is not None}
    assert {n: float(limits[n].get("velocity")) for n in spec.joint_names} == dict(spec.velocity_limit)
    if spec is H1:  # the G1's position and effort limits come from its MJCF (the other test checks the model)
        assert {n: float(limits[n].get("effort")) for n in spec.joint_names} == dict(spec.effort_limit)
        assert {n: (float(limits[n].get("lower")), float(limits[n].get("upper"))) for n in spec.joint_names} == dict(
            spec.position_limits
        )


def test_sole_spheres_in_the_spec_are_the_models(spec, mj_model):
    for side in ("left", "right"):
        spheres = [g for g in range(mj_model.ngeom) if (mj_model.geom(g).name or "").startswith(f"{side}_foot_contact")]
        assert all(mj_model.body(mj_model.geom_bodyid[g]).name == spec.foot_bodies[side] for g in spheres)
        assert np.allclose(mj_model.geom_pos[spheres], spec.sole_spheres)
        assert np.allclose(mj_model.geom_size[spheres, 0], spec.sole_sphere_radius)


def test_default_pose_soles_touch_the_ground(spec, mj_model):
    data = mujoco.MjData(mj_model)
    data.qpos[:] = spec.default_qpos()
    mujoco.mj_kinematics(mj_model, data)
    contacts = [g for g in range(mj_model.ngeom) if "foot_contact" in (mj_model.geom(g).name or "")]
    bottoms = [data.geom_xpos[g][2] - mj_model.geom_size[g][0] for g in contacts]
    assert len(contacts) == 8
    assert np.allclose(bottoms, 0.0, atol=1e-3)


def _standing_sole_sink_mm(spec, physics: MujocoPhysics) -> float:
    """Deepest sole sphere (mm) after 2 s of the default pose held upright, free to settle vertically only."""
    model = load_model(physics, spec=spec)
    data = mujoco.MjData(model)
    data.qpos[:] = spec.default_qpos()
    data.ctrl[:] = data.qpos[7:]  # the PD holds the pose: no torque on the held joints
    held = data.qpos.copy()
    spheres = [g for g in range(model.ngeom) if "foot_contact" in (model.geom(g).name or "")]
    for _ in range(int(2.0 / physics.time_step)):
        mujoco.mj_step(model, data)
        data.qpos[[0, 1, *range(3, model.nq)]] = held[[0, 1, *range(3, model.nq)]]
        data.qvel[[0, 1, *range(3, model.nv)]] = 0.0
    mujoco.mj_kinematics(model, data)
    return max(model.geom_size[g][0] - data.geom_xpos[g][2] for g in spheres) * 1000


def test_standing_soles_sink_under_a_millimetre(spec):
    """The default contact is stiff enough that the soles stay on the floor as Drake's point contact holds them
    (MuJoCo's own default time constant, 0.02 s, lets them sink further)."""
    stiff = _standing_sole_sink_mm(spec, MujocoPhysics())
    soft = _standing_sole_sink_mm(spec, MujocoPhysics(contact_time_constant_s=0.02))
    assert 0.0 < stiff < 1.0 < soft


def test_collision_is_primitive_and_only_against_the_floor(spec, mj_model):
    assert mj_model.nu == spec.num_joints and mj_model.nq == 7 + spec.num_joints
    assert mj_model.nmesh == 0
    collision = [g for g in range(mj_model.ngeom) if mj_model.geom_contype[g]]
    assert all(mj_model.geom_conaffinity[g] == 0 for g in collision)  # robot never collides with itself


def test_g1_wrists_are_locked():
    model = mujoco.MjModel.from_xml_path(str(models_dir() / G1.model_file))
    assert not any("wrist" in model.joint(j).name for j in range(model.njnt))


def test_model_file_is_what_the_generator_writes(spec, shared_data, tmp_path):
    key, reference, _ = REFERENCES[spec]
    out = tmp_path / "model.xml"
    subprocess.run(
        [
            sys.executable,
            str(REPO / "tools/make_robot_model.py"),
            key,
            str(shared_data / "reference" / reference),
            str(out),
        ],
        check=True,
    )
    assert out.read_text() == (models_dir() / spec.model_file).read_text()


def test_drake_and_mujoco_default_free_body_pose_agree(spec, drake_robot):
    """Drake's default base pose is the MJCF's: standing height, upright."""
    plant, model = drake_robot.plant, drake_robot.model
    pose = plant.EvalBodyPoseInWorld(plant.CreateDefaultContext(), plant.GetBodyByName(spec.root_body, model))
    expected = RigidTransform(Quaternion(1, 0, 0, 0), [0, 0, spec.default_base_height])
    assert pose.IsNearlyEqualTo(expected, 1e-9)


def test_robot_py_is_the_g1_spec():
    assert robot.SPEC is G1 and robot.JOINT_NAMES == G1.joint_names and len(robot.JOINT_NAMES) == 23
    assert robot.MODEL_FILE == G1.model_file and robot.KP == dict(G1.kp)
    assert H1.num_joints == 19 and H1.keypoint_bodies["left_wrist"] == "left_hand_sphere_link"


def test_the_g1_spec_is_the_robot_its_committed_policies_and_network_were_made_for():
    """The facts robot.py held before robots were data, as the committed student and teacher metadata and the
    retargeting checkpoint recorded them when they were written: the G1 spec must still be that robot."""
    import json

    import torch

    for kind in ("student", "teacher"):
        meta = json.loads((models_dir() / "policy" / f"{kind}.json").read_text())
        assert meta["robot"] == G1.name and tuple(meta["joint_names"]) == G1.joint_names
        assert meta["kp"] == [G1.kp[n] for n in G1.joint_names] and meta["kd"] == [G1.kd[n] for n in G1.joint_names]
        assert np.allclose(meta["default_pose"], G1.default_qpos()[7:]) and meta["control_period_s"] == 0.02
    payload = torch.load(models_dir() / G1.retarget_weights, map_location="cpu", weights_only=True)
    assert payload.get("robot", G1.name) == G1.name
    state = payload["state_dict"]  # the joint range its tanh head was built on
    assert np.allclose(state["joint_mid"] - state["joint_half"], G1.position_lower, atol=1e-6)
    assert np.allclose(state["joint_mid"] + state["joint_half"], G1.position_upper, atol=1e-6)
