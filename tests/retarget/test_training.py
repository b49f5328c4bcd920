"""Training: the losses fall on real pairs, checkpoints resume, the clip split is seeded and disjoint, the CV scores
the raw network and the limb stage."""

import torch

from vpa_drake.actions import make_action
from vpa_drake.paths import models_dir
from vpa_drake.retarget import RobotMotion
from vpa_drake.retarget.dataset import add_mirrors, build_pairs, split_clips
from vpa_drake.retarget.network import NetConfig, RetargetNet
from vpa_drake.retarget.train import TrainConfig, cross_validate, losses, train

CONFIG = TrainConfig(
    steps=30, batch=32, eval_every=10, checkpoint_every=10, net=NetConfig(hidden=32, layers=2, latent_dim=16)
)


def pairs():
    humans = {"a": make_action("concrete_block_carry", 0)}
    robots = {"a": RobotMotion.load(models_dir() / "motions" / "eight" / "concrete_block_carry.npz")}
    add_mirrors(humans, robots)
    return build_pairs(humans, robots, 50.0)


def test_training_lowers_the_error_and_resumes_from_its_checkpoint(tmp_path):
    data = pairs()
    net, history = train(data, data, CONFIG, tmp_path / "run", progress=False)
    assert history[-1]["val_mpjpe_mm"] < history[0]["val_mpjpe_mm"]
    resumed, again = train(data, data, CONFIG, tmp_path / "run", resume=True, progress=False)
    assert again == history  # nothing left to do: the checkpoint's state comes back as it was
    assert all(
        torch.equal(a, b) for a, b in zip(net.state_dict().values(), resumed.state_dict().values(), strict=False)
    )
    assert (tmp_path / "run" / "checkpoint.pt").is_file() and any((tmp_path / "run").glob("events.out.tfevents*"))


def test_every_loss_term_has_gradients_on_real_pairs():
    data = pairs()
    net = RetargetNet(CONFIG.net)
    tensors = {
        k: torch.as_tensor(getattr(data, k)) for k in ("bones", "human_keypoints", "robot_keypoints", "joints", "tilt")
    }
    for name in ("L1", "L2", "L3"):
        net.zero_grad()
        terms = losses(net, tensors, torch.arange(16), torch.Generator().manual_seed(0))
        terms[name].backward()
        grads = [p.grad.abs().sum() for p in net.parameters() if p.grad is not None]
        assert float(terms[name].detach()) >= 0 and sum(grads) > 0, name


def test_split_holds_out_the_committed_groups_and_seeds_the_folds():
    names = [f"trials/clip{i}" for i in range(20)] + [
        "mocap/131_01",
        "mocap/131_02",
        "mocap/MAC_Walk1",
        "deepmimic/walk",
    ]
    a, b, c = split_clips(names, 0), split_clips(names, 0), split_clips(names, 1)
    assert a == b and a.test == c.test == ("mocap/131_01", "mocap/131_02")  # CMU subject 131: held out, whole
    assert not set(a.test) & set(a.train) and "mocap/MAC_Walk1" in a.train and "deepmimic/walk" in a.train
    assert sorted(n for f in a.folds for n in f) == sorted(a.train) and len(a.folds) == 5 and a.folds != c.folds


def test_cross_validation_scores_the_raw_network_and_the_limb_stage(tmp_path):
    actions = ("concrete_block_carry", "pipe_carry", "wheelbarrow_pushing", "wood_panel_carry", "flagger_signaling")
    humans = {a: make_action(a, 0) for a in actions}
    robots = {a: RobotMotion.load(models_dir() / "motions" / "eight" / f"{a}.npz") for a in actions}
    add_mirrors(humans, robots)
    data = build_pairs(humans, robots, 50.0)
    folds = tuple((a,) for a in actions)
    result = cross_validate(data, folds, CONFIG, tmp_path / "cv", progress=False)
    assert len(result["fold_mpjpe_mm"]) == len(result["fold_mpjpe_limb_stage_mm"]) == 5
    assert result["limb_stage_mean_mm"] < result["mean_mm"]  # the stage aligns even an undertrained net's limbs
