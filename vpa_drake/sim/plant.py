"""Add the G1 to a Drake diagram: discrete SAP MultibodyPlant, ground, contact model, PD actuation."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddRigidHydroelasticProperties,
    Box,
    CollisionFilterDeclaration,
    GeometrySet,
    HalfSpace,
    ProximityProperties,
    Role,
    RoleAssign,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.tree import ModelInstanceIndex, PdControllerGains, SpatialInertia
from pydrake.systems.framework import DiagramBuilder

from vpa_drake import robot
from vpa_drake.paths import models_dir
from vpa_drake.sim.scenario import Scenario

# Drake warnings that do not apply here: the MJCF parser's note that contype/conaffinity are not implemented
# (AddG1 filters self-collision itself), and the note that a half-space ground gives no deformable contact
# data (the model has no deformable bodies).
_IGNORED_WARNINGS = (
    "collision filter groups are not yet implemented",
    "half spaces are not currently supported for deformable contact",
)


class _DropWarnings(logging.Filter):
    """Drops the Drake warnings listed in _IGNORED_WARNINGS."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not any(text in record.getMessage() for text in _IGNORED_WARNINGS)


logging.getLogger("drake").addFilter(_DropWarnings())


@dataclass(frozen=True)
class G1Handles:
    """What AddG1 returns: the plant, its scene graph and the robot's model instance."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    model: ModelInstanceIndex


def AddG1(builder: DiagramBuilder, scenario: Scenario) -> G1Handles:
    """Add a finalized discrete (SAP) plant with the G1 on a ground half-space.

    Contact is `scenario.contact_model`: "point" (four spheres per foot) or "hydroelastic_feet" (a compliant
    box per foot on a rigid ground, point contact for the rest). Actuators get the PD gains of
    `vpa_drake.robot` (scaled by the scenario) and its effort limits; desired state goes in through
    `plant.get_desired_state_input_port(model)`.
    """
    hydro = scenario.contact_model == "hydroelastic_feet"
    config = MultibodyPlantConfig(
        time_step=scenario.time_step,
        discrete_contact_approximation="sap",
        contact_model="hydroelastic_with_fallback" if hydro else "point",
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    model = parse_g1(plant)
    _add_ground(plant, scenario.friction, hydro)
    if hydro:
        _use_hydroelastic_feet(plant, scene_graph, scenario)
    _set_friction(plant, scene_graph, model, scenario.friction)
    _filter_self_collisions(plant, scene_graph, model)
    if scenario.hand_payload_kg > 0:
        _add_hand_payload(plant, model, scenario.hand_payload_kg)
    plant.Finalize()
    set_pd_gains(plant, model, kp_scale=scenario.kp_scale, kd_scale=scenario.kd_scale)
    check_joint_order(plant, model)
    return G1Handles(plant, scene_graph, model)


def parse_g1(plant: MultibodyPlant) -> ModelInstanceIndex:
    """Parse models/g1/g1_23dof.xml into the plant."""
    (model,) = Parser(plant).AddModels(str(models_dir() / robot.MODEL_FILE))
    return model


def _add_ground(plant: MultibodyPlant, friction: float, hydro: bool) -> None:
    """A ground half-space at z = 0 (rigid hydroelastic when the feet are compliant)."""
    props = ProximityProperties()
    props.AddProperty("material", "coulomb_friction", CoulombFriction(friction, friction))
    if hydro:
        AddRigidHydroelasticProperties(props)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", props)
    plant.RegisterVisualGeometry(
        plant.world_body(), RigidTransform([0, 0, -0.005]), Box(24, 24, 0.01), "ground_visual", [0.45, 0.5, 0.55, 1]
    )


def _robot_collision_ids(plant: MultibodyPlant, scene_graph: SceneGraph, model: ModelInstanceIndex) -> list:
    """Proximity geometry ids of the robot's bodies."""
    inspector = scene_graph.model_inspector()
    ids = []
    for body_index in plant.GetBodyIndices(model):
        frame = plant.GetBodyFrameIdIfExists(body_index)
        if frame is not None:
            ids += inspector.GetGeometries(frame, Role.kProximity)
    return ids


def _use_hydroelastic_feet(plant: MultibodyPlant, scene_graph: SceneGraph, scenario: Scenario) -> None:
    """Replace each foot's contact spheres by one compliant hydroelastic sole box."""
    inspector = scene_graph.model_inspector()
    source = plant.get_source_id()
    for side, body_name in robot.FOOT_BODIES.items():
        body = plant.GetBodyByName(body_name)
        for gid in inspector.GetGeometries(plant.GetBodyFrameIdOrThrow(body.index()), Role.kProximity):
            if "foot_contact" in inspector.GetName(gid):
                scene_graph.RemoveRole(source, gid, Role.kProximity)
        props = ProximityProperties()
        AddCompliantHydroelasticProperties(
            resolution_hint=0.01, hydroelastic_modulus=scenario.foot_hydroelastic_modulus, properties=props
        )
        props.AddProperty("material", "hunt_crossley_dissipation", 1.0)
        sole = RigidTransform([FOOT_SOLE_CENTER[0], 0.0, FOOT_SOLE_CENTER[2]])
        plant.RegisterCollisionGeometry(body, sole, Box(*FOOT_SOLE_SIZE), f"{side}_foot_sole", props)


