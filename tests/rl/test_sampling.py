"""Start sampling: uniform over clip time without failures, drawn toward the bins that fail, and share groups (the
clip `vpa learn` adapts to, beside its replay)."""

import dataclasses

import pytest
import torch

from vpa_drake.errors import InputError
from vpa_drake.paths import models_dir
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.rl.clips import load_training_clips
from vpa_drake.rl.config import EnvConfig, Sampling
from vpa_drake.rl.motion_lib import MotionLibrary
from vpa_drake.rl.sampling import StartSampler

PIPE = "models/motions/eight/pipe_carry.npz"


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


@pytest.fixture(scope="module")
def clips():
    return load_training_clips(EnvConfig(motions=["models/motions/eight/*.npz"], shares={PIPE: 0.5}))


def clip_fractions(sampler: StartSampler, num_clips: int, draws: int = 40000) -> torch.Tensor:
    clip, _ = sampler.sample(draws, torch.Generator().manual_seed(0))
    return torch.bincount(clip, minlength=num_clips).float() / draws


def test_shared_clips_load_first_and_once(clips):
    motions, groups = clips
    assert len(motions) == 8 and groups == [0] + [-1] * 7
    assert "pipe" in motions[0].source


def test_a_group_gets_its_share_and_the_rest_is_split_by_length(clips):
    motions, groups = clips
    lib = MotionLibrary(motions)
    sampler = StartSampler(lib, Sampling(), groups, (0.5,))
    fractions = clip_fractions(sampler, lib.num_clips)
    assert fractions[0] == pytest.approx(0.5, abs=0.01)
    span = sampler.span[1:]
    assert torch.allclose(fractions[1:], 0.5 * span / span.sum(), atol=0.01)
    # Failures in one of the other clips pull the rest's starts there; the shared clip keeps its half.
    sampler.record(torch.tensor([3] * 50), torch.full((50,), 2.5), torch.ones(50, dtype=torch.bool))
    fractions = clip_fractions(sampler, lib.num_clips)
    assert fractions[0] == pytest.approx(0.5, abs=0.01)
    assert fractions[3] > 0.5 * 0.8 - 0.02  # (1 - uniform_share) of the rest, and its own uniform part
    # Without shares, every clip is drawn by its length.
    plain = clip_fractions(StartSampler(lib, Sampling(adaptive=False)), lib.num_clips)
    assert torch.allclose(plain, sampler.span / sampler.span.sum(), atol=0.01)


def test_shares_are_checked_when_the_config_is_made():
    with pytest.raises(InputError, match="more than 1"):
        EnvConfig(shares={"a.npz": 0.6, "b.npz": 0.6})
    with pytest.raises(InputError, match="in \\(0, 1\\]"):
        EnvConfig(shares={"a.npz": 0.0})
    with pytest.raises(InputError, match="no motion clip matches"):
        load_training_clips(EnvConfig(shares={"models/motions/eight/none*.npz": 0.5}))
