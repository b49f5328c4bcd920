"""Env steps/s of the G1 tracking env with the teacher in the loop vs the raw physics limit, paired per step.

Two loops, on the training config's env (num_envs, threads), with the committed teacher (the training state
that a fine-tune resumes from; an untrained policy falls every ~0.6 s and the resets then cost ~3 % of a step):
- "policy": the teacher acts (stochastic actor, as when collecting) and `TrackingEnv.step` runs: the env with
  the policy in the loop;
- "rollout": training's whole collection step (rsl_rl PPO `act` = actor sample + critic value, `env.step`,
  `process_env_step`, and `compute_returns` at the end).
After every timed step, that step's physics call (its start state and joint targets) is replayed alone and
timed, then the state is put back: the physics limit is that of the same model in the same states, measured
in the same second as the loop step it is compared with (this 2-core VM's speed drifts by +-10 % over tens of
seconds, which made separately timed phases disagree). Then one PPO update is timed. Usage:

    python bench/bench_rl_env.py [--config systems/training/teacher.yaml] [--steps 48] [--repeats 2]
        [--checkpoint models/policy/checkpoints/teacher_latest.pt | --checkpoint ""]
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
from vpa_drake.rl.config import load_config
from vpa_drake.rl.train import build, load_checkpoint


class PairedPhysics:
    """Wraps a backend's step: records each call so `replay_last()` can time it again, alone."""

    def __init__(self, backend: MujocoBackend) -> None:
        self.backend = backend
        self.call: tuple | None = None
        backend.step = self._step

    def _step(self, ctrl: np.ndarray, latency_substeps: np.ndarray | None = None) -> None:
        self.call = (
            self.backend.full.copy(),
            np.array(ctrl, dtype=np.float64),
            self.backend._control.copy(),
            latency_substeps,
        )
        MujocoBackend.step(self.backend, ctrl, latency_substeps)

    def replay_last(self) -> float:
        """Seconds the last physics call takes alone from its recorded start; the state is restored after."""
        b = self.backend
        after = (b.full.copy(), b.sensors.copy(), b._control.copy(), b.warmstart.copy())
        b.full[:], b._control[:] = self.call[0], self.call[2]
        t = time.perf_counter()
        MujocoBackend.step(b, self.call[1], self.call[3])  # the class's method: not recorded
        dt = time.perf_counter() - t
        b.full[:], b.sensors[:], b._control[:], b.warmstart[:] = after
        return dt


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="systems/training/teacher.yaml")
    parser.add_argument(
        "--checkpoint",
        default="models/policy/checkpoints/teacher_latest.pt",
        help='teacher training checkpoint to act with ("": an untrained teacher)',
    )
    parser.add_argument("--envs", type=int, help="override the config's num_envs")
    parser.add_argument("--torch-threads", type=int, help="override the config's torch_threads")
    parser.add_argument("--steps", type=int, default=48, help="env steps per timed rollout")
    parser.add_argument("--repeats", type=int, default=2, help="rollouts timed per loop")
    args = parser.parse_args()
    cfg = load_config(args.config)
    cfg.env.num_envs = args.envs or cfg.env.num_envs
    cfg.torch_threads = args.torch_threads or cfg.torch_threads
    cfg.ppo.num_steps_per_env = args.steps
    with contextlib.redirect_stdout(io.StringIO()):  # rsl_rl prints the models
        env, alg = build(cfg, "teacher")
    if args.checkpoint:
        alg.load(load_checkpoint(args.checkpoint)["alg"], None, strict=True)
    torch.set_num_threads(cfg.torch_threads)
    physics = PairedPhysics(env.backend)
    alg.train_mode()
    obs = env.get_observations()
    times = {"policy": [0.0, 0.0], "rollout": [0.0, 0.0]}  # loop s, physics s
    with torch.inference_mode():
        for _ in range(args.repeats):
            for _ in range(args.steps):
                t = time.perf_counter()
                obs, *_ = env.step(alg.actor(obs, stochastic_output=True))
                times["policy"][0] += time.perf_counter() - t
                times["policy"][1] += physics.replay_last()
            alg.storage.clear()
            for _ in range(args.steps):
                t = time.perf_counter()
                obs, rewards, dones, extras = env.step(alg.act(obs))
                alg.process_env_step(obs, rewards, dones, extras)
                times["rollout"][0] += time.perf_counter() - t
                times["rollout"][1] += physics.replay_last()
            t = time.perf_counter()
            alg.compute_returns(obs)
            times["rollout"][0] += time.perf_counter() - t
    t = time.perf_counter()
    alg.update()
    update_s = time.perf_counter() - t
    env.close()
    n = cfg.env.num_envs * args.steps * args.repeats
    result = {
        "config": args.config,
        "checkpoint": args.checkpoint,
        "envs": cfg.env.num_envs,
        "nthread": cfg.env.nthread,
        "torch_threads": cfg.torch_threads,
        "steps": args.steps,
        "repeats": args.repeats,
    }
    for name, (loop_s, physics_s) in times.items():
        result[name] = {
            "physics_env_steps_per_s": round(n / physics_s),
            "loop_env_steps_per_s": round(n / loop_s),
            "ratio": round(physics_s / loop_s, 3),
        }
    rollout_s = times["rollout"][0] / args.repeats
    result["ppo_update_s"] = round(update_s, 2)
    result["training_samples_per_s"] = round(n / args.repeats / (rollout_s + update_s))
    print(json.dumps(result))


if __name__ == "__main__":
    main()
