"""Physics backends of the RL env: N G1 instances stepped in parallel, filling one set of state arrays.

The env's observation, reward and termination math only reads `PhysicsState`; a backend only has to fill it.
Both backends share `BatchedBackend`: the model, the host arrays the env reads (`full` in MuJoCo's FULLPHYSICS
layout, `sensors`, `foot_force_mean`, float64), the held joint targets with their latency, and the values of the
randomised model fields. `MujocoBackend` steps all envs with `mujoco.rollout` on a persistent thread pool (the GIL
is released inside), one MjModel per env so domain randomisation is per env; `WarpBackend`
(vpa_drake/rl/warp_backend.py, the optional `gpu` extra) steps them as one batch of MuJoCo Warp worlds.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from mujoco import rollout

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.rl.mujoco_model import control_substeps, load_model
from vpa_drake.sim.scenario import MujocoPhysics

if TYPE_CHECKING:
    from vpa_drake.rl.config import EnvConfig

# Name prefixes of the sensors appended to the model (sensordata order: keypoints, foot velocities, torques,
# foot normal forces, arm-to-body distances).
KEYPOINT_SENSOR = "kp_"
FOOT_VEL_SENSOR = "footvel_"
FOOT_FORCE_SENSOR = "touch_"
FEET = (robot.FOOT_BODIES["left"], robot.FOOT_BODIES["right"])
# Each foot's touch sensor zone (foot body frame, m): a box around the four sole spheres and below them, so it
# holds every sole contact point (MuJoCo's touch sums the normal forces of the foot's contacts inside its site).
SOLE_ZONE_HALF_SIZE = (0.11, 0.05, 0.025)
SOLE_ZONE_CENTRE = (0.035, 0.0, -0.03)
# Self-collision seen by the env: the signed distance of each arm body of robot.SELF_COLLISION_ARMS to the trunk
# (torso with head, pelvis), clipped to +-this (m). The model lets the robot pass through itself (as Drake does).
ARM_DISTANCE_CUTOFF_M = 0.05
ARM_DISTANCE_PAIRS = tuple((arm, body) for arm in robot.SELF_COLLISION_ARMS for body in ("torso_link", "pelvis"))


@dataclass
class PhysicsState:
    """What a backend reports after each control step (numpy or torch arrays, leading axis = env).

    keypoints, foot_vel and torque are MuJoCo sensors, which mj_step evaluates before it integrates: they
    describe the state one physics substep (5 ms) before qpos / qvel, as a sensor sampled before the
    control update would. A single-env controller computing keypoints from the current qpos differs by
    that much (a few mm on a swinging hand): only the teacher's privileged group reads them.
    """

    qpos: np.ndarray  # (N, 30) robot.QPOS_NAMES order
    qvel: np.ndarray  # (N, 29) MuJoCo convention (world linear, body angular, joints)
    keypoints: np.ndarray  # (N, 14, 3) world positions of robot.KEYPOINT_NAMES
    foot_vel: np.ndarray  # (N, 2, 3) world linear velocity of the left and right foot bodies
    torque: np.ndarray  # (N, 23) actuator torques (N*m)
    foot_force: np.ndarray  # (N, 2) normal force on the left and right foot (N)
    foot_force_mean: np.ndarray  # (N, 2) its mean over the physics steps of the last control step (impulse / period)
    arm_distance: np.ndarray  # (N, len(ARM_DISTANCE_PAIRS)) signed arm-to-trunk distances (m, negative: inside)


def add_env_sensors(spec: mujoco.MjSpec) -> None:
    """Add the sensors the env reads: keypoint body positions, foot velocities, actuator torques."""
    for name, body in robot.KEYPOINT_BODIES.items():
        spec.add_sensor(
            name=KEYPOINT_SENSOR + name,
            type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
            objtype=mujoco.mjtObj.mjOBJ_XBODY,
            objname=body,
        )
    for body in FEET:
        spec.add_sensor(
            name=FOOT_VEL_SENSOR + body,
            type=mujoco.mjtSensor.mjSENS_FRAMELINVEL,
            objtype=mujoco.mjtObj.mjOBJ_XBODY,
            objname=body,
        )
    for joint in robot.JOINT_NAMES:
        spec.add_sensor(
            name="tau_" + joint,
            type=mujoco.mjtSensor.mjSENS_ACTUATORFRC,
            objtype=mujoco.mjtObj.mjOBJ_ACTUATOR,
            objname=joint.removesuffix("_joint"),
        )
    for side, body in robot.FOOT_BODIES.items():
        spec.body(body).add_site(
            name=f"{side}_sole_zone",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(SOLE_ZONE_HALF_SIZE),
            pos=list(SOLE_ZONE_CENTRE),
            group=5,
        )
        spec.add_sensor(
            name=FOOT_FORCE_SENSOR + side,
            type=mujoco.mjtSensor.mjSENS_TOUCH,
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            objname=f"{side}_sole_zone",
        )
    for arm, body in ARM_DISTANCE_PAIRS:
        spec.add_sensor(
            name=f"dist_{arm}_{body}",
            type=mujoco.mjtSensor.mjSENS_GEOMDIST,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            objname=arm,
            reftype=mujoco.mjtObj.mjOBJ_BODY,
            refname=body,
            cutoff=ARM_DISTANCE_CUTOFF_M,
        )


_NK = len(robot.KEYPOINT_NAMES)
SENSOR_KEYPOINTS = slice(0, 3 * _NK)
SENSOR_FOOT_VEL = slice(3 * _NK, 3 * _NK + 6)
SENSOR_TORQUE = slice(3 * _NK + 6, 3 * _NK + 6 + robot.NUM_JOINTS)
SENSOR_FOOT_FORCE = slice(SENSOR_TORQUE.stop, SENSOR_TORQUE.stop + 2)
SENSOR_ARM_DISTANCE = slice(SENSOR_FOOT_FORCE.stop, SENSOR_FOOT_FORCE.stop + len(ARM_DISTANCE_PAIRS))


@dataclass
class ModelDraw:
    """Values of the randomised model fields for the envs of one `randomize` call (leading axis: those envs)."""

    friction: np.ndarray  # (n,) sliding friction of every geom
    body_mass: np.ndarray  # (n, nbody)
    body_inertia: np.ndarray  # (n, nbody, 3)
    kp: np.ndarray  # (n, nu) position gain: actuator_gainprm[:, 0] = kp, actuator_biasprm[:, 1] = -kp
    kd: np.ndarray  # (n, nu) velocity gain: actuator_biasprm[:, 2] = -kd
    forcerange: np.ndarray  # (n, nu, 2)


class BatchedBackend:
    """What every backend shares: the G1 model with the env's sensors, the host state arrays the env reads, and
    the joint targets held over each control step. Subclasses step the physics (`step`, `set_state`,
    `randomize`, `close`)."""

    def __init__(self, physics: MujocoPhysics, num_envs: int) -> None:
        self.base = load_model(physics, edit=add_env_sensors)
        self.substeps = control_substeps(physics)
        self.num_envs = num_envs
        self.spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.nstate = mujoco.mj_stateSize(self.base, self.spec)
        self.full = np.zeros((num_envs, self.nstate))
        self.sensors = np.zeros((num_envs, self.base.nsensordata))
        self.foot_force_mean = np.zeros((num_envs, 2))
        self._control = np.zeros((num_envs, self.substeps, self.base.nu))
        # Columns of qpos and qvel in the FULLPHYSICS state rows (time, qpos, qvel, ...).
        self._qpos = slice(1, 1 + self.base.nq)
        self._qvel = slice(1 + self.base.nq, 1 + self.base.nq + self.base.nv)
        self._robot_bodies = np.arange(1, self.base.nbody)  # every body but the world
        self._palms = np.array(
            [
                mujoco.mj_name2id(self.base, mujoco.mjtObj.mjOBJ_BODY, robot.KEYPOINT_BODIES[f"{s}_wrist"])
                for s in ("left", "right")
            ]
        )

    @property
    def state(self) -> PhysicsState:
        """Views of the current state (float64 numpy, no copies)."""
        return self.state_of(self.full, self.sensors, self.foot_force_mean)

    def state_of(self, full, sensors, foot_force_mean) -> PhysicsState:
        """Views into arrays shaped like `full`, `sensors` and `foot_force_mean` (e.g. float32 torch copies)."""
        n = self.num_envs
        return PhysicsState(
            qpos=full[:, self._qpos],
            qvel=full[:, self._qvel],
            keypoints=sensors[:, SENSOR_KEYPOINTS].reshape(n, _NK, 3),
            foot_vel=sensors[:, SENSOR_FOOT_VEL].reshape(n, 2, 3),
            torque=sensors[:, SENSOR_TORQUE],
            foot_force=sensors[:, SENSOR_FOOT_FORCE],
            foot_force_mean=foot_force_mean,
            arm_distance=sensors[:, SENSOR_ARM_DISTANCE],
        )

    @property
    def ctrl(self) -> np.ndarray:
        """The joint targets held during the last step (N, 23)."""
        return self._control[:, -1]

    def hold(self, ctrl: np.ndarray) -> None:
        """Make `ctrl` (N, 23) the joint targets of the last step (what a latent step holds first; for a resume)."""
        self._control[:] = np.asarray(ctrl, dtype=np.float64)[:, None, :]

    def _set_targets(self, ctrl: np.ndarray, latency_substeps: np.ndarray | None) -> None:
        """Fill the per-substep targets (N, substeps, 23) of the next control step: `ctrl`, except that with
        `latency_substeps` (N,) an env keeps its previous targets for that many physics steps first."""
        previous = self._control[:, -1].copy()
        self._control[:] = np.asarray(ctrl, dtype=np.float64)[:, None, :]
        if latency_substeps is not None:
            late = np.arange(self.substeps)[None, :] < np.asarray(latency_substeps)[:, None]  # (N, substeps)
            self._control[late] = np.broadcast_to(previous[:, None, :], self._control.shape)[late]

    def add_root_velocity(self, env_ids: np.ndarray, delta: np.ndarray) -> None:
        """A push: add `delta` (len(env_ids), 3) m/s to the root linear velocity of envs `env_ids`."""
        self.full[env_ids, self._qvel.start : self._qvel.start + 3] += delta

    def _draw(
        self,
        friction: np.ndarray,
        mass_scale: np.ndarray,
        kp_scale: np.ndarray,
        kd_scale: np.ndarray,
        strength: np.ndarray,
        payload_kg: np.ndarray,
    ) -> ModelDraw:
        """The randomised field values (arguments as `randomize`'s): one formula for every backend."""
        n, b = len(friction), self._robot_bodies
        mass = np.repeat(self.base.body_mass[None], n, axis=0)
        inertia = np.repeat(self.base.body_inertia[None], n, axis=0)
        mass[:, b] = self.base.body_mass[b] * mass_scale
        inertia[:, b] = self.base.body_inertia[b] * mass_scale[:, :, None]
        mass[:, self._palms] += (
            np.asarray(payload_kg)[:, None] / 2
        )  # a point mass at each wrist body's origin, near the palm
        kp0 = self.base.actuator_gainprm[:, 0]
        kd0 = -self.base.actuator_biasprm[:, 2]
        return ModelDraw(
            friction=np.asarray(friction, dtype=np.float64),
            body_mass=mass,
            body_inertia=inertia,
            kp=kp0 * kp_scale,
            kd=kd0 * kd_scale,
            forcerange=self.base.actuator_forcerange * strength[:, :, None],
        )


class MujocoBackend(BatchedBackend):
    """CPU MuJoCo: `num_envs` G1s, one MjModel each (randomisable), stepped by `mujoco.rollout` threads."""

    def __init__(self, physics: MujocoPhysics, num_envs: int, nthread: int = 2) -> None:
        super().__init__(physics, num_envs)
        self.models = [copy.deepcopy(self.base) for _ in range(num_envs)]  # randomised separately
        self.datas = [mujoco.MjData(self.base) for _ in range(max(nthread, 1))]
        self.pool = rollout.Rollout(nthread=nthread)
        self.warmstart = np.zeros((num_envs, self.base.nv))
        self._out_state = np.zeros((num_envs, self.substeps, self.nstate))
        self._out_sensors = np.zeros((num_envs, self.substeps, self.base.nsensordata))

    def step(self, ctrl: np.ndarray, latency_substeps: np.ndarray | None = None) -> None:
        """Hold joint targets `ctrl` (N, 23) for one control period (`substeps` physics steps); with
        `latency_substeps` (N,) an env keeps its previous targets for that many physics steps first."""
        self._set_targets(ctrl, latency_substeps)
        self.pool.rollout(
            self.models,
            self.datas,
            self.full,
            self._control,
            nstep=self.substeps,
            initial_warmstart=self.warmstart,
            state=self._out_state,
            sensordata=self._out_sensors,
            control_spec=mujoco.mjtState.mjSTATE_CTRL.value,
            skip_checks=True,
        )
        self.full[:] = self._out_state[:, -1]
        self.sensors[:] = self._out_sensors[:, -1]
        self._out_sensors[:, :, SENSOR_FOOT_FORCE].mean(axis=1, out=self.foot_force_mean)

    def set_state(self, env_ids: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Place envs `env_ids` at (qpos, qvel) and recompute their sensors (forward dynamics)."""
        data = self.datas[0]
        for k, i in enumerate(env_ids):
            data.time, data.qpos[:], data.qvel[:], data.qacc_warmstart[:] = 0.0, qpos[k], qvel[k], 0.0
            data.ctrl[:] = qpos[k][robot.QPOS_JOINTS]
            self._control[i] = data.ctrl
            mujoco.mj_forward(self.models[i], data)
            mujoco.mj_getState(self.models[i], data, self.full[i], self.spec)
            self.sensors[i] = data.sensordata
            self.foot_force_mean[i] = data.sensordata[SENSOR_FOOT_FORCE]

    def randomize(
        self,
        env_ids: np.ndarray,
        friction: np.ndarray,
        mass_scale: np.ndarray,
        kp_scale: np.ndarray,
        kd_scale: np.ndarray,
        strength: np.ndarray,
        payload_kg: np.ndarray,
    ) -> None:
        """Per-env floor/foot friction, link-mass scale (per body), PD gain scale and motor strength (effort-limit
        scale) per joint, and a payload (kg) split between the two palms.

        friction (n,), mass_scale (n, nbody-1), kp_scale, kd_scale and strength (n, 23), payload_kg (n,).
        """
        draw = self._draw(friction, mass_scale, kp_scale, kd_scale, strength, payload_kg)
        for k, i in enumerate(env_ids):
            m = self.models[i]
            m.geom_friction[:, 0] = draw.friction[k]
            m.body_mass[:] = draw.body_mass[k]
            m.body_inertia[:] = draw.body_inertia[k]
            m.actuator_gainprm[:, 0] = draw.kp[k]
            m.actuator_biasprm[:, 1] = -draw.kp[k]
            m.actuator_biasprm[:, 2] = -draw.kd[k]
            m.actuator_forcerange[:] = draw.forcerange[k]

    def close(self) -> None:
        """Stop the thread pool."""
        self.pool.close()


def make_backend(cfg: EnvConfig) -> BatchedBackend:
    """The physics backend `cfg.backend` names: C MuJoCo threads, or MuJoCo Warp on `cfg.device`."""
    if cfg.backend == "warp":
        try:
            from vpa_drake.rl.warp_backend import WarpBackend  # the optional `gpu` extra
        except ImportError as err:
            raise InputError(f"env.backend warp needs MuJoCo Warp ({err}): pip install -e .[gpu]") from err
        return WarpBackend(cfg.physics, cfg.num_envs, device=cfg.device)
    return MujocoBackend(cfg.physics, cfg.num_envs, cfg.nthread)
