"""Self-collision of logged configurations: Drake geometry queries on the arm-vs-body pairs of robot.py.

The simulators let the G1 pass through itself (MuJoCo's contype/conaffinity, Drake's collision filters; see
sim/plant.py), as the training env does, so a run in which an arm goes into the torso is flagged by the verdict
rather than stopped by physics. One checker serves the logs of both simulators: a kinematics-only plant of the
same model whose collision filter lets only `robot.SELF_COLLISION_ARMS` meet `robot.SELF_COLLISION_BODY`.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, Role, SceneGraph
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from vpa_drake import robot
from vpa_drake.evaluation import RunLog
from vpa_drake.sim.plant import parse_robot, qpos_to_drake_order


class SelfCollisionChecker:
    """Deepest arm-into-body penetration (m) of G1 configurations (qpos, robot.QPOS_NAMES order)."""

    def __init__(self) -> None:
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        model = parse_robot(plant)
        plant.Finalize()
        arms, body = (
            GeometrySet(_geometries(plant, scene_graph, model, names))
            for names in (robot.SELF_COLLISION_ARMS, robot.SELF_COLLISION_BODY)
        )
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
        self._perm = qpos_to_drake_order(plant, model)

    def depth(self, qpos: np.ndarray) -> np.ndarray:
        """(T,) deepest penetration (m, >= 0) of an arm into the trunk, head or legs, per configuration (T, 30)."""
        qpos = np.atleast_2d(np.asarray(qpos, float))
        out = np.zeros(len(qpos))
        for t, q in enumerate(qpos):
            q = q.copy()
            q[robot.QPOS_ROOT_QUAT] /= np.linalg.norm(q[robot.QPOS_ROOT_QUAT])
            self._plant.SetPositions(self._plant_context, self._model, q[self._perm])
            pairs = self._query_port.Eval(self._scene_context).ComputePointPairPenetration()
            out[t] = max((p.depth for p in pairs), default=0.0)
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
def _checker() -> SelfCollisionChecker:
    return SelfCollisionChecker()


def with_self_collision(log: RunLog) -> RunLog:
    """`log` with `self_collision_m` filled from its configurations (unchanged where it has no joint angles)."""
    qpos = log.qpos()
    return log if qpos is None else dataclasses.replace(log, self_collision_m=_checker().depth(qpos))
