"""The G1 motion-tracking vector env (rsl_rl's VecEnv contract), with a pluggable physics backend.

Each env tracks a reference clip from a random phase (reference state initialisation). The action is a
residual: joint target = reference joint position at the next control step + action_scale * output, held by
the PD actuators for one control period. Observation, reward and termination math is batched torch over all
envs (obs.py, rewards.py, terminations.py); the backend only fills the state arrays. One torch.Generator,
seeded from the config, drives every random draw (phases, clips, domain randomisation, pushes).
"""

from __future__ import annotations

import torch
from tensordict import TensorDict

from vpa_drake import robot
from vpa_drake.contact import loaded_now
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.rl import obs as O
from vpa_drake.rl.backend import BatchedBackend, PhysicsState, make_backend
from vpa_drake.rl.config import EnvConfig
from vpa_drake.rl.motion_lib import MotionFrame, MotionLibrary
from vpa_drake.rl.rewards import RewardInputs, compute_terms, soft_limits, total_reward
from vpa_drake.rl.sampling import StartSampler
from vpa_drake.rl.terminations import failures

_ANKLES = [robot.KEYPOINT_NAMES.index(f"{side}_ankle") for side in ("left", "right")]
# The ankle keypoint's height when its sole is flat on the ground (the sole spheres' bottoms below the ankle).
_FLAT_ANKLE_HEIGHT_M = -(robot.SOLE_SPHERES[0][2] - robot.SOLE_SPHERE_RADIUS)


