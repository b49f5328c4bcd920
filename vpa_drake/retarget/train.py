"""Training of the retargeting network on (human, IK robot) pose pairs: triplets by BAE, Eq. 1-5.

One seed drives batch sampling, triplet assignment and initialisation (a torch.Generator + torch.manual_seed).
Progress goes to tqdm, scalars to TensorBoard (runs/), checkpoints to the run folder (resumable).
`vpa train-retargeter` reads its settings from a recipe (`load_retargeter_recipe`: YAML, every key and type
checked), by default the committed network's (systems/training/retargeter.yaml).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from vpa_drake.config import load_recipe
from vpa_drake.paths import systems_dir
from vpa_drake.retarget.dataset import PairSet, with_mirrors
from vpa_drake.retarget.losses import bae, latent_consistency, reconstruction, total, triplet
from vpa_drake.retarget.network import NetConfig, RetargetNet, save_checkpoint, with_limb_stage
from vpa_drake.robots import G1, ROBOTS, RobotSpec
from vpa_drake.validation import load_torch

# The committed network's recipe, relative to systems_dir().
RECIPE = "training/retargeter.yaml"


@dataclass(frozen=True)
class TrainConfig:
    """Optimisation settings.

    Attributes:
        steps: Optimiser steps.
        batch: Anchor poses per step.
        lr: Adam learning rate (cosine-decayed to lr / 20); 3e-3 beat 1e-3 in short runs.
        seed: Seeds initialisation, sampling and triplets.
        eval_every: Steps between validation MPJPE evaluations.
        checkpoint_every: Steps between checkpoints.
        threads: torch CPU threads (the machine is shared: 1).
        net: The network and loss choices.
    """

    steps: int = 3000
    batch: int = 256
    lr: float = 3e-3
    seed: int = 0
    eval_every: int = 250
    checkpoint_every: int = 500
    threads: int = 1
    net: NetConfig = field(default_factory=NetConfig)


@dataclass(frozen=True)
class TrainRecipe:
    """`vpa train-retargeter`: the robot, its clips, the training and the extra runs (a recipe YAML).

    Attributes:
        robot: The robot (a key of vpa_drake.robots.ROBOTS).
        motions: IK ground-truth cache (a RobotMotion per clip, from `vpa retarget-all`; missing ones are solved
            and cached); None = out/robot_motions (out/robot_motions_<robot> for another robot).
        mocap: Mocap folder; None = ../shared/data/mocap where present.
        suite: Action suite of vpa_drake.actions ("" = none).
        trial_subjects: Sampled bodies per action as extra clips.
        run: TensorBoard logs and checkpoints; None = runs/retarget (runs/retarget_<robot>).
        output: The weights (and their .json beside them); None = the robot's committed ones
            (models/retarget/retarget_net.pt for the G1).
        cv_steps: 5-fold cross-validation with this many steps per fold; 0 = none.
        ablation_steps: Train the L1/L2/L3-removed variants this long; 0 = none.
        train: The optimisation; its seed also seeds the suite, its trials and the cross-validation folds.
    """

    robot: str = "g1"
    motions: Path | None = None
    mocap: Path | None = None
    suite: str = "eight"
    trial_subjects: int = 3
    run: Path | None = None
    output: Path | None = None
    cv_steps: int = 0
    ablation_steps: int = 0
    train: TrainConfig = field(default_factory=TrainConfig)

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise ValueError(f"robot: must be one of {sorted(ROBOTS)}, got {self.robot!r}")


def load_retargeter_recipe(path: str | Path | None = None, overrides: dict | None = None) -> TrainRecipe:
    """The retargeter recipe at `path` (default: the committed one, `RECIPE`) with `overrides` (keys as in the
    recipe, e.g. from the command line) on top; a typo or a wrong type is an InputError naming the key."""
    return load_recipe(TrainRecipe, systems_dir() / RECIPE if path is None else path, overrides)


def _tensors(pairs: PairSet) -> dict[str, torch.Tensor]:
    names = ("bones", "human_keypoints", "robot_keypoints", "joints", "tilt")
    return {k: torch.as_tensor(getattr(pairs, k)) for k in names}


def losses(net: RetargetNet, data: dict[str, torch.Tensor], index: torch.Tensor, gen: torch.Generator) -> dict:
    """L1 (triplet), L2 (reconstruction), L3 (latent consistency) and the total (Eq. 5) on one batch."""
    c = net.config
    n = len(data["bones"])
    bones, hkp = data["bones"][index], data["human_keypoints"][index]
    rkp, joints, tilt = data["robot_keypoints"][index], data["joints"][index], data["tilt"][index]
    z_h = net.encode_human(bones)
    z_r = net.encode_robot(rkp)
    j_rec, t_rec, k_rec, s_rec = net.decode_with_saturation(z_r)
    l2 = (
        reconstruction(k_rec, rkp, c.length_unit_m)
        + c.joint_weight * (((j_rec - joints) ** 2).mean(-1).mean() + ((t_rec - tilt) ** 2).mean(-1).mean())
        + c.saturation_weight * s_rec
    )
    j_ret, t_ret, k_ret, s_ret = net.decode_with_saturation(z_h)
    if c.paired_reconstruction:
        l2 = (
            l2
            + reconstruction(k_ret, rkp, c.length_unit_m)
            + c.joint_weight * (((j_ret - joints) ** 2).mean(-1).mean() + ((t_ret - tilt) ** 2).mean(-1).mean())
            + c.saturation_weight * s_ret
        )
    l3 = latent_consistency(z_h, net.encode_robot(k_ret))

    other = torch.randint(0, n, (len(index),), generator=gen)
    paired = torch.rand(len(index), generator=gen) < c.paired_robot_prob
    robot_index = torch.where(paired, index, torch.randint(0, n, (len(index),), generator=gen))
    z_h2 = net.encode_human(data["bones"][other])
    z_rr = net.encode_robot(data["robot_keypoints"][robot_index])
    human_closer = (bae(hkp, data["human_keypoints"][other]) < bae(hkp, data["robot_keypoints"][robot_index]))[:, None]
    l1 = triplet(z_h, torch.where(human_closer, z_h2, z_rr), torch.where(human_closer, z_rr, z_h2), c.margin)
    return {"L1": l1, "L2": l2, "L3": l3, "total": total(l1, l2, l3, c.weights)}


@torch.no_grad()
def mpjpe_mm(net: RetargetNet, pairs: PairSet, *, stage: bool = False) -> float:
    """Mean keypoint error (mm) of D_r(E_h(human)) (then `LIMB_STAGE` if `stage`) vs the IK robot keypoints,
    canonical frames."""
    net.eval()
    _, _, kp = (with_limb_stage(net).infer if stage else net)(torch.as_tensor(pairs.bones))
    net.train()
    return float((kp - torch.as_tensor(pairs.robot_keypoints)).norm(dim=-1).mean() * 1e3)


def train(
    train_pairs: PairSet,
    val_pairs: PairSet | None,
    config: TrainConfig,
    run_dir: str | Path,
    *,
    resume: bool = False,
    progress: bool = True,
    spec: RobotSpec = G1,
) -> tuple[RetargetNet, list[dict]]:
    """Train a network for the robot `spec` (the pairs' robot); returns it (eval mode) and the validation history
    [{step, val_mpjpe_mm}]."""
    from torch.utils.tensorboard import SummaryWriter

    torch.set_num_threads(config.threads)
    torch.manual_seed(config.seed)
    run_dir = Path(run_dir)
    gen = torch.Generator().manual_seed(config.seed)
    net = RetargetNet(config.net, spec)
    data = _tensors(train_pairs)
    net.set_normalisation(data["bones"], data["robot_keypoints"])
    opt = torch.optim.Adam(net.parameters(), lr=config.lr)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, config.steps, eta_min=config.lr / 20)
    start, history = 0, []
    ckpt = run_dir / "checkpoint.pt"
    if resume and ckpt.is_file():
        state = load_torch(ckpt, "retargeter training checkpoint")
        net.load_state_dict(state["state_dict"])
        opt.load_state_dict(state["optimizer"])
        sched.load_state_dict(state["scheduler"])
        gen.set_state(state["generator"])
        start, history = int(state["step"]), list(state["history"])
    writer = SummaryWriter(str(run_dir))
    net.train()
    bar = tqdm(
        range(start, config.steps),
        desc=f"train {run_dir.name}",
        unit="step",
        disable=not progress,
        initial=start,
        total=config.steps,
    )
    for step in bar:
        index = torch.randint(0, len(train_pairs), (config.batch,), generator=gen)
        terms = losses(net, data, index, gen)
        opt.zero_grad()
        terms["total"].backward()
        opt.step()
        sched.step()
        if step % 50 == 0:
            for k, v in terms.items():
                writer.add_scalar(f"loss/{k}", float(v.detach()), step)
            bar.set_postfix({k: f"{float(v.detach()):.3f}" for k, v in terms.items()})
        done = step + 1
        if val_pairs is not None and (done % config.eval_every == 0 or done == config.steps):
            history.append({"step": done, "val_mpjpe_mm": mpjpe_mm(net, val_pairs)})
            writer.add_scalar("val/mpjpe_mm", history[-1]["val_mpjpe_mm"], done)
        if done % config.checkpoint_every == 0 or done == config.steps:
            save_checkpoint(
                ckpt,
                net,
                {
                    "optimizer": opt.state_dict(),
                    "scheduler": sched.state_dict(),
                    "generator": gen.get_state(),
                    "step": done,
                    "history": history,
                },
            )
    writer.close()
    return net.eval(), history


def ablations(config: TrainConfig) -> dict[str, TrainConfig]:
    """The paper's Table 7 variants: the full loss and L1, L2 or L3 removed (weight 0)."""
    w = config.net.weights
    variants = {
        "full": w,
        "no_L1": dataclasses.replace(w, triplet=0.0),
        "no_L2": dataclasses.replace(w, reconstruction=0.0),
        "no_L3": dataclasses.replace(w, latent=0.0),
    }
    return {k: dataclasses.replace(config, net=dataclasses.replace(config.net, weights=v)) for k, v in variants.items()}


def cross_validate(
    pairs: PairSet,
    folds: tuple[tuple[str, ...], ...],
    config: TrainConfig,
    run_dir: str | Path,
    *,
    progress: bool = True,
    spec: RobotSpec = G1,
) -> dict:
    """k-fold CV over clip folds: train on k-1 folds (with their mirrored copies), MPJPE on the held fold's
    original clips, of the raw network and with the limb stage; mean and std over folds."""
    raw, staged = [], []
    for k, held in enumerate(folds):
        rest = with_mirrors([n for f in folds if f is not held for n in f])
        net, hist = train(
            pairs.subset(rest), pairs.subset(held), config, Path(run_dir) / f"fold{k}", progress=progress, spec=spec
        )
        raw.append(hist[-1]["val_mpjpe_mm"])
        staged.append(mpjpe_mm(net, pairs.subset(held), stage=True))
    return {
        "fold_mpjpe_mm": raw,
        "mean_mm": float(np.mean(raw)),
        "std_mm": float(np.std(raw)),
        "fold_mpjpe_limb_stage_mm": staged,
        "limb_stage_mean_mm": float(np.mean(staged)),
        "limb_stage_std_mm": float(np.std(staged)),
    }
