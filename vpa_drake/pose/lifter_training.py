"""Train the temporal lifter on 2D projections of 3D poses seen from random virtual cameras.

The poses and what is held out of them: `lifter_clips`; their 2D views, the network's inputs and targets:
`lifter_views`; averaging trained lifters: `lifter_ensembles`. Here: the settings, the loss, the fixed held-out
batches and the loop (AdamW, one-cycle schedule, batches sampled in a DataLoader worker, TensorBoard, resumable
training states). One seed drives the sampling, the initialization and dropout.
Fine-tuning (`init`, `own_dirs`): start from a trained lifter (one network or an ensemble, each member fitting the
targets) and give the user's own recordings (e.g. `vpa pose --calibration` outputs) a fixed share of every batch,
the rest drawn as in training so that the general prior is kept.
The settings are a recipe (`load_lifter_recipe`: YAML, every key and type checked), by default the committed
lifter's (systems/training/lifter.yaml).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import torch

from vpa_drake.config import load_recipe
from vpa_drake.errors import InputError
from vpa_drake.paths import systems_dir
from vpa_drake.pose.lifter_clips import PoseMixConfig, TrainingPoses, training_poses
from vpa_drake.pose.lifter_views import KeypointNoiseConfig, VirtualCameraConfig, sample_batch
from vpa_drake.pose.lifting import (
    Lifter,
    LifterConfig,
    TemporalLifter,
    lifter_from_checkpoint,
    networks,
    read_checkpoint,
    save_lifter,
)
from vpa_drake.validation import load_torch

# The committed lifter's recipe (its first member), relative to systems_dir().
RECIPE = "training/lifter.yaml"


@dataclass(frozen=True)
class TrainLifterConfig:
    """`vpa train-lifter` settings (a recipe: systems/training/lifter.yaml)."""

    # Folders of mocap files, searched recursively. In a recipe, () = `vpa train-lifter`'s default folders.
    mocap_dirs: tuple[Path, ...] = ()
    out: Path = Path("models/pose/lifter.pt")
    log_dir: Path = Path("runs/lifter")
    steps: int = 3000
    batch_size: int = 256
    learning_rate: float = 1e-3
    seed: int = 0
    threads: int = 1
    validation_fraction: float = 0.1  # the last part of every mocap clip, never trained on
    held_out_clips: tuple[str, ...] = ()  # file-name patterns (fnmatch) of whole clips never trained on, scored apart
    checkpoint_every: int = 1000  # steps between resumable training states
    lifter: LifterConfig = field(default_factory=LifterConfig)
    cameras: VirtualCameraConfig = field(default_factory=VirtualCameraConfig)
    noise: KeypointNoiseConfig = field(default_factory=KeypointNoiseConfig)
    mix: PoseMixConfig = field(default_factory=PoseMixConfig)
    own_dirs: tuple[Path, ...] = ()  # folders of the user's own recordings, `mix.own_fraction` of every batch
    init: Path | None = None  # start from this lifter checkpoint (its shape replaces `lifter`), e.g. to fine-tune


def load_lifter_recipe(path: str | Path | None = None, overrides: dict | None = None) -> TrainLifterConfig:
    """The lifter recipe at `path` (default: the committed one, `RECIPE`) with `overrides` (keys as in the recipe,
    e.g. from the command line) on top; a typo or a wrong type is an InputError naming the key."""
    return load_recipe(TrainLifterConfig, systems_dir() / RECIPE if path is None else path, overrides)


def mpjpe_loss(prediction: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Mean per-joint position error (metres)."""
    return torch.linalg.norm(prediction - target, dim=-1).mean()