class TrackingEnv:
    """N G1s tracking reference clips. `step(actions)` -> (obs, rewards, dones, extras) as rsl_rl expects."""

    def __init__(
        self,
        cfg: EnvConfig,
        motions: list[RobotMotion],
        seed: int = 0,
        backend: BatchedBackend | None = None,
        groups: tuple[str, ...] = O.ALL_GROUPS,
        clip_groups: list[int] | None = None,
    ) -> None:
        """`clip_groups`: each motion's index into `cfg.shares` (-1: the rest; default: all), as
        `clips.load_training_clips` gives them."""
        self.cfg = cfg
        self.num_envs = cfg.num_envs
        self.num_actions = robot.NUM_JOINTS
        self.device = "cpu"
        self.dt = robot.CONTROL_PERIOD_S
        self.max_episode_length = int(round(cfg.episode_length_s / self.dt))
        self.lib = MotionLibrary(motions)
        self.backend = backend or make_backend(cfg)
        self.gen = torch.Generator().manual_seed(seed)
        self.limits = soft_limits(cfg.reward_scales.soft_joint_limit)
        n, nb = self.num_envs, self.backend.base.nbody - 1
        self._full = torch.from_numpy(self.backend.full)
        self._sensors = torch.from_numpy(self.backend.sensors)
        self._force_mean = torch.from_numpy(self.backend.foot_force_mean)
        self.clip = torch.zeros(n, dtype=torch.long)
        self.time = torch.zeros(n)
        self.episode_length_buf = torch.zeros(n, dtype=torch.long)
        self.prev_action = torch.zeros(n, self.num_actions)
        unknown = sorted(set(groups) - set(O.ALL_GROUPS))
        if unknown:
            raise ValueError(f"unknown observation groups {unknown} (known: {list(O.ALL_GROUPS)})")
        self.groups = tuple(groups)  # the observation groups step() returns (fewer: less work per step)
        self.history = O.ProprioHistory(
            n, max((O.HISTORY_FRAMES[g] for g in groups if g in O.HISTORY_FRAMES), default=1)
        )
        # Evaluation turns this off to see the final state of an episode instead of the next one's start.
        self.auto_reset = True
        self.dr = {
            "friction": torch.ones(n),
            "mass_scale": torch.ones(n, nb),
            "kp_scale": torch.ones(n, self.num_actions),
            "kd_scale": torch.ones(n, self.num_actions),
            "strength": torch.ones(n, self.num_actions),
            "payload_kg": torch.zeros(n),
            "latency_substeps": torch.zeros(n),
        }
        self._noise = O.proprio_noise_scale() * cfg.randomization.obs_noise * float(cfg.randomization.enabled)
        self.sampler = StartSampler(self.lib, cfg.sampling, clip_groups, tuple(cfg.shares.values()))
        self._reset(torch.arange(n))
        self._obs = self._observe(torch.arange(n))

    # ----- state read from the backend -----
    def _robot(self) -> PhysicsState:
        """The backend's state as float32 torch views (one conversion per array)."""
        return self.backend.state_of(self._full.float(), self._sensors.float(), self._force_mean.float())

    def reference(self, dt_ahead: float = 0.0) -> MotionFrame:
        """Each env's reference frame at its current time + dt_ahead."""
        return self.lib.frame(self.clip, self.time + dt_ahead)

    def _observe(self, reset_ids: torch.Tensor, push: bool = True) -> TensorDict:
        """Observation groups; the new proprioception joins the history (reset envs: fills it)."""
        r = self._robot()
        self._target_ref = self.reference(self.dt)  # the frame the next action aims at
        x = O.ObsInputs.from_state(r.qpos, r.qvel, self.prev_action, self._target_ref, r.keypoints)
        proprio = O.observe("proprioception", x)
        if self._noise.any():
            proprio = proprio + self._noise * (2 * torch.rand(proprio.shape, generator=self.gen) - 1)
        if push:
            self.history.push(proprio)
        self.history.reset(reset_ids, proprio[reset_ids])
        out = {
            g: self.history.flat(O.HISTORY_FRAMES[g])
            if g in O.HISTORY_FRAMES
            else proprio
            if g == "proprioception"
            else O.observe(g, x)
            for g in self.groups
        }
        return TensorDict(out, batch_size=[self.num_envs])

    def get_observations(self) -> TensorDict:
        """The current observation groups (TensorDict, batch = envs)."""
        return self._obs

    # ----- resets and randomisation -----
    def _rand(self, *shape: int, low: float = 0.0, high: float = 1.0) -> torch.Tensor:
        return low + (high - low) * torch.rand(*shape, generator=self.gen)

    def _reset(self, ids: torch.Tensor) -> None:
        if len(ids) == 0:
            return
        clip, time = self.sampler.sample(len(ids), self.gen)
        self.place(ids, clip, time)

    def place(self, ids: torch.Tensor, clip: torch.Tensor, time: torch.Tensor) -> None:
        """Start envs `ids` on the reference state of `clip` at `time` (s), re-drawing domain randomisation."""
        k = len(ids)
        self.clip[ids], self.time[ids] = clip, time
        ref = self.lib.frame(clip, time)
        self.episode_length_buf[ids] = 0
        self.prev_action[ids] = 0.0
        rc = self.cfg.randomization
        if rc.enabled:
            self.dr["friction"][ids] = self._rand(k, low=rc.friction[0], high=rc.friction[1])
            for key, rng in (
                ("mass_scale", rc.link_mass_scale),
                ("kp_scale", rc.kp_scale),
                ("kd_scale", rc.kd_scale),
                ("strength", rc.motor_strength),
            ):
                self.dr[key][ids] = self._rand(k, self.dr[key].shape[1], low=rng[0], high=rng[1])
            self.dr["payload_kg"][ids] = self._rand(k, low=rc.hand_payload_kg[0], high=rc.hand_payload_kg[1])
            physics_dt = self.dt / self.backend.substeps
            self.dr["latency_substeps"][ids] = torch.floor(
                self._rand(k, low=rc.latency_s[0], high=rc.latency_s[1]) / physics_dt + 0.5
            )
            self._apply_randomization(ids)
        self.backend.set_state(ids.numpy(), ref.qpos.double().numpy(), ref.qvel.double().numpy())

    def _apply_randomization(self, ids: torch.Tensor) -> None:
        d = {key: v[ids].double().numpy() for key, v in self.dr.items()}
        self.backend.randomize(
            ids.numpy(), d["friction"], d["mass_scale"], d["kp_scale"], d["kd_scale"], d["strength"], d["payload_kg"]
        )

    def _push(self) -> None:
        rc = self.cfg.randomization
        if not rc.enabled or rc.push_interval_s <= 0:
            return
        hit = torch.nonzero(self._rand(self.num_envs) < self.dt / rc.push_interval_s).flatten()
        if len(hit):
            delta = self._rand(len(hit), 3, low=-rc.push_velocity_mps, high=rc.push_velocity_mps)
            delta[:, 2] = 0.0
            self.backend.add_root_velocity(hit.numpy(), delta.double().numpy())

    # ----- the step -----
    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Apply policy outputs (N, 23) for one control period."""
        action = actions.detach().float().clamp(-self.cfg.action_clip, self.cfg.action_clip)
        ref = self._target_ref
        target = ref.joint_pos + self.cfg.action_scale * action
        self.backend.step(target.double().numpy(), self.dr["latency_substeps"].long().numpy())
        self.time += self.dt
        self.episode_length_buf += 1
        r = self._robot()
        qpos, qvel, kp = r.qpos, r.qvel, r.keypoints
        fails = failures(
            qpos[:, robot.QPOS_ROOT_POS],
            qpos[:, robot.QPOS_ROOT_QUAT],
            kp,
            ref.root_pos,
            ref.root_quat,
            ref.keypoints,
            self.cfg.terminations,
        )
        terminated = torch.stack(list(fails.values())).any(0)
        time_out = (self.time >= self.lib.duration[self.clip] - 0.5 * self.dt) | (
            self.episode_length_buf >= self.max_episode_length
        )
        time_out &= ~terminated
        terms = compute_terms(
            RewardInputs(
                joint_pos=qpos[:, robot.QPOS_JOINTS],
                ref_joint_pos=ref.joint_pos,
                keypoints=kp,
                ref_keypoints=ref.keypoints,
                root_lin_vel=qvel[:, robot.QVEL_ROOT_LINEAR],
                ref_root_lin_vel=ref.root_lin_vel,
                root_quat=qpos[:, robot.QPOS_ROOT_QUAT],
                ref_root_quat=ref.root_quat,
                contact=loaded_now(r.foot_force, robot.BODY_WEIGHT_N),
                ref_contact=ref.stance,
                foot_vel=r.foot_vel,
                foot_force_mean=r.foot_force_mean,
                ankle_height=kp[:, _ANKLES, 2] - _FLAT_ANKLE_HEIGHT_M,
                action=action,
                prev_action=self.prev_action,
                torque=r.torque,
                arm_distance=r.arm_distance,
                terminated=terminated,
            ),
            self.cfg.reward_scales,
            self.limits,
        )
        reward = total_reward(terms, self.cfg.reward_weights, self.dt)
        self.prev_action = action
        dones = terminated | time_out
        self.sampler.record(self.clip, self.time, terminated)
        logged = {
            **{f"/reward/{k}": v for k, v in terms.items()},
            **{f"/termination/{k}": v for k, v in fails.items()},
            "/metrics/keypoint_error_m": (kp - ref.keypoints).norm(dim=-1).mean(-1),
            "/metrics/joint_error_rad": (qpos[:, robot.QPOS_JOINTS] - ref.joint_pos).abs().mean(-1),
        }
        log = dict(zip(logged, torch.stack([v.float() for v in logged.values()]).mean(1).tolist(), strict=False))
        self._push()
        reset_ids = torch.nonzero(dones).flatten() if self.auto_reset else torch.zeros(0, dtype=torch.long)
        self._reset(reset_ids)
        self._obs = self._observe(reset_ids)
        return self._obs, reward, dones, {"time_outs": time_out, "log": log}

    # ----- exact resume -----
    def state_dict(self) -> dict:
        """Everything needed to continue bit-for-bit: physics state, buffers, randomisation, generator."""
        return {
            "full": self._full.clone(),
            "sensors": self._sensors.clone(),
            "clip": self.clip.clone(),
            "time": self.time.clone(),
            "episode_length": self.episode_length_buf.clone(),
            "prev_action": self.prev_action.clone(),
            "history": self.history.buffer.clone(),
            "dr": {k: v.clone() for k, v in self.dr.items()},
            "generator": self.gen.get_state(),
            "sampler": self.sampler.state_dict(),
            "ctrl": torch.from_numpy(self.backend.ctrl.copy()),
            "clip_frames": self.lib.num_frames.clone(),
            "obs": {k: v.clone() for k, v in self._obs.items()},
        }

    def same_clips(self, state: dict) -> bool:
        """Whether `state` (a `state_dict()`) was saved over the same clips (count and lengths) as this env's."""
        frames = state.get("clip_frames")
        return frames is not None and torch.equal(frames, self.lib.num_frames)

    def load_state_dict(self, state: dict) -> None:
        """Restore `state_dict()` output (same num_envs and clips)."""
        self._full[:] = state["full"]
        self._sensors[:] = state["sensors"]
        self.clip[:], self.time[:] = state["clip"], state["time"]
        self.episode_length_buf[:] = state["episode_length"]
        self.prev_action[:] = state["prev_action"]
        self.history.buffer[:] = state["history"]
        for k, v in state["dr"].items():
            self.dr[k][:] = v
        self.sampler.load_state_dict(state["sampler"])
        self._apply_randomization(torch.arange(self.num_envs))
        self.gen.set_state(state["generator"])
        self.backend.hold(state["ctrl"].numpy())
        self._target_ref = self.reference(self.dt)
        self._obs = TensorDict({k: v.clone() for k, v in state["obs"].items()}, batch_size=[self.num_envs])

    def close(self) -> None:
        """Release the backend's threads."""
        self.backend.close()