# The hydroelastic sole box under each ankle roll link: spans the contact spheres, bottom at the sole (z = -0.035).
FOOT_SOLE_SIZE = (0.19, 0.07, 0.02)
FOOT_SOLE_CENTER = (0.035, 0.0, -0.025)


# Where a carried payload sits in each wrist frame (m): the palm, ahead of the wrist.
PALM_OFFSET = (0.08, 0.0, 0.0)


def _add_hand_payload(plant: MultibodyPlant, model: ModelInstanceIndex, mass_kg: float) -> None:
    """Weld a point mass of mass_kg / 2 to each palm (before Finalize)."""
    for side in ("left", "right"):
        wrist = plant.GetBodyByName(robot.KEYPOINT_BODIES[f"{side}_wrist"], model)
        inertia = SpatialInertia.SolidSphereWithMass(mass_kg / 2, 0.03)
        payload = plant.AddRigidBody(f"{side}_payload", model, inertia)
        plant.WeldFrames(wrist.body_frame(), payload.body_frame(), RigidTransform(PALM_OFFSET))


def _set_friction(plant: MultibodyPlant, scene_graph: SceneGraph, model: ModelInstanceIndex, mu: float) -> None:
    """Give every robot collision geometry the scenario's friction (Drake combines robot and ground)."""
    source = plant.get_source_id()
    inspector = scene_graph.model_inspector()
    for gid in _robot_collision_ids(plant, scene_graph, model):
        props = ProximityProperties(inspector.GetProximityProperties(gid))
        props.UpdateProperty("material", "coulomb_friction", CoulombFriction(mu, mu))
        scene_graph.AssignRole(source, gid, props, RoleAssign.kReplace)


def _filter_self_collisions(plant: MultibodyPlant, scene_graph: SceneGraph, model: ModelInstanceIndex) -> None:
    """The robot collides with the ground only, as in the MuJoCo model (contype 1, conaffinity 0)."""
    robot_geometry = GeometrySet(_robot_collision_ids(plant, scene_graph, model))
    scene_graph.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeWithin(robot_geometry))


def set_pd_gains(plant: MultibodyPlant, model: ModelInstanceIndex, *, kp_scale: float = 1.0, kd_scale: float = 1.0):
    """Put robot.py's PD gains and effort limits on every actuator of a finalized plant."""
    for name in robot.JOINT_NAMES:
        actuator = plant.GetJointActuatorByName(name.removesuffix("_joint"), model)
        actuator.set_controller_gains(PdControllerGains(p=robot.KP[name] * kp_scale, d=robot.KD[name] * kd_scale))
        if not np.isclose(actuator.effort_limit(), robot.EFFORT_LIMIT[name]):
            raise RuntimeError(f"{name}: effort limit in the model {actuator.effort_limit()} != robot.py")


def actuated_joint_names(plant: MultibodyPlant, model: ModelInstanceIndex) -> tuple[str, ...]:
    """Joint names in the plant's actuator order (the order of its desired-state input)."""
    return tuple(plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices(model))


def qpos_to_drake_order(plant: MultibodyPlant, model: ModelInstanceIndex) -> np.ndarray:
    """Index array `perm` with drake_q = qpos[perm] (qpos in robot.QPOS_NAMES order), matched by name.

    Drake names the base coordinates `pelvis_qw ... pelvis_z` (quaternion first) and joints `<joint>_q`.
    """
    ours = {name: i for i, name in enumerate(robot.QPOS_NAMES)}
    base = plant.GetBodyByName("pelvis", model).name() + "_"
    perm = []
    for name in plant.GetPositionNames(model, add_model_instance_prefix=False):
        key = "root_" + name.removeprefix(base) if name.startswith(base) else name.removesuffix("_q")
        perm.append(ours[key])
    return np.array(perm)


def set_robot_state(
    plant: MultibodyPlant, context, model: ModelInstanceIndex, qpos: np.ndarray, qvel: np.ndarray | None = None
) -> None:
    """Set the robot's state from project-convention qpos (30) and qvel (29, MuJoCo's convention).

    qvel holds the root linear velocity in the world, the root angular velocity in the body frame, then the
    joint velocities; Drake's floating base takes angular then linear velocity, both in the world.
    """
    plant.SetPositions(context, model, qpos[qpos_to_drake_order(plant, model)])
    if qvel is None:
        return
    pelvis = plant.GetBodyByName("pelvis", model)
    plant.SetVelocities(context, model, np.concatenate([np.zeros(6), qvel[robot.QVEL_JOINTS]]))
    rotation = plant.EvalBodyPoseInWorld(context, pelvis).rotation()
    angular_world = rotation.multiply(qvel[robot.QVEL_ROOT_ANGULAR_BODY])
    plant.SetFreeBodySpatialVelocity(context, pelvis, SpatialVelocity(w=angular_world, v=qvel[robot.QVEL_ROOT_LINEAR]))


def check_joint_order(plant: MultibodyPlant, model: ModelInstanceIndex) -> None:
    """Fail loudly if the plant's actuator order is not robot.JOINT_NAMES."""
    names = actuated_joint_names(plant, model)
    if names != robot.JOINT_NAMES:
        raise RuntimeError(f"plant actuator order {names} differs from robot.JOINT_NAMES")