def training_loss(model: Lifter, inputs: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    """`mpjpe_loss` of one network, or the mean of an ensemble's members' own (each stays a lifter by itself)."""
    return torch.stack([mpjpe_loss(m(inputs), targets) for m in networks(model)]).mean()


def initial_model(config: TrainLifterConfig) -> tuple[Lifter, TrainLifterConfig]:
    """A fresh `TemporalLifter`, or the lifter of `config.init` (with `config.lifter` set to its shape)."""
    if config.init is None:
        return TemporalLifter(config.lifter), config
    model = lifter_from_checkpoint(read_checkpoint(config.init), str(config.init))
    return model, replace(config, lifter=model.config)


def _uniform(clips: list[np.ndarray]) -> TrainingPoses:
    """The clips, each drawn equally often, no composed poses."""
    return TrainingPoses(clips, np.full(len(clips), 1.0 / len(clips)))


def validation_batches(
    config: TrainLifterConfig, poses: TrainingPoses, held: dict[str, list[np.ndarray]]
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Fixed held-out batches (1024 windows, drawn with seed + 1): the mocap clips' tails, composed poses on
    the training donors and, if any, the whole held-out clips and the own recordings' tails."""
    window = config.lifter.receptive_field
    rng = np.random.default_rng(config.seed + 1)
    tails = _uniform(held["mocap"])
    batches = {"mocap": sample_batch(tails, 1024, window, config.cameras, config.noise, rng)}
    if poses.donors is not None:
        composed = TrainingPoses(tails.clips, tails.weights, poses.donors, 1.0, poses.moving_fraction)
        batches["synthetic"] = sample_batch(composed, 1024, window, config.cameras, config.noise, rng)
    for name in ("clips", "own"):  # drawn last: without them the batches are those of earlier runs
        if name in held:
            batches[name] = sample_batch(_uniform(held[name]), 1024, window, config.cameras, config.noise, rng)
    return batches


def held_out_mm(model: Lifter, batches: dict[str, tuple[np.ndarray, np.ndarray]]) -> dict[str, float]:
    """MPJPE (mm) of `model` on each validation batch, in eval mode."""
    model.eval()
    with torch.no_grad():
        return {
            name: 1000 * mpjpe_loss(model(torch.from_numpy(x)), torch.from_numpy(y)).item()
            for name, (x, y) in batches.items()
        }


class BatchStream(torch.utils.data.IterableDataset):
    """Endless training batches (inputs, targets), sampled in a DataLoader worker so that sampling runs
    beside the optimizer step; `seed` (a sequence: the run's seed and the step it starts at) drives it."""

    def __init__(self, poses: TrainingPoses, config: TrainLifterConfig, seed: tuple[int, ...]) -> None:
        self.poses, self.config, self.seed = poses, config, seed

    def __iter__(self):
        rng = np.random.default_rng(self.seed)
        c = self.config
        while True:
            inputs, targets = sample_batch(self.poses, c.batch_size, c.lifter.receptive_field, c.cameras, c.noise, rng)
            yield torch.from_numpy(inputs), torch.from_numpy(targets)


def train_lifter(config: TrainLifterConfig, progress: bool = True, resume: bool = False) -> dict:
    """Train, log to TensorBoard, write the checkpoint atomically; return a summary. Every
    `checkpoint_every` steps the training state goes to `<log_dir>/latest.pt`; `resume` continues from it."""
    from torch.utils.tensorboard import SummaryWriter
    from tqdm import tqdm

    from vpa_drake.fileio import atomic_path

    torch.set_num_threads(config.threads)
    torch.manual_seed(config.seed)
    model, config = initial_model(config)
    rng = np.random.default_rng(config.seed)
    poses, held, used, skipped = training_poses(config, rng)
    validation = validation_batches(config, poses, held)
    optimizer = torch.optim.AdamW(model.parameters(), lr=config.learning_rate, weight_decay=1e-4)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimizer, config.learning_rate, total_steps=config.steps)
    state_path = Path(config.log_dir) / "latest.pt"
    start = 0
    if resume:
        if not state_path.is_file():
            raise InputError(f"--resume: no lifter training state at {state_path}")
        state = load_torch(state_path, "lifter training state")
        if state["steps"] != config.steps:
            raise InputError(f"--resume: {state_path} was a {state['steps']}-step run, not {config.steps}")
        for part, obj in (("model", model), ("optimizer", optimizer), ("schedule", schedule)):
            obj.load_state_dict(state[part])
        torch.set_rng_state(state["torch_rng"])  # dropout continues where it stopped
        start = state["step"]
    writer = SummaryWriter(str(config.log_dir))
    stream = torch.utils.data.DataLoader(
        BatchStream(poses, config, (config.seed, start)), batch_size=None, num_workers=1, prefetch_factor=4
    )
    val_mm = {name: float("nan") for name in validation}
    train_mm = float("nan")
    bar = tqdm(range(start, config.steps), desc="train-lifter", disable=not progress, initial=start, total=config.steps)
    for step, (inputs, targets) in zip(bar, stream, strict=False):
        model.train()
        loss = training_loss(model, inputs, targets)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        schedule.step()
        train_mm = 1000 * loss.item()
        writer.add_scalar("train/mpjpe_mm", train_mm, step)
        if step % 200 == 0 or step == config.steps - 1:
            val_mm = held_out_mm(model, validation)
            for name, value in val_mm.items():
                writer.add_scalar(f"val/{name}_mpjpe_mm", value, step)
        if (step + 1) % config.checkpoint_every == 0:
            with atomic_path(state_path) as tmp:
                torch.save(
                    {
                        "steps": config.steps,
                        "step": step + 1,
                        "model": model.state_dict(),
                        "optimizer": optimizer.state_dict(),
                        "schedule": schedule.state_dict(),
                        "torch_rng": torch.get_rng_state(),
                    },
                    tmp,
                )
        bar.set_postfix(train_mm=f"{train_mm:.0f}", **{f"val_{k}_mm": f"{v:.0f}" for k, v in val_mm.items()})
    writer.close()
    summary = {
        "steps": config.steps,
        "seed": config.seed,
        "resumed_at_step": start,
        "final_train_mpjpe_mm": round(train_mm, 1),
        "held_out_mpjpe_mm": round(val_mm["mocap"], 1),
        "held_out_synthetic_mpjpe_mm": round(val_mm.get("synthetic", float("nan")), 1),
        "held_out_clips_mpjpe_mm": round(val_mm.get("clips", float("nan")), 1),
        "held_out_own_mpjpe_mm": round(val_mm.get("own", float("nan")), 1),
        "initialized_from": str(config.init) if config.init else None,
        "clips": used,
        "skipped": skipped,
        "config": {k: str(v) for k, v in asdict(config).items()},
    }
    save_lifter(model.eval(), config.out, summary)
    return summary
