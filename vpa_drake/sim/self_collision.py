"""Self-collision of logged configurations: Drake geometry queries on the arm-vs-body pairs of robot.py.

The simulators let the G1 pass through itself (MuJoCo's contype/conaffinity, Drake's collision filters; see
sim/plant.py), as the training env does, so a run in which an arm goes into the torso is flagged by the verdict
rather than stopped by physics. One checker serves the logs of both simulators: a kinematics-only plant of the
same model whose collision filter lets only the spec's `self_collision_arms` meet its `self_collision_body` (the G1's:
`robot.SELF_COLLISION_ARMS`, `robot.SELF_COLLISION_BODY`). Its signed distances per arm also serve the retargeting's
arm clearance (retarget/clearance.py).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, Role, SceneGraph
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from vpa_drake.evaluation import RunLog
from vpa_drake.robots import G1, RobotSpec
from vpa_drake.robots.spec import QPOS_ROOT_QUAT, SIDES
from vpa_drake.sim.plant import parse_robot, qpos_to_drake_order


class SelfCollisionChecker:
    """Arm-vs-body penetration and clearance (m) of a robot's configurations (qpos, spec.qpos_names order)."""

    def __init__(self, spec: RobotSpec = G1) -> None:
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        model = parse_robot(plant, spec)
        plant.Finalize()
        # each arm geometry's side (SIDES order), by the name of the body it is on
        self._side = {
            g: k
            for k, side in enumerate(SIDES)
            for g in _geometries(plant, scene_graph, model, [b for b in spec.self_collision_arms if b.startswith(side)])
        }
        arms = GeometrySet(list(self._side))
        body = GeometrySet(_geometries(plant, scene_graph, model, spec.self_collision_body))
        everything = GeometrySet(
            _geometries(plant, scene_graph, model, [plant.get_body(b).name() for b in plant.GetBodyIndices(model)])
        )
        scene_graph.collision_filter_manager().Apply(
            CollisionFilterDeclaration().ExcludeWithin(everything).AllowBetween(arms, body)
        )
        self._diagram = builder.Build()
        self._context = self._diagram.CreateDefaultContext()
        self._plant, self._model = plant, model
        self._plant_context = plant.GetMyMutableContextFromRoot(self._context)
        self._query_port = scene_graph.get_query_output_port()
        self._scene_context = scene_graph.GetMyContextFromRoot(self._context)
        self._perm = qpos_to_drake_order(plant, model, spec)

    def _query(self, q: np.ndarray):
        q = q.copy()
        q[QPOS_ROOT_QUAT] /= np.linalg.norm(q[QPOS_ROOT_QUAT])
        self._plant.SetPositions(self._plant_context, self._model, q[self._perm])
        return self._query_port.Eval(self._scene_context)

    def depth(self, qpos: np.ndarray) -> np.ndarray:
        """(T,) deepest penetration (m, >= 0) of an arm into the trunk, head or legs, per configuration (T, nq)."""
        qpos = np.atleast_2d(np.asarray(qpos, float))
        return np.array(
            [max((p.depth for p in self._query(q).ComputePointPairPenetration()), default=0.0) for q in qpos]
        )

    def clearance(self, qpos: np.ndarray, max_distance: float) -> np.ndarray:
        """(T, 2) signed distance (m; negative inside) of each arm (SIDES order) to the trunk, head and legs, per
        configuration (T, nq); `max_distance` where it is farther than that."""
        qpos = np.atleast_2d(np.asarray(qpos, float))
        out = np.full((len(qpos), len(SIDES)), float(max_distance))
        for t, q in enumerate(qpos):
            for pair in self._query(q).ComputeSignedDistancePairwiseClosestPoints(max_distance):
                k = self._side.get(pair.id_A, self._side.get(pair.id_B))
                out[t, k] = min(out[t, k], pair.distance)
        return out


def _geometries(plant, scene_graph: SceneGraph, model, body_names) -> list:
    """Proximity geometry ids of the named bodies of `model`."""
    inspector = scene_graph.model_inspector()
    ids = []
    for name in body_names:
        frame = plant.GetBodyFrameIdIfExists(plant.GetBodyByName(name, model).index())
        if frame is not None:
            ids += inspector.GetGeometries(frame, Role.kProximity)
    return ids


@functools.cache
def checker(spec: RobotSpec = G1) -> SelfCollisionChecker:
    """The robot's checker, built once per process (a Drake diagram)."""
    return SelfCollisionChecker(spec)


def with_self_collision(log: RunLog) -> RunLog:
    """`log` with `self_collision_m` filled from its configurations (unchanged where it has no joint angles)."""
    qpos = log.qpos()
    return log if qpos is None else dataclasses.replace(log, self_collision_m=checker().depth(qpos))
