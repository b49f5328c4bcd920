"""Add a robot (a RobotSpec; the G1 by default) to a Drake diagram: discrete SAP MultibodyPlant, ground, contact
model, PD actuation."""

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
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import ModelInstanceIndex, PdControllerGains, SpatialInertia
from pydrake.systems.framework import DiagramBuilder

from vpa_drake.paths import models_dir
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.robots.spec import QVEL_ROOT_ANGULAR_BODY, QVEL_ROOT_LINEAR
from vpa_drake.sim.scenario import Scenario

# Drake warnings that do not apply here: the MJCF parser's note that contype/conaffinity are not implemented
# (AddRobot filters self-collision itself), and the note that a half-space ground gives no deformable contact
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
class RobotHandles:
    """What AddRobot returns: the plant, its scene graph, the robot's model instance and its spec."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    model: ModelInstanceIndex
    spec: RobotSpec = G1


G1Handles = RobotHandles  # the name the G1-only modules (sim/tracking.py, sim/monitors.py, ...) use


def AddRobot(builder: DiagramBuilder, scenario: Scenario, spec: RobotSpec = G1) -> RobotHandles:
    """Add a finalized discrete (SAP) plant with the robot `spec` on a ground half-space.

    Contact is `scenario.contact_model`: "point" (four spheres per foot) or "hydroelastic_feet" (a compliant
    box per foot on a rigid ground, point contact for the rest). Actuators get the spec's PD gains (scaled by
    the scenario) and its effort limits; desired state goes in through `plant.get_desired_state_input_port(model)`.
    """
    hydro = scenario.contact_model == "hydroelastic_feet"
    config = MultibodyPlantConfig(
        time_step=scenario.time_step,
        discrete_contact_approximation="sap",
        contact_model="hydroelastic_with_fallback" if hydro else "point",
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    model = parse_robot(plant, spec)
    _add_ground(plant, scenario.friction, hydro)
    if hydro:
        _use_hydroelastic_feet(plant, scene_graph, scenario, spec)
    _set_friction(plant, scene_graph, model, scenario.friction)
    _filter_self_collisions(plant, scene_graph, model)
    if scenario.hand_payload_kg > 0:
        _add_hand_payload(plant, model, scenario.hand_payload_kg, spec)
    plant.Finalize()
    set_pd_gains(plant, model, kp_scale=scenario.kp_scale, kd_scale=scenario.kd_scale, spec=spec)
    check_joint_order(plant, model, spec)
    return RobotHandles(plant, scene_graph, model, spec)


def AddG1(builder: DiagramBuilder, scenario: Scenario) -> RobotHandles:
    """The G1's `AddRobot` (the call of the modules written for the G1 alone)."""
    return AddRobot(builder, scenario, G1)


def parse_robot(plant: MultibodyPlant, spec: RobotSpec = G1) -> ModelInstanceIndex:
    """Parse the robot's model file (models/<robot>/) into the plant."""
    (model,) = Parser(plant).AddModels(str(models_dir() / spec.model_file))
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


def _use_hydroelastic_feet(plant: MultibodyPlant, scene_graph: SceneGraph, scenario: Scenario, spec: RobotSpec) -> None:
    """Replace each foot's contact spheres by one compliant hydroelastic sole box (the spec's foot_sole_*)."""
    inspector = scene_graph.model_inspector()
    source = plant.get_source_id()
    for side, body_name in spec.foot_bodies.items():
        body = plant.GetBodyByName(body_name)
        for gid in inspector.GetGeometries(plant.GetBodyFrameIdOrThrow(body.index()), Role.kProximity):
            if "foot_contact" in inspector.GetName(gid):
                scene_graph.RemoveRole(source, gid, Role.kProximity)
        props = ProximityProperties()
        AddCompliantHydroelasticProperties(
            resolution_hint=0.01, hydroelastic_modulus=scenario.foot_hydroelastic_modulus, properties=props
        )
        props.AddProperty("material", "hunt_crossley_dissipation", 1.0)
        sole = RigidTransform([spec.foot_sole_center[0], 0.0, spec.foot_sole_center[2]])
        plant.RegisterCollisionGeometry(body, sole, Box(*spec.foot_sole_size), f"{side}_foot_sole", props)


