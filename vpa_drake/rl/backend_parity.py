"""How closely a physics backend follows C MuJoCo: a tracking run in the env (C backend, a policy acting) is
replayed on the candidate backend with the same randomisation draws, latencies and joint targets.

Two figures per quantity: `step_*`, the largest difference after one control step when the candidate starts
each step from the C state (the models' agreement, free of chaos), and `free_*`, the difference along an
open-loop replay of the same targets from the same start (how fast the two trajectories drift apart).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import torch

from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.rl.backend import BatchedBackend, PhysicsState, make_backend
from vpa_drake.rl.config import EnvConfig
from vpa_drake.rl.env import TrackingEnv
from vpa_drake.rl.export import Policy

QUANTITIES = ("root_pos_m", "joint_pos_rad", "joint_vel_radps", "keypoint_m", "foot_force_n")


def state_difference(a: PhysicsState, b: PhysicsState) -> dict[str, np.ndarray]:
    """Per-env largest absolute differences between two states (QUANTITIES, each (N,))."""
    return {
        "root_pos_m": np.abs(a.qpos[:, :3] - b.qpos[:, :3]).max(1),
        "joint_pos_rad": np.abs(a.qpos[:, 7:] - b.qpos[:, 7:]).max(1),
        "joint_vel_radps": np.abs(a.qvel[:, 6:] - b.qvel[:, 6:]).max(1),
        "keypoint_m": np.linalg.norm(a.keypoints - b.keypoints, axis=-1).max(1),
        "foot_force_n": np.abs(a.foot_force_mean - b.foot_force_mean).max(1),
    }


def _draws(env: TrackingEnv) -> tuple:
    d = {k: v.double().numpy() for k, v in env.dr.items()}
    return d["friction"], d["mass_scale"], d["kp_scale"], d["kd_scale"], d["strength"], d["payload_kg"]


def _mirror(candidate: BatchedBackend, env: TrackingEnv) -> None:
    """Give `candidate` the env's current state, held targets and randomisation draws."""
    candidate.randomize(np.arange(env.num_envs), *_draws(env))
    candidate.full[:] = env.backend.full
    candidate.hold(env.backend.ctrl)


def compare_backends(
    cfg: EnvConfig,
    candidate_cfg: EnvConfig,
    motions: list[RobotMotion],
    policy: Policy,
    steps: int,
    seed: int = 0,
    checkpoints: tuple[int, ...] = (),
) -> dict:
    """Run `policy` for `steps` control steps in the env on cfg's backend (no resets, no pushes) and replay them on
    candidate_cfg's backend; {step_<quantity>: max over steps and envs, free_<quantity>: max over envs at the
    last step, free_<quantity>_at: {step: value} for `checkpoints`}.

    Both configs must describe the same physics (num_envs, randomisation); only backend and device may differ.
    """
    cfg = dataclasses.replace(cfg, randomization=dataclasses.replace(cfg.randomization, push_interval_s=0.0))
    env = TrackingEnv(cfg, motions, seed=seed)
    env.auto_reset = False
    candidate_cfg = dataclasses.replace(candidate_cfg, num_envs=cfg.num_envs)
    stepped, free = make_backend(candidate_cfg), make_backend(candidate_cfg)
    try:
        _mirror(free, env)
        _mirror(stepped, env)
        step_max = dict.fromkeys(QUANTITIES, 0.0)
        free_at: dict[str, dict[int, float]] = {q: {} for q in QUANTITIES}
        obs = env.get_observations()
        for t in range(1, steps + 1):
            before, held = env.backend.full.copy(), env.backend.ctrl.copy()
            latency = env.dr["latency_substeps"].long().numpy()
            obs, *_ = env.step(policy(torch.cat([obs[g] for g in policy.input_groups], dim=-1)))
            target = env.backend.ctrl.copy()
            stepped.full[:] = before
            stepped.hold(held)
            stepped.step(target, latency)
            for q, v in state_difference(stepped.state, env.backend.state).items():
                step_max[q] = max(step_max[q], float(v.max()))
            free.step(target, latency)
            if t in checkpoints or t == steps:
                for q, v in state_difference(free.state, env.backend.state).items():
                    free_at[q][t] = float(v.max())
    finally:
        env.close()
        stepped.close()
        free.close()
    return {
        **{f"step_{q}": v for q, v in step_max.items()},
        **{f"free_{q}": free_at[q][steps] for q in QUANTITIES},
        **{f"free_{q}_at": free_at[q] for q in QUANTITIES},
    }
