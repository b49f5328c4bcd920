"""Data-parallel training on 2 CPU processes (gloo over localhost, launched by torchrun as a user would)."""

import copy
import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import torch
import yaml

from vpa_drake.rl import distributed
from vpa_drake.rl.config import EnvConfig, PPOConfig, TrainConfig, to_dict
from vpa_drake.rl.distributed import Ranks
from vpa_drake.rl.train import build

HERE = Path(__file__).parent
STORAGE = ("actions", "rewards", "dones", "values", "actions_log_prob", "returns", "advantages")


def torchrun(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """`torchrun --nproc-per-node 2 ARGS` on 127.0.0.1 (gloo's sockets on the loopback interface)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = {**os.environ, "GLOO_SOCKET_IFNAME": "lo", "OMP_NUM_THREADS": "1"}
    cmd = [
        sys.executable,
        "-m",
        "torch.distributed.run",
        "--nnodes",
        "1",
        "--nproc-per-node",
        "2",
        "--master-addr",
        "127.0.0.1",
        "--master-port",
        str(port),
        *args,
    ]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, done.stderr[-3000:]
    return done


def tiny(run_dir, iterations: int, num_envs: int, **ppo) -> TrainConfig:
    return TrainConfig(
        env=EnvConfig(motions=["models/motions/eight/pipe_carry.npz"], num_envs=num_envs, nthread=1),
        ppo=PPOConfig(num_steps_per_env=4, **ppo),
        max_iterations=iterations,
        checkpoint_every_s=1e9,
        run_dir=str(run_dir),
        seed=7,
        torch_threads=1,
    )


def _flat(state: dict, normalizers: bool) -> torch.Tensor:
    """The weights (normalizers False) or the observation normalisers' statistics (True) of a state dict."""
    return torch.cat([v.flatten().double() for k, v in state.items() if ("normalizer" in k) == normalizers])


def _model(actor: dict, critic: dict, normalizers: bool = False) -> torch.Tensor:
    return torch.cat([_flat(actor, normalizers), _flat(critic, normalizers)])


def _update_on(alg, rollout: dict, share: slice) -> tuple[dict, dict]:
    """One single-process update of `alg` on envs `share` of `rollout`; its actor and critic state after."""
    st = alg.storage
    for name in STORAGE:  # new tensors: compute_returns left inference-mode ones, which refuse in-place writes
        setattr(st, name, rollout[name][:, share].clone())
    for group, values in rollout["observations"].items():
        st.observations[group][:] = values[:, share]
    st.distribution_params = tuple(p[:, share].clone() for p in rollout["distribution_params"])
    st.step = st.num_transitions_per_env
    distributed.update(alg, Ranks())
    return alg.actor.state_dict(), alg.critic.state_dict()


def test_two_ranks_update_like_one_process_with_all_their_envs(tmp_path):
    """A rollout of 4 envs, split 2 + 2 between two ranks: their averaged update equals the one-process update
    on all 4 (one minibatch per epoch: rsl_rl shuffles each process's samples into its own minibatches), and
    differs from an update on one rank's half alone (the averaging is what makes them equal); the observation
    normalisers pool both ranks' samples."""
    cfg = tiny(tmp_path, 1, num_envs=4, num_mini_batches=1, num_learning_epochs=2, learning_rate=1e-3)
    env, alg = build(cfg, "teacher")
    try:
        obs = env.get_observations()
        with torch.inference_mode():
            for _ in range(cfg.ppo.num_steps_per_env):
                obs, rewards, dones, extras = env.step(alg.act(obs))
                alg.process_env_step(obs, rewards, dones, extras)
            alg.compute_returns(obs)
    finally:
        env.close()
    st = alg.storage
    rollout = {
        **{name: getattr(st, name).clone() for name in STORAGE},
        "observations": {g: st.observations[g].clone() for g in st.observations.keys()},
        "distribution_params": tuple(p.clone() for p in st.distribution_params),
    }
    before = copy.deepcopy(alg.save())  # state_dict tensors alias the parameters
    torch.save({"alg": before, "config": json.dumps(to_dict(cfg)), "storage": rollout}, tmp_path / "rollout.pt")
    torchrun(str(HERE / "distributed_update.py"), str(tmp_path / "rollout.pt"), str(tmp_path))
    ranks = [torch.load(tmp_path / f"rank{r}.pt", weights_only=True) for r in (0, 1)]
    for normalizers in (False, True):  # the ranks stay in step
        assert torch.equal(
            _model(ranks[0]["actor"], ranks[0]["critic"], normalizers),
            _model(ranks[1]["actor"], ranks[1]["critic"], normalizers),
        )
    two_ranks = (ranks[0]["actor"], ranks[0]["critic"])

    one_process = _update_on(alg, rollout, slice(0, 4))
    half_env, half = build(
        tiny(tmp_path, 1, num_envs=2, num_mini_batches=1, num_learning_epochs=2, learning_rate=1e-3), "teacher"
    )
    half_env.close()
    half.load(before, None, strict=True)
    half_only = _update_on(half, rollout, slice(0, 2))
    start = _model(before["actor_state_dict"], before["critic_state_dict"])
    step = (_model(*one_process) - start).abs().max().item()  # the largest weight change (2 Adam steps)
    apart = (_model(*two_ranks) - _model(*one_process)).abs().max().item()
    half_apart = (_model(*half_only) - _model(*one_process)).abs().max().item()
    assert step > 1e-3, step  # the update moved the weights
    # Float32 sums in another order; Adam's normalised steps amplify the rounding of nearly cancelling gradients
    # (measured: 6.0e-6 apart, the update's largest weight change 2.0e-3).
    assert apart <= 0.01 * step, (apart, step)
    assert half_apart > 0.1 * step, (half_apart, step)
    # The normalisers' mean, variance and count over both ranks' 16 samples are the one process's.
    stats_two, stats_one = _model(*two_ranks, normalizers=True), _model(*one_process, normalizers=True)
    # (measured: 2.9e-6 apart; float32 means and variances pooled from two halves)
    assert torch.allclose(stats_two, stats_one, rtol=1e-5, atol=1e-5), (stats_two - stats_one).abs().max()
    assert not torch.allclose(_model(*half_only, normalizers=True), stats_one, rtol=1e-3)


def _write_config(path: Path, run_dir: Path, iterations: int) -> Path:
    data = {
        "env": {"motions": ["models/motions/eight/pipe_carry.npz"], "num_envs": 2, "nthread": 1},
        "ppo": {"num_steps_per_env": 4, "num_learning_epochs": 1, "num_mini_batches": 2},
        "max_iterations": iterations,
        "checkpoint_every_s": 1e9,
        "run_dir": str(run_dir),
        "seed": 7,
        "torch_threads": 1,
    }
    path.write_text(yaml.safe_dump(data))
    return path


def test_torchrun_training_writes_once_from_rank_0_and_resumes_every_rank_exactly(tmp_path):
    """`torchrun --nproc-per-node 2 -m vpa_drake.cli train teacher`: rank 0 writes one progress line per iteration
    counting both ranks' samples and a checkpoint holding rank 1's own env (another seed); a run stopped after 2
    iterations and resumed to 3 ends with the straight 3-iteration run's weights."""
    train = ["-m", "vpa_drake.cli", "train", "teacher", "--no-progress", "--config"]
    straight, split = tmp_path / "straight", tmp_path / "split"
    torchrun(*train, str(_write_config(tmp_path / "a.yaml", straight, 3)))
    torchrun(*train, str(_write_config(tmp_path / "b.yaml", split, 2)))
    lines = [json.loads(ln) for ln in (split / "progress.jsonl").read_text().splitlines()]
    assert [ln["iteration"] for ln in lines] == [1, 2]  # one writer
    assert lines[-1]["samples"] == 2 * 4 * 2 * 2  # iterations x steps x envs x ranks
    assert sorted(p.name for p in split.iterdir()) == [
        "latest.pt",
        "progress.jsonl",
        "tb",
        "teacher_policy.json",
        "teacher_policy.onnx",
    ]
    ckpt = torch.load(split / "latest.pt", weights_only=True)
    assert len(ckpt["rank_states"]) == 1
    assert not torch.equal(ckpt["rank_states"][0]["env"]["full"], ckpt["env"]["full"])  # rank 1's own envs
    torchrun(*train, str(_write_config(tmp_path / "b.yaml", split, 3)), "--resume")
    a = torch.load(straight / "latest.pt", weights_only=True)
    b = torch.load(split / "latest.pt", weights_only=True)
    assert b["iteration"] == 3
    for model in ("actor_state_dict", "critic_state_dict"):
        for k, v in a["alg"][model].items():
            assert torch.equal(v, b["alg"][model][k]), k
    assert torch.equal(a["rank_states"][0]["env"]["full"], b["rank_states"][0]["env"]["full"])


def test_one_process_is_rank_0_of_one():
    ranks = distributed.init("cpu")
    assert ranks == Ranks() and ranks.multi_gpu_cfg() is None and ranks.seed(7) == 7
    assert Ranks(rank=1, local_rank=1, world_size=2).device("cuda") == "cuda:1"


@pytest.fixture(autouse=True)
def _no_torchrun_environment(monkeypatch):
    for name in ("WORLD_SIZE", "RANK", "LOCAL_RANK"):
        monkeypatch.delenv(name, raising=False)
