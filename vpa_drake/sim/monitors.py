"""Monitors for the evaluation diagram: foot contact and centre of pressure, centre of mass, keypoints.

Each monitor is a LeafSystem with named ports whose output vector has a named layout (`*_FIELDS`), so
logs are read by name, never by bare index.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Role, SceneGraph
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import BasicVector, Context, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from vpa_drake import robot
from vpa_drake.contact import (
    POINT_LOAD_N,
    SIDES,
    SUPPORT_VERTICES,
    centre_of_pressure,
    padded_polygon,
    support_margin,
)
from vpa_drake.sim.plant import G1Handles, qpos_to_drake_order

# ContactMonitor output: normal force per foot (N), centre of pressure (m, world), its signed distance to
# the support polygon's edge (m, positive inside), the number of foot contact points, and the support
# polygon (convex hull of the contact points, counter-clockwise, world xy, NaN-padded).
CONTACT_FIELDS = (
    "left_force_n",
    "right_force_n",
    "cop_x",
    "cop_y",
    "support_margin_m",
    "num_foot_contacts",
    *(f"support_{i}_{c}" for i in range(SUPPORT_VERTICES) for c in "xy"),
)
# ContactMonitor's second output, `foot_force`: the normal force per foot (N) alone, logged at every plant step and
# averaged over each control period (a touchdown's force is an impulse of a few milliseconds: sampled more sparsely
# than the plant steps, the average misses it).
FOOT_FORCE_FIELDS = ("left_force_n", "right_force_n")
# BodyMonitor output: centre of mass (m), pelvis orientation (quaternion wxyz), the 14 keypoints (m), and
# each foot's world velocity (m/s), the joint angles (rad), each foot's position (m) and orientation (wxyz).
BODY_FIELDS = (
    "com_x",
    "com_y",
    "com_z",
    "pelvis_qw",
    "pelvis_qx",
    "pelvis_qy",
    "pelvis_qz",
    *(f"{k}_{c}" for k in robot.KEYPOINT_NAMES for c in "xyz"),
    *(f"{s}_foot_v{c}" for s in SIDES for c in "xyz"),
    *robot.JOINT_NAMES,
    *(f"{s}_foot_{c}" for s in SIDES for c in ("x", "y", "z", "qw", "qx", "qy", "qz")),
)


def field_slice(fields: tuple[str, ...], first: str, count: int = 1) -> slice:
    """The slice of `count` consecutive fields starting at `first`."""
    start = fields.index(first)
    return slice(start, start + count)


class ContactMonitor(LeafSystem):
    """Per-foot normal force, centre of pressure and support-polygon margin from the plant's contacts.

    Input port `contact_results` (the plant's contact results). Output ports `contact` (CONTACT_FIELDS) and
    `foot_force` (FOOT_FORCE_FIELDS). Works for point contact (the foot spheres) and for hydroelastic feet
    (contact-surface vertices).
    """

    def __init__(self, plant: MultibodyPlant, scene_graph: SceneGraph, model: ModelInstanceIndex):
        super().__init__()
        self._foot_bodies = {plant.GetBodyByName(robot.FOOT_BODIES[s], model).index(): s for s in SIDES}
        inspector = scene_graph.model_inspector()
        self._geometry_body = {}  # proximity geometry id -> body index (hydroelastic surfaces name geometries)
        for gid in inspector.GetAllGeometryIds(Role.kProximity):
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
            if body is not None:
                self._geometry_body[gid] = body.index()
        self._contact_input = self.DeclareAbstractInputPort(
            "contact_results", plant.get_contact_results_output_port().Allocate()
        )
        self.DeclareVectorOutputPort("contact", len(CONTACT_FIELDS), self._calc)
        self.DeclareVectorOutputPort("foot_force", len(FOOT_FORCE_FIELDS), self._calc_foot_force)

    def _calc_foot_force(self, context: Context, output: BasicVector) -> None:
        forces = self._forces_and_points(context, with_points=False)[0]
        output.SetFromVector([forces[s] for s in SIDES])

    def _calc(self, context: Context, output: BasicVector) -> None:
        forces, points, weights = self._forces_and_points(context)
        output.SetFromVector(foot_contact_vector(forces, np.array(points).reshape(-1, 2), np.array(weights)))

    def _forces_and_points(self, context: Context, with_points: bool = True) -> tuple[dict[str, float], list, list]:
        """Normal force per foot, and (`with_points`) the loaded foot contact points (xy, above POINT_LOAD_N) with
        their forces."""
        results: ContactResults = self._contact_input.Eval(context)
        forces = {s: 0.0 for s in SIDES}
        points, weights = [], []
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            side, sign = self._side(info.bodyA_index(), info.bodyB_index())
            if side is None:
                continue
            fz = sign * info.contact_force()[2]  # force on the foot, world z
            forces[side] += fz
            if with_points and fz > POINT_LOAD_N:
                points.append(info.contact_point()[:2])
                weights.append(fz)
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            side, sign = self._hydro_side(surface)
            if side is None:
                continue
            fz = sign * info.F_Ac_W().translational()[2]
            forces[side] += fz
            if with_points and fz > POINT_LOAD_N:  # a loaded surface: its vertices share the force
                mesh = surface.poly_mesh_W() if not surface.is_triangle() else surface.tri_mesh_W()
                vertices = np.array([mesh.vertex(v)[:2] for v in range(mesh.num_vertices())])
                points.extend(vertices)
                weights.extend([fz / len(vertices)] * len(vertices))
        return forces, points, weights

    def _side(self, body_a, body_b) -> tuple[str | None, float]:
        """Which foot a contact between two bodies touches, and the sign of the force on that foot."""
        if body_b in self._foot_bodies:
            return self._foot_bodies[body_b], 1.0  # contact_force is the force on body B
        if body_a in self._foot_bodies:
            return self._foot_bodies[body_a], -1.0
        return None, 0.0

    def _hydro_side(self, surface) -> tuple[str | None, float]:
        """Foot and force sign for a hydroelastic surface (F_Ac_W acts on the body of geometry M)."""
        side, sign = self._side(self._geometry_body.get(surface.id_M()), self._geometry_body.get(surface.id_N()))
        return side, -sign


def foot_contact_vector(forces: dict[str, float], points: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """CONTACT_FIELDS from per-foot normal forces and the foot contact points (N, 2) with their normal forces."""
    cop, hull = centre_of_pressure(points, weights)
    return np.concatenate(
        [
            [forces["left"], forces["right"], cop[0], cop[1], support_margin(cop, hull), float(len(points))],
            padded_polygon(hull).ravel(),
        ]
    )


class BodyMonitor(LeafSystem):
    """Centre of mass, pelvis orientation, keypoints, foot velocities, joint angles and foot poses from the robot's
    state.

    Input port `plant_state`. Output port `bodies` (BODY_FIELDS).
    """

    def __init__(self, plant: MultibodyPlant, model: ModelInstanceIndex):
        super().__init__()
        self._plant = plant
        self._model = model
        self._plant_context = plant.CreateDefaultContext()
        self._pelvis = plant.GetBodyByName("pelvis", model)
        self._keypoint_bodies = [plant.GetBodyByName(b, model) for b in robot.KEYPOINT_BODIES.values()]
        self._feet = [plant.GetBodyByName(robot.FOOT_BODIES[s], model) for s in SIDES]
        self._to_drake_q = qpos_to_drake_order(plant, model)
        self._state_input = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states(model))
        self.DeclareVectorOutputPort("bodies", len(BODY_FIELDS), self._calc)

    def _calc(self, context: Context, output: BasicVector) -> None:
        plant, ctx = self._plant, self._plant_context
        state = self._state_input.Eval(context)
        plant.SetPositionsAndVelocities(ctx, self._model, state)
        qpos = np.empty(len(self._to_drake_q))
        qpos[self._to_drake_q] = state[: len(self._to_drake_q)]
        com = plant.CalcCenterOfMassPositionInWorld(ctx, [self._model])
        quat = plant.EvalBodyPoseInWorld(ctx, self._pelvis).rotation().ToQuaternion().wxyz()
        keypoints = [plant.EvalBodyPoseInWorld(ctx, b).translation() for b in self._keypoint_bodies]
        feet_v = [plant.EvalBodySpatialVelocityInWorld(ctx, b).translational() for b in self._feet]
        feet = [plant.EvalBodyPoseInWorld(ctx, b) for b in self._feet]
        feet_pose = [np.concatenate([x.translation(), x.rotation().ToQuaternion().wxyz()]) for x in feet]
        output.SetFromVector(np.concatenate([com, quat, *keypoints, *feet_v, qpos[robot.QPOS_JOINTS], *feet_pose]))


@dataclass(frozen=True)
class MonitorLogs:
    """Loggers of the monitors' outputs (read with `.FindLog(root_context)`): contact and bodies every control
    period, the foot forces at every plant step, the actuators' torques (robot.JOINT_NAMES order) every period."""

    contact: VectorLogSink
    bodies: VectorLogSink
    foot_force: VectorLogSink
    torque: VectorLogSink


def AddMonitors(builder: DiagramBuilder, g1: G1Handles, *, period: float = robot.CONTROL_PERIOD_S) -> MonitorLogs:
    """Add contact and body monitors to a G1 diagram and log them every `period` seconds (the foot forces at every
    plant step, for touchdown impacts)."""
    contact = builder.AddNamedSystem("contact_monitor", ContactMonitor(g1.plant, g1.scene_graph, g1.model))
    builder.Connect(g1.plant.get_contact_results_output_port(), contact.GetInputPort("contact_results"))
    bodies = builder.AddNamedSystem("body_monitor", BodyMonitor(g1.plant, g1.model))
    builder.Connect(g1.plant.get_state_output_port(g1.model), bodies.GetInputPort("plant_state"))
    return MonitorLogs(
        contact=LogVectorOutput(contact.GetOutputPort("contact"), builder, period),
        bodies=LogVectorOutput(bodies.GetOutputPort("bodies"), builder, period),
        foot_force=LogVectorOutput(contact.GetOutputPort("foot_force"), builder, g1.plant.time_step()),
        torque=LogVectorOutput(g1.plant.get_net_actuation_output_port(g1.model), builder, period),
    )
