"""Training: exact resume from a checkpoint, policy export, metadata refusal, config checking."""

import json
import shutil

import pytest
import torch

from vpa_drake.errors import InputError
from vpa_drake.rl.config import EnvConfig, PPOConfig, TrainConfig, load_config, to_dict
from vpa_drake.rl.export import load_policy
from vpa_drake.rl.track import track
from vpa_drake.rl.train import build, train


def tiny(run_dir, iterations: int) -> TrainConfig:
    return TrainConfig(
        env=EnvConfig(motions=["models/motions/eight/pipe_carry.npz"], num_envs=4),
        ppo=PPOConfig(num_steps_per_env=4, num_learning_epochs=1, num_mini_batches=2),
        max_iterations=iterations,
        checkpoint_every_s=1e9,
        run_dir=str(run_dir),
        seed=7,
    )


def params(run_dir):
    return torch.load(run_dir / "latest.pt", weights_only=True)["alg"]["actor_state_dict"]


def test_resume_continues_from_the_same_iteration_with_identical_parameters(tmp_path):
    straight, split = tmp_path / "straight", tmp_path / "split"
    train(tiny(straight, 3), "teacher", show_progress=False)
    # The split run stops after 2 iterations (its final checkpoint is what a kill leaves), then resumes.
    assert train(tiny(split, 2), "teacher", show_progress=False)["iteration"] == 2
    progress = train(tiny(split, 3), "teacher", resume=True, show_progress=False)
    assert progress["iteration"] == 3
    a, b = params(straight), params(split)
    assert a.keys() == b.keys()
    for k in a:
        assert torch.equal(a[k], b[k]), k
    lines = [json.loads(ln) for ln in (split / "progress.jsonl").read_text().splitlines()]
    assert [ln["iteration"] for ln in lines] == [1, 2, 3]


def test_a_resumed_run_trains_at_its_recipe_s_fixed_learning_rate(tmp_path):
    train(tiny(tmp_path, 1), "teacher", show_progress=False)
    slower = tiny(tmp_path, 2)
    slower.ppo.learning_rate = 3e-5  # the checkpoint's optimiser state holds the first run's 1e-4
    train(slower, "teacher", resume=True, show_progress=False)
    state = torch.load(tmp_path / "latest.pt", weights_only=True)["alg"]["optimizer_state_dict"]
    assert [g["lr"] for g in state["param_groups"]] == [3e-5]


def test_student_distills_and_exports_a_policy_that_refuses_a_wrong_joint_order(tmp_path):
    teacher = tmp_path / "teacher"
    train(tiny(teacher, 1), "teacher", show_progress=False)
    cfg = tiny(tmp_path / "student", 1)
    cfg.distill.teacher_checkpoint = str(teacher / "latest.pt")
    cfg.distill.num_steps_per_env = 4
    cfg.distill.gradient_length = 2
    train(cfg, "student", show_progress=False)
    # A new distillation can start from that student's weights (after a teacher fine-tune).
    again = tiny(tmp_path / "student2", 0)
    again.distill = cfg.distill
    again.distill.student_init = str(tmp_path / "student" / "latest.pt")
    _, alg = build(again, "student")
    trained = torch.load(tmp_path / "student" / "latest.pt", weights_only=True)["alg"]["student_state_dict"]
    assert all(torch.equal(v, alg.student.state_dict()[k]) for k, v in trained.items())
    policy_path = tmp_path / "student" / "student_policy.onnx"
    policy = load_policy(policy_path)
    assert policy.input_groups == ("history", "proprioception", "targets")
    assert policy.meta["training"]["env"] == json.loads(json.dumps(to_dict(cfg.env)))  # it trained with these
    # The exported ONNX policy computes what the trained torch student computes (batch of 1 and of 64).
    x = torch.randn(64, sum(policy.meta["input_sizes"]), generator=torch.Generator().manual_seed(0))
    with torch.inference_mode():
        expected = alg.get_policy().export_module().eval()(x)
    assert (policy(x) - expected).abs().max() <= 1e-5
    assert (policy(x[:1]) - expected[:1]).abs().max() <= 1e-5 and policy(x[:1]).shape == (1, 23)

    bad = tmp_path / "bad"
    bad.mkdir()
    shutil.copy(policy_path, bad / "p.onnx")
    meta = json.loads(policy_path.with_suffix(".json").read_text())
    meta["joint_names"][0], meta["joint_names"][6] = meta["joint_names"][6], meta["joint_names"][0]
    (bad / "p.json").write_text(json.dumps(meta))
    with pytest.raises(InputError, match="joint order"):
        load_policy(bad / "p.onnx")

    # The untrained student tracks a clip in MuJoCo until it ends or fails; metrics.json has the paper's figures.
    metrics = track(policy_path, "models/motions/eight/pipe_carry.npz", tmp_path / "track")
    saved = json.loads((tmp_path / "track" / "metrics.json").read_text())
    assert saved["mpjpe_mm"] == metrics["mpjpe_mm"] > 0
    assert set(saved["mpjpe_by_group_mm"]) == {"arm", "forearm", "hand", "spine", "hip", "up_leg", "leg", "foot"}
    assert saved["success"] == (saved["fell_at_s"] is None)


def test_config_rejects_unknown_keys(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("env:\n  num_envz: 3\n")
    with pytest.raises(InputError, match="num_envz"):
        load_config(path)


def test_a_checkpoint_from_before_a_config_key_existed_still_restores_its_env():
    from vpa_drake.rl.config import to_dict
    from vpa_drake.rl.train import _same_env

    saved = json.loads(json.dumps(to_dict(EnvConfig(num_envs=4))))
    del saved["shares"]  # written before env.shares existed: its default applies
    assert _same_env(saved, EnvConfig(num_envs=4))
    assert not _same_env(saved, EnvConfig(num_envs=8))
    assert not _same_env({**saved, "retired_key": 1}, EnvConfig(num_envs=4))
