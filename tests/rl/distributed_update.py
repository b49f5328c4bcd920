"""Worker of tests/rl/test_distributed.py, run by torchrun: one PPO update on this rank's share of a saved rollout.

    torchrun --nproc-per-node R tests/rl/distributed_update.py ROLLOUT.pt OUT_DIR

ROLLOUT.pt (written by the test): the algorithm's state before the update, the training config as JSON and the
rollout storage of R * N envs; rank r takes envs [r * N, (r + 1) * N). Writes OUT_DIR/rank<r>.pt: the actor and
critic state dicts after the update.
"""

import json
import sys
from pathlib import Path

import torch

from vpa_drake.rl import distributed
from vpa_drake.rl.config import TrainConfig, from_dict
from vpa_drake.rl.train import build

STORAGE_FIELDS = ("actions", "rewards", "dones", "values", "actions_log_prob", "returns", "advantages")


def main(rollout_path: str, out_dir: str) -> None:
    saved = torch.load(rollout_path, weights_only=True)
    ranks = distributed.init("cpu")
    try:
        cfg = from_dict(TrainConfig, json.loads(saved["config"]), "rollout config")
        cfg.env.num_envs //= ranks.world_size
        _, alg = build(cfg, "teacher", ranks)
        alg.load(saved["alg"], None, strict=True)
        share = slice(ranks.rank * cfg.env.num_envs, (ranks.rank + 1) * cfg.env.num_envs)
        st = alg.storage
        for name in STORAGE_FIELDS:
            getattr(st, name)[:] = saved["storage"][name][:, share]
        for group, values in saved["storage"]["observations"].items():
            st.observations[group][:] = values[:, share]
        st.distribution_params = tuple(p[:, share].clone() for p in saved["storage"]["distribution_params"])
        st.step = st.num_transitions_per_env
        distributed.update(alg, ranks)
        torch.save(
            {"actor": alg.actor.state_dict(), "critic": alg.critic.state_dict()}, Path(out_dir) / f"rank{ranks.rank}.pt"
        )
    finally:
        distributed.shutdown(ranks)


if __name__ == "__main__":
    main(*sys.argv[1:])
