"""Env steps/s of the G1 tracking env: raw physics limit vs the full loop with the teacher policy, same run.

The rollout phase of training (rsl_rl PPO `act` = actor sample + critic value, `TrackingEnv.step`,
`process_env_step`) runs for --steps control steps; the time spent inside the physics backend
(`mujoco.rollout` over all envs) is timed separately on the very same steps, so the physics limit is that of
the same model in the same states. Then one PPO update on that rollout is timed. Usage:

    python bench/bench_rl_env.py [--envs 256] [--steps 96]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import time

import torch

from vpa_drake.rl.config import EnvConfig, TrainConfig
from vpa_drake.rl.env import TrackingEnv
from vpa_drake.rl.clips import load_clips
from vpa_drake.rl.train import rsl_config


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=256)
    parser.add_argument("--steps", type=int, default=96)
    parser.add_argument("--nthread", type=int, default=2)
    parser.add_argument("--torch-threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.torch_threads)
    from rsl_rl.algorithms import PPO

    cfg = TrainConfig(env=EnvConfig(motions=["models/motions/eight/*.npz"], num_envs=args.envs, nthread=args.nthread))
    cfg.ppo.num_steps_per_env = args.steps
    env = TrackingEnv(cfg.env, load_clips(cfg.env.motions), seed=0)
    with contextlib.redirect_stdout(io.StringIO()):  # rsl_rl prints the models
        alg = PPO.construct_algorithm(env.get_observations(), env, rsl_config(cfg, "teacher"), "cpu")
    physics_s = [0.0]
    backend_step = env.backend.step

    def timed_step(ctrl):
        t0 = time.perf_counter()
        backend_step(ctrl)
        physics_s[0] += time.perf_counter() - t0

    env.backend.step = timed_step
    obs = env.get_observations()
    t = time.perf_counter()
    with torch.inference_mode():
        for _ in range(args.steps):
            actions = alg.act(obs)
            obs, rewards, dones, extras = env.step(actions)
            alg.process_env_step(obs, rewards, dones, extras)
        alg.compute_returns(obs)
    loop_s = time.perf_counter() - t
    t = time.perf_counter()
    alg.update()
    update_s = time.perf_counter() - t
    env.close()
    samples = args.envs * args.steps
    physics = samples / physics_s[0]
    result = {
        "envs": args.envs, "steps": args.steps, "nthread": args.nthread, "torch_threads": args.torch_threads,
        "physics_env_steps_per_s": round(physics),
        "policy_in_loop_env_steps_per_s": round(samples / loop_s),
        "ratio": round(samples / loop_s / physics, 3),
        "ppo_update_s": round(update_s, 2),
        "training_samples_per_s": round(samples / (loop_s + update_s)),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
