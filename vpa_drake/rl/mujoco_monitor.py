"""Record a single MuJoCo rollout into an evaluation RunLog: the Drake monitors' figures, from MjData."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from vpa_drake import robot
from vpa_drake.evaluation import RunLog
from vpa_drake.sim.metrics import FALL_PELVIS_HEIGHT_M
from vpa_drake.sim.monitors import MIN_CONTACT_FORCE_N, SIDES, convex_hull, padded_polygon, support_margin


def _foot_geoms(model: mujoco.MjModel) -> dict[int, int]:
    """Collision geom id -> foot index (0 left, 1 right), for geoms on the two ankle roll links."""
    feet = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.FOOT_BODIES[s]) for s in SIDES]
    return {g: feet.index(model.geom_bodyid[g]) for g in range(model.ngeom) if model.geom_bodyid[g] in feet}


@dataclass
class MujocoRecorder:
    """Append one sample per control step; `run_log()` turns them into a RunLog."""

    model: mujoco.MjModel
    _foot_of_geom: dict = field(init=False)
    _keypoint_ids: np.ndarray = field(init=False)
    _foot_ids: list = field(init=False)
    _root_id: int = field(init=False)
    _samples: dict = field(init=False)

    def __post_init__(self) -> None:
        self._foot_of_geom = _foot_geoms(self.model)
        bodies = list(robot.KEYPOINT_BODIES.values())
        self._keypoint_ids = np.array([mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, b) for b in bodies])
        self._foot_ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, robot.FOOT_BODIES[s]) for s in SIDES]
        self._root_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "pelvis")  # its subtree is the robot
        self._pelvis_index = robot.KEYPOINT_NAMES.index("pelvis")
        self._samples = {k: [] for k in ("times", "keypoints", "reference", "quat", "force", "margin", "foot_v",
                                         "com", "cop", "polygon", "joints", "reference_joints")}

    def record(self, data: mujoco.MjData, reference_keypoints: np.ndarray, reference_joint_pos=None) -> None:
        """Sample the current state (after mj_step; contacts and xpos are those of the last step).

        The data's ctrl must be what was applied: contact forces come from the constraint solve.
        """
        forces, points, weights = np.zeros(2), [], []
        wrench = np.zeros(6)
        for i in range(data.ncon):
            contact = data.contact[i]
            foot = self._foot_of_geom.get(contact.geom1, self._foot_of_geom.get(contact.geom2))
            if foot is None:
                continue
            mujoco.mj_contactForce(self.model, data, i, wrench)
            fz = abs(wrench[0])  # normal force in the contact frame; the floor is horizontal
            forces[foot] += fz
            if fz > MIN_CONTACT_FORCE_N:
                points.append(contact.pos[:2].copy())
                weights.append(fz)
        if points:
            pts, w = np.array(points), np.array(weights)
            cop, hull = (w[:, None] * pts).sum(axis=0) / w.sum(), convex_hull(pts)
            margin = support_margin(cop, hull)
        else:
            cop, hull, margin = np.full(2, np.nan), np.zeros((0, 2)), float("nan")
        velocity = np.zeros(6)
        foot_v = []
        for body in self._foot_ids:
            mujoco.mj_objectVelocity(self.model, data, mujoco.mjtObj.mjOBJ_XBODY, body, velocity, 0)
            foot_v.append(velocity[3:].copy())
        s = self._samples
        s["times"].append(data.time)
        s["keypoints"].append(data.xpos[self._keypoint_ids].copy())
        s["reference"].append(np.asarray(reference_keypoints, float).reshape(-1, 3))
        s["quat"].append(data.qpos[robot.QPOS_ROOT_QUAT].copy())
        s["force"].append(forces)
        s["margin"].append(margin)
        s["foot_v"].append(np.array(foot_v))
        s["com"].append(data.subtree_com[self._root_id].copy())
        s["cop"].append(cop)
        s["polygon"].append(padded_polygon(hull))
        s["joints"].append(data.qpos[robot.QPOS_JOINTS].copy())
        s["reference_joints"].append(None if reference_joint_pos is None else np.asarray(reference_joint_pos, float))

    def samples_since_fall(self) -> int | None:
        """Samples recorded since the pelvis first dropped below the fall height, or None if it has not."""
        low = np.flatnonzero(np.array([k[self._pelvis_index, 2] for k in self._samples["keypoints"]])
                             < FALL_PELVIS_HEIGHT_M)
        return None if len(low) == 0 else len(self._samples["keypoints"]) - int(low[0])

    def run_log(self, wall_time_s: float) -> RunLog:
        """The samples so far as a RunLog."""
        references = self._samples["reference_joints"]
        s = {k: np.array(v) for k, v in self._samples.items() if k != "reference_joints"}
        return RunLog(
            times=s["times"],
            keypoints=s["keypoints"],
            reference_keypoints=s["reference"],
            pelvis_z=s["keypoints"][:, robot.KEYPOINT_NAMES.index("pelvis"), 2],
            pelvis_quat_wxyz=s["quat"],
            foot_force_n=s["force"],
            support_margin_m=s["margin"],
            foot_velocity=s["foot_v"],
            wall_time_s=wall_time_s,
            com=s["com"],
            cop_xy=s["cop"],
            support_polygon_xy=s["polygon"],
            joint_pos=s["joints"],
            reference_joint_pos=None if any(r is None for r in references) else np.array(references),
        )
