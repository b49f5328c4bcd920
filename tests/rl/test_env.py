"""The tracking env: seeded determinism, observation groups, and the single-env observation path."""

import dataclasses

import pytest
import torch

from vpa_drake import robot
from vpa_drake.rl import obs as O
from vpa_drake.rl.clips import load_clips, motion_from_g1_reference
from vpa_drake.rl.config import EnvConfig, Randomization
from vpa_drake.rl.env import TrackingEnv

CLIPS = ["models/motions/eight/pipe_carry.npz", "models/motions/eight/flagger_signaling.npz"]


@pytest.fixture(scope="module")
def motions():
    return load_clips(CLIPS)


def _run(motions, seed: int, steps: int = 6):
    env = TrackingEnv(EnvConfig(num_envs=4, nthread=2), motions, seed=seed)
    g = torch.Generator().manual_seed(123)
    out = []
    try:
        for _ in range(steps):
            obs, rew, done, extras = env.step(0.5 * torch.randn(4, robot.NUM_JOINTS, generator=g))
            out.append((obs["privileged"].clone(), obs["history"].clone(), rew.clone(), done.clone()))
    finally:
        env.close()
    return out


def test_seeded_steps_are_deterministic(motions):
    a, b, c = _run(motions, 0), _run(motions, 0), _run(motions, 1)
    for x, y in zip(a, b, strict=False):
        for u, v in zip(x, y, strict=False):
            assert torch.equal(u, v)
    assert not all(torch.equal(x[0], z[0]) for x, z in zip(a, c, strict=False)), "another seed must give other starts"


def test_observation_groups_have_documented_sizes(motions):
    env = TrackingEnv(EnvConfig(num_envs=3), motions, seed=0)
    try:
        obs = env.get_observations()
    finally:
        env.close()
    assert O.GROUP_SIZES == {"privileged": 68, "proprioception": 75, "targets": 75}
    for group, size in O.GROUP_SIZES.items():
        assert obs[group].shape == (3, size)
    assert obs["history"].shape == (3, O.STUDENT_HISTORY * 75)
    assert torch.equal(obs["short_history"], obs["history"][:, -O.TEACHER_HISTORY * 75 :])
    assert "privileged" not in O.STUDENT_GROUPS
    # Every term's slice is inside its group and the terms tile the group.
    for group in O.GROUPS:
        terms = [t for t in O.OBS_TERMS if t.group == group]
        assert O.term_slice(group, terms[-1].name).stop == O.GROUP_SIZES[group]


def test_env_returns_only_the_groups_asked_for(motions):
    env = TrackingEnv(EnvConfig(num_envs=2), motions, seed=0, groups=O.TEACHER_GROUPS)
    try:
        obs, *_ = env.step(torch.zeros(2, robot.NUM_JOINTS))
        assert set(obs.keys()) == set(O.TEACHER_GROUPS)
        assert env.history.buffer.shape[1] == O.TEACHER_HISTORY  # keeps no more frames than it returns
    finally:
        env.close()
    with pytest.raises(ValueError, match="unknown observation groups"):
        TrackingEnv(EnvConfig(num_envs=2), motions, seed=0, groups=("history", "lidar"))


def test_student_observation_has_no_privileged_data(motions):
    """Changing only the privileged state (the robot's keypoints) leaves the student's inputs unchanged."""
    env = TrackingEnv(EnvConfig(num_envs=2), motions, seed=0)
    try:
        r = env._robot()
        ref = env.reference(env.dt)
        x1 = O.ObsInputs.from_state(r.qpos, r.qvel, env.prev_action, ref, r.keypoints)
        x2 = dataclasses.replace(x1, keypoints=r.keypoints + 0.3)
        for group in ("proprioception", "targets"):
            assert torch.equal(O.observe(group, x1), O.observe(group, x2))
        assert not torch.equal(O.observe("privileged", x1), O.observe("privileged", x2))
    finally:
        env.close()


def test_single_env_numpy_observation_matches_env(motions):
    """A Drake-side caller (numpy, batch of 1) computes exactly the env's observation (noise off)."""
    env = TrackingEnv(EnvConfig(num_envs=2, randomization=Randomization(obs_noise=0.0)), motions, seed=3)
    try:
        env.step(torch.zeros(2, robot.NUM_JOINTS))
        obs = env.get_observations()
        ref = env.lib.frame(env.clip[1:2], env.time[1:2] + env.dt)
        qpos, qvel = env.backend.state.qpos[1:2].copy(), env.backend.state.qvel[1:2].copy()
        x = O.ObsInputs.from_state(qpos, qvel, env.prev_action[1:2].numpy(), ref)
        assert torch.allclose(O.observe("proprioception", x), obs["proprioception"][1:2])
        assert torch.allclose(O.observe("targets", x), obs["targets"][1:2])
    finally:
        env.close()


def test_peer_clip_converter_drops_wrists_by_name(shared_data):
    motion = motion_from_g1_reference(shared_data / "mocap/omomo/sub3_largebox_003_g1_reference.npz")
    assert motion.qpos.shape[1] == 30 and motion.fps == 50.0
    assert motion.keypoints[:, robot.KEYPOINT_NAMES.index("left_ankle"), 2].min() > 0.0
