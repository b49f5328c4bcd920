"""Data-parallel training over several processes: `torchrun` on one or more nodes, one GPU per process (NCCL), or
CPU processes (gloo).

It is rsl_rl's multi-GPU mechanism in our loop. Every rank steps its own envs, seeded `seed + rank` (rank 0 keeps
the configured seed, so a one-process run is unchanged), and acts with its own torch RNG; rank 0's weights are
broadcast at the start; the algorithm all-reduces and averages the gradients before each optimizer step (its
`multi_gpu` config: `reduce_parameters`), and the observation normalisers pool their statistics over the ranks
(rsl_rl's EmpiricalNormalization does once torch.distributed is initialised). One addition: PPO's advantages are
normalised over all ranks' samples, not per rank, so each minibatch's gradient is the gradient of the union of the
ranks' minibatches. Rank 0 alone writes checkpoints, logs and exported policies; a checkpoint carries every
rank's env and RNG state, so a resume with the same number of ranks continues bit-for-bit.

Why a run of R x N envs is not the run of one process with R*N envs: one process draws its resets, domain
randomisation and action noise from one generator over all its envs, and rsl_rl shuffles one process's samples
into minibatches; R processes draw and shuffle their own. Given the same samples and one minibatch per epoch, an
update over R ranks equals the single-process update (tests/rl/test_distributed.py).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import torch
import torch.distributed as dist
from rsl_rl.algorithms import PPO


@dataclass(frozen=True)
class Ranks:
    """This process's place in the run (torchrun's RANK, LOCAL_RANK, WORLD_SIZE)."""

    rank: int = 0
    local_rank: int = 0
    world_size: int = 1

    @property
    def is_main(self) -> bool:
        """Rank 0: the process that writes files."""
        return self.rank == 0

    @property
    def distributed(self) -> bool:
        """More than one process."""
        return self.world_size > 1

    def seed(self, seed: int) -> int:
        """This rank's seed of the configured one (envs and action noise differ per rank)."""
        return seed + self.rank

    def device(self, device: str) -> str:
        """The configured device for this process: "cuda" is its own GPU, cuda:LOCAL_RANK, under torchrun."""
        return f"cuda:{self.local_rank}" if device == "cuda" and self.distributed else device

    def multi_gpu_cfg(self) -> dict | None:
        """rsl_rl's `multi_gpu` config (None: one process)."""
        if not self.distributed:
            return None
        return {"global_rank": self.rank, "local_rank": self.local_rank, "world_size": self.world_size}


def init(device: str) -> Ranks:
    """Join the process group that torchrun describes in the environment (one process: nothing to join)."""
    world_size = int(os.environ.get("WORLD_SIZE", "1"))
    if world_size == 1:
        return Ranks()
    ranks = Ranks(
        rank=int(os.environ["RANK"]), local_rank=int(os.environ.get("LOCAL_RANK", "0")), world_size=world_size
    )
    cuda = device.startswith("cuda")
    if cuda:
        torch.cuda.set_device(ranks.local_rank)
    if not dist.is_initialized():
        dist.init_process_group(backend="nccl" if cuda else "gloo", rank=ranks.rank, world_size=world_size)
    return ranks


def shutdown(ranks: Ranks) -> None:
    """Leave the process group (after the last collective)."""
    if ranks.distributed and dist.is_initialized():
        dist.destroy_process_group()


def normalize_advantages(alg, ranks: Ranks) -> None:
    """PPO: advantages normalised over every rank's samples (after compute_returns, which normalised per rank)."""
    if not (ranks.distributed and isinstance(alg, PPO)) or alg.normalize_advantage_per_mini_batch:
        return
    st = alg.storage
    advantages = st.returns - st.values
    count = torch.tensor(float(advantages.numel()), device=advantages.device)
    total = advantages.sum()
    dist.all_reduce(count)
    dist.all_reduce(total)
    mean = total / count
    squares = (advantages - mean).square().sum()
    dist.all_reduce(squares)
    st.advantages = (advantages - mean) / ((squares / (count - 1)).sqrt() + 1e-8)  # as PPO's: unbiased std


def update(alg, ranks: Ranks) -> dict[str, float]:
    """One learning update of `alg` on its stored rollout (gradients averaged over the ranks)."""
    normalize_advantages(alg, ranks)
    return alg.update()


def sum_over_ranks(values: list[float], ranks: Ranks) -> list[float]:
    """Element-wise sums over all ranks (every rank gets them)."""
    if not ranks.distributed:
        return list(values)
    t = torch.tensor(values, dtype=torch.float64, device=_collective_device(ranks))
    dist.all_reduce(t)
    return t.tolist()


def any_rank(flags: list[bool], ranks: Ranks) -> list[bool]:
    """Element-wise: is the flag set on any rank (decisions every rank must take together)."""
    return [v > 0 for v in sum_over_ranks([float(f) for f in flags], ranks)]


def gather_to_main(obj, ranks: Ranks) -> list | None:
    """Every rank's `obj` on rank 0, in rank order (None on the other ranks)."""
    if not ranks.distributed:
        return [obj]
    out = [None] * ranks.world_size if ranks.is_main else None
    dist.gather_object(obj, out, dst=0)
    return out


def _collective_device(ranks: Ranks) -> torch.device:
    return torch.device("cuda", ranks.local_rank) if dist.get_backend() == "nccl" else torch.device("cpu")
