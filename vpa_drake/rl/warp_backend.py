"""MuJoCo Warp backend: the same G1 model, sensors and host state as `MujocoBackend`, stepped as one batch of worlds
on a Warp device (a CUDA GPU, or the CPU). Needs the optional extra: `pip install -e .[gpu]`.

The env reads the same float64 host arrays from either backend (`full` in FULLPHYSICS layout, `sensors`,
`foot_force_mean`), so observations, rewards, checkpoints and resumes are one code path. Each control step
uploads qpos, qvel and the per-substep joint targets, runs the substeps (one CUDA graph on a GPU), and downloads
the state, the last substep's sensors and the foot forces of every substep. Warp arrays are read and written
through torch views of the same memory (`wp.to_torch`, no copies between the two); the remaining copies are the
host <-> device transfers (on the CPU device: memcpy).

What differs from the C backend:
- Precision: MuJoCo Warp computes in float32 (C MuJoCo in float64); tests/rl/test_warp_backend.py states how far
  the two drift apart.
- Randomisation: C MuJoCo keeps one MjModel per env; MuJoCo Warp keeps one Model whose randomised fields (geom
  friction, body masses and inertias, PD gains, force ranges) carry a leading world axis (`put_model`'s
  `batch_sizes`). Only fields with a world axis can differ per env. Derived constants (subtree masses, inverse
  weights) stay the nominal model's in both backends: neither recomputes them after a draw.
- Contacts and constraint rows have fixed capacities per world (MuJoCo Warp preallocates them); an overflow
  would drop contacts, so it stops the run with an error instead.
"""

from __future__ import annotations

import mujoco
import mujoco_warp as mjw
import numpy as np
import torch
import warp as wp

from vpa_drake import robot
from vpa_drake.errors import InputError
from vpa_drake.rl.backend import SENSOR_FOOT_FORCE, BatchedBackend
from vpa_drake.sim.scenario import MujocoPhysics

wp.config.quiet = True  # no banner or per-module lines on stdout (vpa's output is its own)

# Model fields that differ per env (a leading world axis in the Warp model).
RANDOMIZED_FIELDS = (
    "geom_friction",
    "body_mass",
    "body_inertia",
    "actuator_gainprm",
    "actuator_biasprm",
    "actuator_forcerange",
)
# Overflow flags that mean a buffer was too small (the step's result is wrong). The solver's iteration and line-search
# limits are not among them: C MuJoCo stops at the same limits (the scene's iterations / ls_iterations) and goes on,
# and so does Warp; under the stiffer contact (0.01 s) a tracking run reaches the line-search limit.
CAPACITY_OVERFLOW = ~(int(mjw.OverflowType.ITERATIONS) | int(mjw.OverflowType.LS_ITERATIONS))
# Most contacts one collision geom makes with the floor plane (MuJoCo's plane colliders), by geom type.
_PLANE_CONTACTS = {mujoco.mjtGeom.mjGEOM_SPHERE: 1, mujoco.mjtGeom.mjGEOM_CAPSULE: 2, mujoco.mjtGeom.mjGEOM_BOX: 4}


def contact_capacity(model: mujoco.MjModel) -> tuple[int, int]:
    """(contacts, constraint rows) per world that always suffice.

    Contacts: every robot collision geom on the floor at once (the robot does not collide with itself), plus the
    geom pairs of the arm-to-trunk distance sensors, which MuJoCo Warp collides in the same buffers (up to 8 for a
    box pair, else 4). Rows: pyramidal friction rows of the floor contacts and every joint at its limit.
    """
    robot_geoms = [g for g in range(model.ngeom) if model.geom_contype[g] and model.geom_bodyid[g] > 0]
    floor = sum(_PLANE_CONTACTS.get(model.geom_type[g], 4) for g in robot_geoms)
    pairs = set()
    for s in np.flatnonzero(model.sensor_type == mujoco.mjtSensor.mjSENS_GEOMDIST):
        geoms = [
            range(model.body_geomadr[b], model.body_geomadr[b] + model.body_geomnum[b])
            for b in (model.sensor_objid[s], model.sensor_refid[s])
        ]
        pairs |= {(min(a, b), max(a, b)) for a in geoms[0] for b in geoms[1]}
    box = mujoco.mjtGeom.mjGEOM_BOX
    sensed = sum(8 if model.geom_type[a] == box and model.geom_type[b] == box else 4 for a, b in pairs)
    rows_per_contact = 2 * (int(model.geom_condim[robot_geoms].max()) - 1)  # pyramidal cone
    return floor + sensed, floor * rows_per_contact + int(model.jnt_limited.sum())


