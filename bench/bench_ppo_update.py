"""Seconds of one PPO update of the teacher, and of variants of it, on the same stored rollout (issue #30).

One rollout of the training config's env (num_envs x num_steps_per_env) is collected with the committed teacher;
then every variant restarts from the same weights, optimiser state and rollout and runs `alg.update()` twice:
- "base": the update as training runs it (the config's epochs, minibatches and torch threads);
- "threads=1": one torch thread;
- "epochs=2" / "minibatches=2": less sample reuse / larger minibatches (a learning choice: compare learning per
  sample with an A/B before keeping one, BENCHMARKS.md);
- "compiled": `torch.compile` of the actor's and critic's MLPs and the latent encoder (the first update compiles);
- "bf16" (with --bf16): rsl_rl's mixed precision (bf16 autocast); slow where the CPU has no bf16 instructions.
The ratio to "base" is the figure (this machine's speed drifts; run it quiet). `--profile` prints the base update's
time by op group (torch.profiler). Usage:

    python bench/bench_ppo_update.py [--config systems/training/teacher_eight.yaml] [--bf16] [--profile]
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import io
import json
import time

import torch

from vpa_drake.rl.config import load_config
from vpa_drake.rl.train import build, load_checkpoint

OP_GROUPS = {
    "matrix products": ("aten::mm", "aten::addmm", "aten::bmm"),
    "elu": ("aten::elu", "aten::elu_backward"),
    "copies, gathers, concatenations": ("aten::copy_", "aten::index", "aten::cat"),
}


class StoredUpdate:
    """A PPO algorithm with one stored rollout, restorable to its state before the update."""

    def __init__(self, alg) -> None:
        self.alg = alg
        self.storage = copy.deepcopy(alg.storage)
        self.state = copy.deepcopy(
            {"actor": alg.actor.state_dict(), "critic": alg.critic.state_dict(), "opt": alg.optimizer.state_dict()}
        )
        self.settings = {k: getattr(alg, k) for k in ("num_learning_epochs", "num_mini_batches", "use_mixed_precision")}

    def restore(self) -> None:
        a = self.alg
        a.actor.load_state_dict(self.state["actor"])
        a.critic.load_state_dict(self.state["critic"])
        a.optimizer.load_state_dict(self.state["opt"])
        a.storage = copy.deepcopy(self.storage)
        for k, v in self.settings.items():
            setattr(a, k, v)

    def time(self, repeats: int = 2, **settings) -> list[float]:
        out = []
        for _ in range(repeats):
            self.restore()
            for k, v in settings.items():
                setattr(self.alg, k, v)
            t = time.perf_counter()
            self.alg.update()
            out.append(round(time.perf_counter() - t, 3))
        self.restore()
        return out


def profile_groups(stored: StoredUpdate) -> dict[str, float]:
    """Share of the update's self CPU time per op group (the rest under "other")."""
    from torch.profiler import ProfilerActivity, profile

    stored.restore()
    with profile(activities=[ProfilerActivity.CPU]) as p:
        stored.alg.update()
    stored.restore()
    times = {e.key: e.self_cpu_time_total for e in p.key_averages()}
    total = sum(times.values())
    shares = {g: sum(times.get(op, 0.0) for op in ops) / total for g, ops in OP_GROUPS.items()}
    return {**{g: round(v, 3) for g, v in shares.items()}, "other": round(1.0 - sum(shares.values()), 3)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="systems/training/teacher_eight.yaml")
    parser.add_argument("--checkpoint", default="models/policy/checkpoints/teacher_latest.pt")
    parser.add_argument("--bf16", action="store_true", help="also time bf16 autocast (slow without bf16 hardware)")
    parser.add_argument("--profile", action="store_true", help="the base update's time by op group")
    args = parser.parse_args()
    cfg = load_config(args.config)
    with contextlib.redirect_stdout(io.StringIO()):  # rsl_rl prints the models
        env, alg = build(cfg, "teacher")
    alg.load(load_checkpoint(args.checkpoint)["alg"], None, strict=True)
    torch.set_num_threads(cfg.torch_threads)
    alg.train_mode()
    obs = env.get_observations()
    with torch.inference_mode():
        for _ in range(cfg.ppo.num_steps_per_env):
            obs, rewards, dones, extras = env.step(alg.act(obs))
            alg.process_env_step(obs, rewards, dones, extras)
        alg.compute_returns(obs)
    env.close()
    stored = StoredUpdate(alg)
    result = {"config": args.config, "samples": cfg.env.num_envs * cfg.ppo.num_steps_per_env, "seconds": {}}
    seconds = result["seconds"]
    seconds["base"] = stored.time()
    torch.set_num_threads(1)
    seconds["threads=1"] = stored.time()
    torch.set_num_threads(cfg.torch_threads)
    seconds["epochs=2"] = stored.time(num_learning_epochs=2)
    seconds["minibatches=2"] = stored.time(num_mini_batches=2)
    if args.bf16:
        seconds["bf16"] = stored.time(use_mixed_precision=True)
    if args.profile:
        result["base_op_shares"] = profile_groups(stored)
    for module in (alg.actor.mlp, alg.critic.mlp, alg.actor.latent):
        module.compile(dynamic=False)
    seconds["compiled (first compiles)"] = stored.time(repeats=1)
    seconds["compiled"] = stored.time()
    base = min(seconds["base"])
    result["ratio_to_base"] = {k: round(min(v) / base, 2) for k, v in seconds.items()}
    print(json.dumps(result))


if __name__ == "__main__":
    main()
