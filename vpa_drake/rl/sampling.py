"""Where episodes start: a clip and a time, drawn toward where the policy fails (BeyondMimic's adaptive sampling).

Every clip is cut into bins of `Sampling.bin_s` seconds. A failure (not a time-out) adds one to the bin it happened
in, and `lookback_weights` to the bins before it (the cause precedes the fall); every env step adds one visit to the
bin it is in; both decay every step. A bin's weight is its failure rate (failures per visit, so a bin is not drawn
more for having been drawn more), and a start is drawn from the bins with probability (1 - uniform_share) x rate /
total + uniform_share x bin length / total time, then uniformly within its bin. Clips may be grouped with set shares
of the starts (`EnvConfig.shares`): each group's bin weights are then scaled to its share, and the ungrouped clips
share the rest. Batched torch; one generator (the env's) drives the draws.
"""

from __future__ import annotations

import torch

from vpa_drake import robot
from vpa_drake.rl.config import Sampling
from vpa_drake.rl.motion_lib import MotionLibrary


class StartSampler:
    """Start (clip, time) draws over a motion library's time bins."""

    def __init__(
        self, lib: MotionLibrary, cfg: Sampling, clip_groups: list[int] | None = None, shares: tuple[float, ...] = ()
    ) -> None:
        """`clip_groups`: each clip's index into `shares`, or -1 (default: all) for the rest, which gets 1 - their sum
        (with no ungrouped clips, the shares are relative)."""
        self.cfg = cfg
        # A start leaves at least two control steps of clip after it.
        self.span = (lib.duration - 2 * robot.CONTROL_PERIOD_S).clamp(min=0.0)
        self.bins_per_clip = torch.clamp(torch.ceil(self.span / cfg.bin_s), min=1).long()
        self.first_bin = torch.cumsum(self.bins_per_clip, 0) - self.bins_per_clip
        self.bin_clip = torch.repeat_interleave(torch.arange(lib.num_clips), self.bins_per_clip)
        self.bin_start = (torch.arange(len(self.bin_clip)) - self.first_bin[self.bin_clip]).float() * cfg.bin_s
        span = self.span[self.bin_clip]
        self.bin_length = (span - self.bin_start).clamp(min=0.0, max=cfg.bin_s)
        self.bin_length = torch.where(span > 0, self.bin_length, torch.full_like(self.bin_length, 1e-3))
        self.failures = torch.zeros(len(self.bin_clip))
        self.visits = torch.zeros(len(self.bin_clip))
        groups = torch.as_tensor(clip_groups if clip_groups is not None else [-1] * lib.num_clips, dtype=torch.long)
        if len(groups) != lib.num_clips or (groups >= len(shares)).any() or (groups < -1).any():
            raise ValueError(f"clip_groups must give each of {lib.num_clips} clips a group in -1..{len(shares) - 1}")
        self.share = torch.tensor([*shares, max(0.0, 1.0 - sum(shares))])  # the rest is the last group
        self.bin_group = torch.where(groups < 0, len(shares), groups)[self.bin_clip]

    def sample(self, k: int, gen: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
        """`k` starts: clip indices (k,) and times (k,) s."""
        uniform = self.bin_length / self.bin_length.sum()
        rate = self.failure_rate()
        if self.cfg.adaptive and rate.sum() > 0:
            weights = (1 - self.cfg.uniform_share) * rate / rate.sum() + self.cfg.uniform_share * uniform
        else:
            weights = uniform
        if len(self.share) > 1:
            weights = self._shared(weights, uniform)
        bins = torch.multinomial(weights, k, replacement=True, generator=gen)
        time = self.bin_start[bins] + torch.rand(k, generator=gen) * self.bin_length[bins]
        return self.bin_clip[bins], time

    def failure_rate(self) -> torch.Tensor:
        """Each bin's failures per visit (decayed alike), at most 1."""
        return (self.failures / self.visits.clamp(min=1.0)).clamp(max=1.0)

    def _bins(self, clip: torch.Tensor, time: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The bin within its clip (offset) and overall, of envs at (clip, time)."""
        offset = torch.clamp((time / self.cfg.bin_s).long(), min=0, max=None)
        offset = torch.minimum(offset, self.bins_per_clip[clip] - 1)
        return offset, self.first_bin[clip] + offset

    def _shared(self, weights: torch.Tensor, uniform: torch.Tensor) -> torch.Tensor:
        """Bin weights scaled so that each group's bins carry its share (a group without weight: by bin length)."""
        mass = lambda w: torch.zeros(len(self.share)).index_add_(0, self.bin_group, w)[self.bin_group]  # noqa: E731
        weights = torch.where(mass(weights) > 0, weights, uniform)
        return weights * self.share[self.bin_group] / mass(weights)

    def record(self, clip: torch.Tensor, time: torch.Tensor, failed: torch.Tensor) -> None:
        """One control step: decay the counts, count a visit of every env's bin and the failures of envs at (clip,
        time)."""
        if not self.cfg.adaptive:
            return
        self.failures *= self.cfg.decay
        self.visits *= self.cfg.decay
        self.visits.index_add_(0, self._bins(clip, time)[1], torch.ones(len(clip)))
        if not failed.any():
            return
        clip, time = clip[failed], time[failed]
        offset = self._bins(clip, time)[0]
        for back, weight in enumerate(self.cfg.lookback_weights):
            keep = offset - back >= 0
            bins = self.first_bin[clip[keep]] + offset[keep] - back
            self.failures.index_add_(0, bins, torch.full((len(bins),), float(weight)))

    def by_clip(self) -> torch.Tensor:
        """Each clip's share of the current failure counts (num_clips,): where training looks now."""
        per_clip = torch.zeros(len(self.bins_per_clip)).index_add_(0, self.bin_clip, self.failure_rate())
        return per_clip / per_clip.sum().clamp(min=1e-9)

    def state_dict(self) -> dict:
        """The failure and visit counts (for an exact resume)."""
        return {"failures": self.failures.clone(), "visits": self.visits.clone()}

    def load_state_dict(self, state: dict) -> None:
        """Restore `state_dict()` output (same library)."""
        self.failures[:] = state["failures"]
        self.visits[:] = state["visits"]