class WarpBackend(BatchedBackend):
    """MuJoCo Warp: `num_envs` G1 worlds in one batched model on `device` ("cpu", "cuda", "cuda:N")."""

    def __init__(self, physics: MujocoPhysics, num_envs: int, device: str = "cuda") -> None:
        super().__init__(physics, num_envs)
        if self.nstate != 1 + self.base.nq + self.base.nv:
            raise RuntimeError("WarpBackend moves time, qpos and qvel only; the model has more FULLPHYSICS state")
        if device.startswith("cuda") and not (wp.is_cuda_available() and torch.cuda.is_available()):
            raise InputError(f"device {device!r}: Warp or torch sees no CUDA GPU here (use device: cpu)")
        self.device = wp.get_device(device)
        self._torch_device = torch.device("cuda", self.device.ordinal) if self.device.is_cuda else torch.device("cpu")
        nconmax, njmax = contact_capacity(self.base)
        with wp.ScopedDevice(self.device):
            self.model = mjw.put_model(self.base, batch_sizes={f: num_envs for f in RANDOMIZED_FIELDS})
            self.data = mjw.make_data(self.base, nworld=num_envs, nconmax=nconmax, njmax=njmax)
            self._ctrl_seq = wp.zeros((self.substeps, num_envs, self.base.nu), dtype=float)
            self._sensor_seq = wp.zeros((self.substeps, num_envs, self.base.nsensordata), dtype=float)
        d, m = self.data, self.model
        self._d = {
            name: wp.to_torch(getattr(d, name))
            for name in ("time", "qpos", "qvel", "ctrl", "qacc_warmstart", "sensordata", "overflow")
        }
        self._m = {name: wp.to_torch(getattr(m, name)) for name in RANDOMIZED_FIELDS}
        self._ctrl_seq_t, self._sensor_seq_t = wp.to_torch(self._ctrl_seq), wp.to_torch(self._sensor_seq)
        self._graph = None  # the substeps as a CUDA graph, captured at the first step

    # ----- torch <-> warp ordering (CUDA: torch and warp use their own streams) -----
    def _torch_done(self) -> None:
        if self.device.is_cuda:
            torch.cuda.current_stream(self._torch_device).synchronize()

    def _warp_done(self) -> None:
        if self.device.is_cuda:
            wp.synchronize_device(self.device)

    def _ids(self, env_ids: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(np.asarray(env_ids), dtype=torch.long, device=self._torch_device)

    def _put(self, values: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(np.asarray(values), dtype=torch.float32).to(self._torch_device)

    # ----- the backend interface -----
    def _substeps(self) -> None:
        for s in range(self.substeps):
            wp.copy(self.data.ctrl, self._ctrl_seq[s])
            mjw.step(self.model, self.data)
            wp.copy(self._sensor_seq[s], self.data.sensordata)

    def _run_substeps(self) -> None:
        with wp.ScopedDevice(self.device):
            if not self.device.is_cuda:
                self._substeps()
                return
            if self._graph is None:
                self._substeps()  # loads every kernel module before the capture
                wp.synchronize_device(self.device)
                with wp.ScopedCapture(device=self.device) as capture:
                    self._substeps()
                self._graph = capture.graph
                return  # ran the substeps once already (the capture only records them)
            wp.capture_launch(self._graph)

    def step(self, ctrl: np.ndarray, latency_substeps: np.ndarray | None = None) -> None:
        """Hold joint targets `ctrl` (N, 23) for one control period (`substeps` physics steps); with
        `latency_substeps` (N,) an env keeps its previous targets for that many physics steps first."""
        self._set_targets(ctrl, latency_substeps)
        self._ctrl_seq_t.copy_(self._put(self._control.transpose(1, 0, 2)))
        self._d["time"].copy_(self._put(self.full[:, 0]))
        self._d["qpos"].copy_(self._put(self.full[:, self._qpos]))
        self._d["qvel"].copy_(self._put(self.full[:, self._qvel]))
        self._d["qacc_warmstart"].zero_()  # as the C backend: each control step starts the solver cold (exact resume)
        self._torch_done()
        self._run_substeps()
        self._warp_done()
        overflow = int(np.bitwise_or.reduce(self._d["overflow"].cpu().numpy())) & CAPACITY_OVERFLOW
        if overflow:
            names = [f.name for f in mjw.OverflowType if overflow & int(f)]
            raise RuntimeError(f"MuJoCo Warp ran out of capacity ({', '.join(names)}; contact_capacity)")
        self.full[:, 0] = self._d["time"].cpu().numpy()
        self.full[:, self._qpos] = self._d["qpos"].cpu().numpy()
        self.full[:, self._qvel] = self._d["qvel"].cpu().numpy()
        self.sensors[:] = self._sensor_seq_t[-1].cpu().numpy()
        self.foot_force_mean[:] = self._sensor_seq_t[:, :, SENSOR_FOOT_FORCE].cpu().double().mean(0).numpy()

    def set_state(self, env_ids: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Place envs `env_ids` at (qpos, qvel) and recompute their sensors (forward dynamics)."""
        if len(env_ids) == 0:
            return
        ids, qpos = self._ids(env_ids), np.asarray(qpos)
        self._d["time"][ids] = 0.0
        self._d["qpos"][ids] = self._put(qpos)
        self._d["qvel"][ids] = self._put(qvel)
        self._d["ctrl"][ids] = self._put(qpos[:, robot.QPOS_JOINTS])
        self._d["qacc_warmstart"][ids] = 0.0
        self._torch_done()
        with wp.ScopedDevice(self.device):
            mjw.forward(self.model, self.data)  # every world; only those placed are read back
        self._warp_done()
        self._control[env_ids] = qpos[:, None, robot.QPOS_JOINTS]
        self.full[env_ids, 0] = 0.0
        self.full[env_ids, self._qpos] = self._d["qpos"][ids].cpu().numpy()
        self.full[env_ids, self._qvel] = self._d["qvel"][ids].cpu().numpy()
        self.sensors[env_ids] = self._d["sensordata"][ids].cpu().numpy()
        self.foot_force_mean[env_ids] = self.sensors[env_ids][:, SENSOR_FOOT_FORCE]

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
        scale) per joint, and a payload (kg) split between the two palms (arguments as MujocoBackend.randomize)."""
        if len(env_ids) == 0:
            return
        draw = self._draw(friction, mass_scale, kp_scale, kd_scale, strength, payload_kg)
        ids, m = self._ids(env_ids), self._m
        m["geom_friction"][ids, :, 0] = self._put(draw.friction)[:, None]
        m["body_mass"][ids] = self._put(draw.body_mass)
        m["body_inertia"][ids] = self._put(draw.body_inertia)
        m["actuator_gainprm"][ids, :, 0] = self._put(draw.kp)
        m["actuator_biasprm"][ids, :, 1] = -self._put(draw.kp)
        m["actuator_biasprm"][ids, :, 2] = -self._put(draw.kd)
        m["actuator_forcerange"][ids] = self._put(draw.forcerange)
        self._torch_done()

    def close(self) -> None:
        """Drop the captured graph (the device arrays go with the object)."""
        self._graph = None