def _add_hand_payload(plant: MultibodyPlant, model: ModelInstanceIndex, mass_kg: float, spec: RobotSpec) -> None:
    """Weld a point mass of mass_kg / 2 to each palm (the spec's palm_offset in the wrist body; before Finalize)."""
    for side in ("left", "right"):
        wrist = plant.GetBodyByName(spec.keypoint_bodies[f"{side}_wrist"], model)
        inertia = SpatialInertia.SolidSphereWithMass(mass_kg / 2, 0.03)
        payload = plant.AddRigidBody(f"{side}_payload", model, inertia)
        plant.WeldFrames(wrist.body_frame(), payload.body_frame(), RigidTransform(spec.palm_offset))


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


def set_pd_gains(
    plant: MultibodyPlant,
    model: ModelInstanceIndex,
    *,
    kp_scale: float = 1.0,
    kd_scale: float = 1.0,
    spec: RobotSpec = G1,
):
    """Put the spec's PD gains and effort limits on every actuator of a finalized plant."""
    for name in spec.joint_names:
        actuator = plant.GetJointActuatorByName(name.removesuffix("_joint"), model)
        actuator.set_controller_gains(PdControllerGains(p=spec.kp[name] * kp_scale, d=spec.kd[name] * kd_scale))
        if not np.isclose(actuator.effort_limit(), spec.effort_limit[name]):
            raise RuntimeError(f"{name}: effort limit in the model {actuator.effort_limit()} != the {spec.name} spec")


def actuated_joint_names(plant: MultibodyPlant, model: ModelInstanceIndex) -> tuple[str, ...]:
    """Joint names in the plant's actuator order (the order of its desired-state input)."""
    return tuple(plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices(model))


def qpos_to_drake_order(plant: MultibodyPlant, model: ModelInstanceIndex, spec: RobotSpec = G1) -> np.ndarray:
    """Index array `perm` with drake_q = qpos[perm] (qpos in spec.qpos_names order), matched by name.

    Drake names the base coordinates `pelvis_qw ... pelvis_z` (quaternion first) and joints `<joint>_q`.
    """
    ours = {name: i for i, name in enumerate(spec.qpos_names)}
    base = plant.GetBodyByName(spec.root_body, model).name() + "_"
    perm = []
    for name in plant.GetPositionNames(model, add_model_instance_prefix=False):
        key = "root_" + name.removeprefix(base) if name.startswith(base) else name.removesuffix("_q")
        perm.append(ours[key])
    return np.array(perm)


def set_robot_state(
    plant: MultibodyPlant,
    context,
    model: ModelInstanceIndex,
    qpos: np.ndarray,
    qvel: np.ndarray | None = None,
    spec: RobotSpec = G1,
) -> None:
    """Set the robot's state from project-convention qpos (7 + joints) and qvel (6 + joints, MuJoCo's convention).

    qvel holds the root linear velocity in the world, the root angular velocity in the body frame, then the
    joint velocities; Drake's floating base takes angular then linear velocity, both in the world.
    """
    plant.SetPositions(context, model, qpos[qpos_to_drake_order(plant, model, spec)])
    if qvel is None:
        return
    pelvis = plant.GetBodyByName(spec.root_body, model)
    plant.SetVelocities(context, model, np.concatenate([np.zeros(6), qvel[spec.qvel_joints]]))
    rotation = plant.EvalBodyPoseInWorld(context, pelvis).rotation()
    angular_world = rotation.multiply(qvel[QVEL_ROOT_ANGULAR_BODY])
    plant.SetFreeBodySpatialVelocity(context, pelvis, SpatialVelocity(w=angular_world, v=qvel[QVEL_ROOT_LINEAR]))


def check_joint_order(plant: MultibodyPlant, model: ModelInstanceIndex, spec: RobotSpec = G1) -> None:
    """Fail loudly if the plant's actuator order is not the spec's joint_names."""
    names = actuated_joint_names(plant, model)
    if names != spec.joint_names:
        raise RuntimeError(f"plant actuator order {names} differs from the {spec.name} spec's joint_names")
