"""MuJoCo Warp on the CPU against C MuJoCo: per-step parity along a tracking run, and the env on either backend.

Skipped where the optional `gpu` extra (mujoco-warp) is not installed. The first run compiles MuJoCo Warp's
kernels for the CPU (minutes; cached in ~/.cache/warp afterwards).
"""

import dataclasses

import numpy as np
import pytest
import torch

pytest.importorskip("mujoco_warp", reason="MuJoCo Warp is the optional gpu extra: pip install -e .[gpu]")

from vpa_drake import robot  # noqa: E402
from vpa_drake.errors import InputError  # noqa: E402
from vpa_drake.rl.backend_parity import compare_backends  # noqa: E402
from vpa_drake.rl.clips import load_clips  # noqa: E402
from vpa_drake.rl.config import EnvConfig, TrainConfig, from_dict  # noqa: E402
from vpa_drake.rl.env import TrackingEnv  # noqa: E402
from vpa_drake.rl.export import load_policy  # noqa: E402
from vpa_drake.rl.warp_backend import WarpBackend  # noqa: E402

CLIPS = ["models/motions/eight/pipe_carry.npz", "models/motions/eight/wheelbarrow_pushing.npz"]
# One control step from the same state (float32 against float64, two solver implementations): about 10x the
# largest differences measured over this test's run (BENCHMARKS.md, bench/bench_warp_parity.py).
STEP_TOLERANCE = {
    "root_pos_m": 1e-5,
    "joint_pos_rad": 1e-5,
    "joint_vel_radps": 2e-3,
    "keypoint_m": 2e-5,
    "foot_force_n": 0.1,
}


@pytest.fixture(scope="module")
def motions():
    return load_clips(CLIPS)


def test_warp_follows_c_mujoco_step_by_step_along_a_tracking_run(motions, torchscript_student):
    """200 control steps (4 s) of a trained student (conftest.py's: a fixed run) on 3 randomised envs (friction,
    masses, payload, gains, strength, latency) replayed on MuJoCo Warp: each step from the C state lands within
    STEP_TOLERANCE. (Driven by teacher t9 under the 0.01 s contact, two of the 200 steps part by 2e-4 and 1e-3 rad:
    a contact that float32 and float64 open or close a step apart; the median step stays at 4e-7 rad.)"""
    cfg = EnvConfig(num_envs=3, nthread=1)
    figures = compare_backends(
        cfg,
        dataclasses.replace(cfg, backend="warp", device="cpu"),
        motions,
        load_policy(torchscript_student),
        steps=200,
        checkpoints=(25, 50, 100),
    )
    for quantity, tolerance in STEP_TOLERANCE.items():
        assert figures[f"step_{quantity}"] <= tolerance, (quantity, figures)
    # The open-loop replay drifts apart (contact is chaotic: 7 cm by step 200) but not in its first 2 s.
    assert figures["free_keypoint_m_at"][100] <= 1e-3, figures


def test_per_env_randomisation_reaches_the_warp_worlds():
    """A 5 kg payload in one world and a weak, soft robot in another change their next states; the nominal
    world matches an unrandomised backend exactly."""
    physics = EnvConfig().physics
    backend, nominal = WarpBackend(physics, 3, device="cpu"), WarpBackend(physics, 3, device="cpu")
    qpos = np.tile(np.r_[0.0, 0.0, 0.80, 1.0, 0.0, 0.0, 0.0, robot.as_vector(robot.DEFAULT_POSE)], (3, 1))
    ones = np.ones((3, robot.NUM_JOINTS))
    scale = np.ones((3, backend.base.nbody - 1))
    backend.randomize(
        np.arange(3),
        np.ones(3),
        scale,
        ones * [[1], [1], [0.5]],
        ones * [[1], [1], [0.5]],
        ones * [[1], [1], [0.3]],
        np.array([0.0, 5.0, 0.0]),
    )
    for b in (backend, nominal):
        b.set_state(np.arange(3), qpos, np.zeros((3, 29)))
        for _ in range(10):
            b.step(qpos[:, 7:])
    moved = np.abs(backend.full - nominal.full).max(1)
    assert moved[0] == 0.0 and moved[1] > 1e-3 and moved[2] > 1e-3, moved


def test_env_on_the_warp_backend_sees_the_c_observations_and_rewards(motions):
    """The env built from `backend: warp, device: cpu` gives the C backend's observations and rewards, to float32
    rounding growing over 10 steps."""
    cfg = EnvConfig(num_envs=2, nthread=1)
    envs = [TrackingEnv(c, motions, seed=3) for c in (cfg, dataclasses.replace(cfg, backend="warp"))]
    assert isinstance(envs[1].backend, WarpBackend)
    try:
        g = torch.Generator().manual_seed(0)
        for _ in range(10):
            action = 0.3 * torch.randn(2, robot.NUM_JOINTS, generator=g)
            (obs_c, rew_c, done_c, _), (obs_w, rew_w, done_w, _) = (env.step(action) for env in envs)
            assert torch.equal(done_c, done_w)
            assert (rew_c - rew_w).abs().max() <= 1e-2 * rew_c.abs().max()
            for group in ("proprioception", "privileged", "targets"):
                assert (obs_c[group] - obs_w[group]).abs().max() <= 0.05, group
    finally:
        for env in envs:
            env.close()


def test_warp_settings_are_checked_at_config_load():
    with pytest.raises(InputError, match=r"cfg\.env\.backend: must be one of \['mujoco', 'warp'\], got 'wrap'"):
        from_dict(TrainConfig, {"env": {"backend": "wrap"}}, "cfg")
    with pytest.raises(InputError, match="needs backend warp"):
        from_dict(TrainConfig, {"env": {"device": "cuda"}}, "cfg")  # the C backend runs on the CPU only
    with pytest.raises(InputError, match="not cpu, cuda or cuda:N"):
        from_dict(TrainConfig, {"device": "cuda:x"}, "cfg")
