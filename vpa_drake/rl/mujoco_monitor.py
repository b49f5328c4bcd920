"""Record a single MuJoCo rollout into an evaluation RunLog: the Drake monitors' figures, from MjData."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from vpa_drake import robot
from vpa_drake.contact import POINT_LOAD_N, SIDES, centre_of_pressure, padded_polygon, support_margin
from vpa_drake.evaluation import RunLog
from vpa_drake.falls import fallen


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
        self._robot_bodies = np.arange(1, self.model.nbody)  # every body but the world
        self._pelvis_index = robot.KEYPOINT_NAMES.index("pelvis")
        self._fell_at: int | None = None  # first fallen sample, as far as samples_since_fall has looked
        self._checked = 0
        self._samples = {
            k: []
            for k in (
                "times",
                "keypoints",
                "reference",
                "quat",
                "force",
                "margin",
                "foot_v",
                "com",
                "cop",
                "polygon",
                "joints",
                "reference_joints",
                "foot_pos",
                "foot_quat",
                "mean_force",
                "torque",
                "reference_stance",
                "reference_quat",
            )
        }

    def record(
        self,
        data: mujoco.MjData,
        reference_keypoints: np.ndarray,
        reference_joint_pos=None,
        foot_force_mean: np.ndarray | None = None,
        reference_stance: np.ndarray | None = None,
        reference_root_quat: np.ndarray | None = None,
    ) -> None:
        """Sample the current state (after mj_step; contacts and xpos are those of the last step).

        The data's ctrl must be what was applied: contact forces come from the constraint solve.
        `foot_force_mean` (2,): the normal force per foot averaged over the physics steps since the last sample
        (the env's touch sensors); default this sample's. `reference_stance` (2,): the reference's feet in stance.
        `reference_root_quat` (4,) wxyz: the reference's pelvis orientation (a fall is judged against it).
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
            if fz > POINT_LOAD_N:
                points.append(contact.pos[:2].copy())
                weights.append(fz)
        cop, hull = centre_of_pressure(np.array(points).reshape(-1, 2), np.array(weights))
        margin = support_margin(cop, hull)
        velocity = np.zeros(6)
        foot_v = []
        for body in self._foot_ids:
            mujoco.mj_objectVelocity(self.model, data, mujoco.mjtObj.mjOBJ_XBODY, body, velocity, 0)
            foot_v.append(velocity[3:].copy())
        s = self._samples
        s["times"].append(data.time)
        s["keypoints"].append(data.xpos[self._keypoint_ids].copy())
        s["reference"].append(np.array(reference_keypoints, float).reshape(-1, 3))
        s["quat"].append(data.qpos[robot.QPOS_ROOT_QUAT].copy())
        s["force"].append(forces)
        s["margin"].append(margin)
        s["foot_v"].append(np.array(foot_v))
        s["com"].append(data.subtree_com[self._root_id].copy())
        s["cop"].append(cop)
        s["polygon"].append(padded_polygon(hull))
        s["joints"].append(data.qpos[robot.QPOS_JOINTS].copy())
        s["reference_joints"].append(None if reference_joint_pos is None else np.array(reference_joint_pos, float))
        s["foot_pos"].append(data.xpos[self._foot_ids].copy())
        s["foot_quat"].append(data.xquat[self._foot_ids].copy())
        # copies: the callers pass views into buffers the next physics step overwrites (the backend's
        # foot_force_mean), and a view kept here would make every sample the last one
        s["mean_force"].append(forces.copy() if foot_force_mean is None else np.array(foot_force_mean, float))
        s["torque"].append(data.actuator_force.copy())
        s["reference_stance"].append(None if reference_stance is None else np.array(reference_stance, bool))
        s["reference_quat"].append(None if reference_root_quat is None else np.array(reference_root_quat, float))

    def samples_since_fall(self) -> int | None:
        """Samples recorded since the robot first counted as fallen (`falls.fallen`), or None if it has not."""
        s, p = self._samples, self._pelvis_index
        while self._fell_at is None and self._checked < len(s["times"]):
            i = self._checked
            if fallen(s["keypoints"][i][p, 2], s["quat"][i], s["reference"][i][p, 2], s["reference_quat"][i]):
                self._fell_at = i
            self._checked += 1
        return None if self._fell_at is None else len(s["times"]) - self._fell_at

    def run_log(self, wall_time_s: float) -> RunLog:
        """The samples so far as a RunLog."""
        optional = {k: self._samples[k] for k in ("reference_joints", "reference_stance", "reference_quat")}
        optional = {k: None if any(x is None for x in v) else np.array(v) for k, v in optional.items()}
        s = {k: np.array(v) for k, v in self._samples.items() if k not in optional}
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
            reference_joint_pos=optional["reference_joints"],
            reference_stance=optional["reference_stance"],
            reference_pelvis_quat_wxyz=optional["reference_quat"],
            foot_pos=s["foot_pos"],
            foot_quat_wxyz=s["foot_quat"],
            foot_force_mean_n=s["mean_force"],
            torque=s["torque"],
            body_weight_n=float(self.model.body_mass[self._robot_bodies].sum() * robot.GRAVITY),
        )
