"""Env steps/s of the G1 tracking env: raw physics limit vs the training rollout with the teacher policy, same run.

A rollout is training's (rsl_rl PPO `act` = actor sample + critic value, `TrackingEnv.step`,
`process_env_step`, then `compute_returns`). Every physics call of the rollouts is recorded (state and joint
targets) and replayed alone afterwards: the physics limit is that of the same model in the same states, timed
without the policy's work around it (timing the physics inside the loop, as this bench did before, counts the
caches the torch work evicts as physics and flatters the ratio). Then one PPO update on the last rollout is timed. Usage:

    python bench/bench_rl_env.py [--envs 256] [--steps 96] [--repeats 2]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import time

import numpy as np
import torch

from vpa_drake.rl.backend import MujocoBackend
from vpa_drake.rl.config import EnvConfig, TrainConfig
from vpa_drake.rl.train import build


def _replay_s(backend: MujocoBackend, calls: list[tuple[np.ndarray, np.ndarray]]) -> float:
    """Seconds the recorded physics calls take alone, each from its recorded state."""
    total = 0.0
    for state, ctrl in calls:
        backend.full[:] = state
        t = time.perf_counter()
        MujocoBackend.step(backend, ctrl)  # the class's method: the instance's records
        total += time.perf_counter() - t
    return total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=256)
    parser.add_argument("--steps", type=int, default=96)
    parser.add_argument("--nthread", type=int, default=2)
    parser.add_argument("--torch-threads", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=2, help="rollouts timed")
    args = parser.parse_args()
    cfg = TrainConfig(env=EnvConfig(num_envs=args.envs, nthread=args.nthread))
    cfg.ppo.num_steps_per_env = args.steps
    with contextlib.redirect_stdout(io.StringIO()):  # rsl_rl prints the models
        env, alg = build(cfg, "teacher")
    torch.set_num_threads(args.torch_threads)
    backend, calls = env.backend, []

    def recorded(ctrl):
        calls.append((backend.full.copy(), np.array(ctrl, dtype=np.float64)))
        MujocoBackend.step(backend, ctrl)

    backend.step = recorded
    alg.train_mode()
    samples = args.envs * args.steps
    runs: list[tuple[float, float]] = []
    obs = env.get_observations()
    for _ in range(args.repeats):
        alg.storage.clear()
        calls.clear()
        with torch.inference_mode():
            t = time.perf_counter()
            for _ in range(args.steps):
                obs, rewards, dones, extras = env.step(alg.act(obs))
                alg.process_env_step(obs, rewards, dones, extras)
            alg.compute_returns(obs)
            loop_s = time.perf_counter() - t
            state = env.state_dict()
            physics_s = _replay_s(backend, calls)
            env.load_state_dict(state)
        obs = env.get_observations()
        runs.append((loop_s, physics_s))
    t = time.perf_counter()
    alg.update()
    update_s = time.perf_counter() - t
    env.close()
    result = {"envs": args.envs, "steps": args.steps, "nthread": args.nthread, "torch_threads": args.torch_threads,
              "repeats": args.repeats}
    loop_s, physics_s = (sum(v) for v in zip(*runs))
    n = samples * len(runs)
    result |= {"physics_env_steps_per_s": round(n / physics_s), "policy_in_loop_env_steps_per_s": round(n / loop_s),
               "ratio": round(physics_s / loop_s, 3), "training_samples_per_s": round(samples / (loop_s / len(runs) + update_s))}
    result["ppo_update_s"] = round(update_s, 2)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
