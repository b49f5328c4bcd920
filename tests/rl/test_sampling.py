"""Adaptive start sampling: uniform over clip time without failures, drawn toward the bins that fail."""

import dataclasses

import torch

from vpa_drake.paths import models_dir
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.rl.config import Sampling
from vpa_drake.rl.motion_lib import MotionLibrary
from vpa_drake.rl.sampling import StartSampler


def library() -> MotionLibrary:
    folder = models_dir() / "motions/eight"
    return MotionLibrary([RobotMotion.load(folder / f"{n}.npz") for n in ("pipe_carry", "flagger_signaling")])


def test_without_failures_starts_are_uniform_over_clip_time():
    lib = library()
    sampler = StartSampler(lib, Sampling())
    clip, time = sampler.sample(20000, torch.Generator().manual_seed(0))
    share = (clip == 0).float().mean().item()
    assert abs(share - float(sampler.span[0] / sampler.span.sum())) < 0.02
    assert (time >= 0).all() and (time <= sampler.span[clip]).all()


def test_a_bin_that_keeps_failing_is_drawn_more_and_its_rate_not_its_count_decides():
    lib = library()
    sampler = StartSampler(lib, Sampling(uniform_share=0.2))
    gen = torch.Generator().manual_seed(1)
    for _ in range(300):
        clip, time = sampler.sample(64, gen)
        sampler.record(clip, time, (clip == 1) & (time > 3.0) & (time < 4.0))  # one second of clip 1 fails
    clip, time = sampler.sample(20000, gen)
    in_bin = ((clip == 1) & (time > 3.0) & (time < 4.0)).float().mean().item()
    with_lookback = ((clip == 1) & (time > 1.0) & (time < 4.0)).float().mean().item()  # and the two bins before it
    assert in_bin > 0.3 and with_lookback > 0.7  # uniformly they would get about 0.1 and 0.3
    assert sampler.failure_rate().max() <= 1.0


def test_the_sampler_state_round_trips():
    lib = library()
    a = StartSampler(lib, Sampling())
    a.record(torch.tensor([0, 1]), torch.tensor([1.5, 2.5]), torch.tensor([True, False]))
    b = StartSampler(lib, Sampling())
    b.load_state_dict(a.state_dict())
    assert torch.equal(a.failure_rate(), b.failure_rate())
    off = StartSampler(lib, dataclasses.replace(Sampling(), adaptive=False))
    off.record(torch.tensor([0]), torch.tensor([1.0]), torch.tensor([True]))
    assert off.failures.sum() == 0
