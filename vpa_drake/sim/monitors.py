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
from vpa_drake.sim.plant import G1Handles, qpos_to_drake_order

SIDES = ("left", "right")
# The support polygon is logged as up to this many hull vertices (NaN padding); four spheres per foot give <= 8.
SUPPORT_VERTICES = 16
# ContactMonitor output: normal force per foot (N), centre of pressure (m, world), its signed distance to
# the support polygon's edge (m, positive inside), the number of foot contact points, and the support
# polygon (convex hull of the contact points, counter-clockwise, world xy, NaN-padded).
CONTACT_FIELDS = (
    "left_force_n", "right_force_n", "cop_x", "cop_y", "support_margin_m", "num_foot_contacts",
    *(f"support_{i}_{c}" for i in range(SUPPORT_VERTICES) for c in "xy"),
)
# BodyMonitor output: centre of mass (m), pelvis orientation (quaternion wxyz), the 14 keypoints (m), and
# each foot's world velocity (m/s), the joint angles (rad).
BODY_FIELDS = (
    "com_x", "com_y", "com_z",
    "pelvis_qw", "pelvis_qx", "pelvis_qy", "pelvis_qz",
    *(f"{k}_{c}" for k in robot.KEYPOINT_NAMES for c in "xyz"),
    *(f"{s}_foot_v{c}" for s in SIDES for c in "xyz"),
    *robot.JOINT_NAMES,
)
# A contact point counts toward the support polygon above this normal force (N).
MIN_CONTACT_FORCE_N = 1.0


def field_slice(fields: tuple[str, ...], first: str, count: int = 1) -> slice:
    """The slice of `count` consecutive fields starting at `first`."""
    start = fields.index(first)
    return slice(start, start + count)


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z component of the cross product of 2D vectors (broadcasts)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def convex_hull(points: np.ndarray) -> np.ndarray:
    """2D convex hull, counter-clockwise (Andrew's monotone chain). points: (N, 2) -> (H, 2)."""
    pts = np.unique(np.asarray(points, dtype=float), axis=0)
    if len(pts) < 3:
        return pts

    def half(sequence: np.ndarray) -> list:
        chain: list = []
        for p in sequence:
            while len(chain) >= 2 and cross2(chain[-1] - chain[-2], p - chain[-2]) <= 0:
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def support_margin(point: np.ndarray, hull: np.ndarray) -> float:
    """Signed distance (m) from `point` to the boundary of `hull` (positive inside); NaN without a hull."""
    if len(hull) == 0 or not np.isfinite(point).all():
        return float("nan")
    if len(hull) == 1:
        return -float(np.linalg.norm(point - hull[0]))
    edges = np.roll(hull, -1, axis=0) - hull
    rel = point - hull
    t = np.clip(np.einsum("ij,ij->i", rel, edges) / np.einsum("ij,ij->i", edges, edges), 0.0, 1.0)
    distance = float(np.min(np.linalg.norm(rel - t[:, None] * edges, axis=1)))
    inside = len(hull) >= 3 and bool(np.all(cross2(edges, rel) >= 0))
    return distance if inside else -distance


class ContactMonitor(LeafSystem):
    """Per-foot normal force, centre of pressure and support-polygon margin from the plant's contacts.

    Input port `contact_results` (the plant's contact results). Output port `contact` (CONTACT_FIELDS).
    Works for point contact (the foot spheres) and for hydroelastic feet (contact-surface vertices).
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

    def _calc(self, context: Context, output: BasicVector) -> None:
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
            if fz > MIN_CONTACT_FORCE_N:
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
            if fz > MIN_CONTACT_FORCE_N:
                mesh = surface.poly_mesh_W() if not surface.is_triangle() else surface.tri_mesh_W()
                vertices = np.array([mesh.vertex(v)[:2] for v in range(mesh.num_vertices())])
                points.extend(vertices)
                weights.extend([fz / len(vertices)] * len(vertices))
        output.SetFromVector(foot_contact_vector(forces, np.array(points).reshape(-1, 2), np.array(weights)))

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
    """CONTACT_FIELDS from per-foot normal forces and the weighted foot contact points (N, 2)."""
    hull = convex_hull(points) if len(points) else np.zeros((0, 2))
    if len(points):
        cop = (weights[:, None] * points).sum(axis=0) / weights.sum()
        margin = support_margin(cop, hull)
    else:
        cop, margin = np.full(2, np.nan), float("nan")
    return np.concatenate([[forces["left"], forces["right"], cop[0], cop[1], margin, float(len(points))],
                           padded_polygon(hull).ravel()])


def padded_polygon(hull: np.ndarray) -> np.ndarray:
    """(SUPPORT_VERTICES, 2) hull vertices, NaN-padded; a larger hull keeps every k-th vertex (still convex)."""
    if len(hull) > SUPPORT_VERTICES:
        hull = hull[np.linspace(0, len(hull), SUPPORT_VERTICES, endpoint=False).astype(int)]
    out = np.full((SUPPORT_VERTICES, 2), np.nan)
    out[: len(hull)] = hull
    return out


class BodyMonitor(LeafSystem):
    """Centre of mass, pelvis orientation, keypoints, foot velocities and joint angles from the robot's state.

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
        output.SetFromVector(np.concatenate([com, quat, *keypoints, *feet_v, qpos[robot.QPOS_JOINTS]]))


@dataclass(frozen=True)
class MonitorLogs:
    """Loggers of the monitors' outputs (read with `.FindLog(root_context)`)."""

    contact: VectorLogSink
    bodies: VectorLogSink


def AddMonitors(builder: DiagramBuilder, g1: G1Handles, *, period: float = robot.CONTROL_PERIOD_S) -> MonitorLogs:
    """Add contact and body monitors to a G1 diagram and log them every `period` seconds."""
    contact = builder.AddNamedSystem("contact_monitor", ContactMonitor(g1.plant, g1.scene_graph, g1.model))
    builder.Connect(g1.plant.get_contact_results_output_port(), contact.GetInputPort("contact_results"))
    bodies = builder.AddNamedSystem("body_monitor", BodyMonitor(g1.plant, g1.model))
    builder.Connect(g1.plant.get_state_output_port(g1.model), bodies.GetInputPort("plant_state"))
    return MonitorLogs(
        contact=LogVectorOutput(contact.GetOutputPort("contact"), builder, period),
        bodies=LogVectorOutput(bodies.GetOutputPort("bodies"), builder, period),
    )
