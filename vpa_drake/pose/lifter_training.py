"""Train the temporal lifter on 2D projections of real mocap seen from random virtual cameras.

Every sample: a window of a mocap clip (resampled to `fps`), optionally mirrored, scaled and frozen into
one repeated frame (single images), viewed by a random pinhole camera around the person, projected
to 2D with noise, normalized like video keypoints; the target is the centre frame's 21 joints in that
camera's frame relative to the hips. Only a handful of clips exist, so the cameras, mirroring and scale
carry the variety. One seed drives the sampling, the initialization and dropout.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch

from vpa_drake.errors import InputError
from vpa_drake.pose.lifting import (
    INPUT_INDEX,
    MIRROR_BONES,
    MIRROR_JOINTS,
    LifterConfig,
    TemporalLifter,
    normalize_keypoints,
    save_lifter,
)
from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX, HumanMotion

MOCAP_SUFFIXES = (".bvh", ".c3d", ".npz")

# Pose augmentation: (pivot joint, joints that turn about it), parents before children.
LIMB_SUBTREES: tuple[tuple[str, tuple[str, ...]], ...] = tuple(
    item
    for side in ("left", "right")
    for item in (
        (f"{side}_up_leg", (f"{side}_leg", f"{side}_foot", f"{side}_toe_base")),
        (f"{side}_leg", (f"{side}_foot", f"{side}_toe_base")),
        (f"{side}_arm", (f"{side}_forearm", f"{side}_hand")),
        (f"{side}_forearm", (f"{side}_hand",)),
    )
)


@dataclass(frozen=True)
class VirtualCameraConfig:
    """Ranges of the random cameras (uniform)."""

    distance_m: tuple[float, float] = (2.0, 8.0)
    elevation_deg: tuple[float, float] = (-10.0, 35.0)
    roll_deg: float = 5.0
    aim_offset_m: float = 0.4  # the person is off the optical axis by up to this much
    keypoint_noise: float = 0.04  # 2D noise std in units of the body's RMS radius
    scale: tuple[float, float] = (0.85, 1.15)
    bone_scale: float = 0.1  # every bone (left and right alike) scaled by up to this fraction
    limb_rotation_deg: float = 60.0  # a limb's subtree turned about its joint by up to this angle ...
    limb_rotation_probability: float = 0.25  # ... this often per limb, for poses the mocap lacks (sitting)
    static_fraction: float = 0.2  # samples that are one repeated frame (single images)


@dataclass(frozen=True)
class TrainLifterConfig:
    """`vpa train-lifter` settings."""

    mocap_dir: Path
    out: Path = Path("models/pose/lifter.pt")
    log_dir: Path = Path("runs/lifter")
    steps: int = 3000
    batch_size: int = 256
    learning_rate: float = 1e-3
    fps: float = 30.0
    seed: int = 0
    threads: int = 1
    validation_fraction: float = 0.1  # the last part of every clip, never trained on
    lifter: LifterConfig = field(default_factory=LifterConfig)
    cameras: VirtualCameraConfig = field(default_factory=VirtualCameraConfig)


def resample(motion: HumanMotion, fps: float) -> np.ndarray:
    """Joints (T', 21, 3) linearly resampled to `fps`."""
    times = np.arange(0.0, motion.duration_s - 1.0 / motion.fps + 1e-9, 1.0 / fps)
    source = np.arange(motion.num_frames) / motion.fps
    flat = motion.joints.reshape(motion.num_frames, -1)
    out = np.stack([np.interp(times, source, flat[:, k]) for k in range(flat.shape[1])], axis=1)
    return out.reshape(len(times), *motion.joints.shape[1:]).astype(np.float32)


def load_clips(mocap_dir: Path, fps: float) -> tuple[list[np.ndarray], list[str], list[str]]:
    """Every readable human mocap file under `mocap_dir`, resampled. Returns (clips, used, skipped)."""
    from vpa_drake.pose.readers import read_motion

    clips, used, skipped = [], [], []
    for path in sorted(p for p in Path(mocap_dir).rglob("*") if p.suffix.lower() in MOCAP_SUFFIXES):
        try:
            clips.append(resample(read_motion(path), fps))
            used.append(str(path))
        except InputError as err:
            skipped.append(f"{path}: {err}")
    if not clips:
        raise InputError(f"{mocap_dir}: no readable mocap clips (.bvh, .c3d, .npz) found")
    return clips, used, skipped


def _look_at(position: np.ndarray, target: np.ndarray, roll: np.ndarray) -> np.ndarray:
    """Camera rotations (B, 3, 3), rows = camera x (right), y (down), z (forward) in world coordinates."""
    z = target - position
    z /= np.linalg.norm(z, axis=-1, keepdims=True)
    x = np.cross(z, np.array([0.0, 0.0, 1.0]))
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    y = np.cross(z, x)
    c, s = np.cos(roll)[:, None], np.sin(roll)[:, None]
    return np.stack([c * x + s * y, -s * x + c * y, z], axis=1)


def scale_bones(windows: np.ndarray, factors: np.ndarray) -> np.ndarray:
    """Windows (B, T, 21, 3) with bone b of sample i lengthened by factors[i, b], from the hips out."""
    out = windows.copy()
    for b, (parent, child) in enumerate(HUMAN_BONES):
        p, c = JOINT_INDEX[parent], JOINT_INDEX[child]
        out[:, :, c] = out[:, :, p] + factors[:, b, None, None] * (windows[:, :, c] - windows[:, :, p])
    return out


def random_rotations(count: int, max_angle: float, rng: np.random.Generator) -> np.ndarray:
    """(count, 3, 3) rotations about uniformly random axes by uniform angles in [0, max_angle] (Rodrigues)."""
    axis = rng.normal(size=(count, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = rng.uniform(0, max_angle, count)[:, None, None]
    k = np.zeros((count, 3, 3))
    k[:, [2, 0, 1], [1, 2, 0]] = axis
    k[:, [1, 2, 0], [2, 0, 1]] = -axis
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def turn_limbs(windows: np.ndarray, cams: VirtualCameraConfig, rng: np.random.Generator) -> np.ndarray:
    """Windows (B, T, 21, 3) with random limb subtrees turned about their joints (`LIMB_SUBTREES`)."""
    out = windows.copy()
    for pivot, moved in LIMB_SUBTREES:
        chosen = np.flatnonzero(rng.random(len(out)) < cams.limb_rotation_probability)
        rotation = random_rotations(len(chosen), np.radians(cams.limb_rotation_deg), rng)
        idx = [JOINT_INDEX[n] for n in moved]
        centre = out[chosen][:, :, JOINT_INDEX[pivot], None]
        out[chosen[:, None, None], np.arange(out.shape[1])[None, :, None], np.array(idx)[None, None]] = (
            centre + np.einsum("bij,btkj->btki", rotation, out[chosen][:, :, idx] - centre)
        )
    return out


def sample_batch(
    clips: list[np.ndarray], weights: np.ndarray, batch: int, window: int, cams: VirtualCameraConfig, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Inputs (B, window, 14, 2) and targets (B, 21, 3) from random windows seen by random cameras."""
    half = window // 2
    picks = rng.choice(len(clips), size=batch, p=weights)
    windows = np.empty((batch, window, *clips[0].shape[1:]))
    for b, k in enumerate(picks):
        clip = clips[k]
        start = rng.integers(0, len(clip) - window + 1)
        windows[b] = clip[start : start + window]
    static = rng.random(batch) < cams.static_fraction
    windows[static] = windows[static, half : half + 1]
    mirror = rng.random(batch) < 0.5
    windows[mirror] = windows[mirror][:, :, list(MIRROR_JOINTS)] * np.array([-1.0, 1.0, 1.0])
    bones = rng.uniform(-cams.bone_scale, cams.bone_scale, (batch, len(HUMAN_BONES)))
    windows = turn_limbs(scale_bones(windows, 1.0 + 0.5 * (bones + bones[:, list(MIRROR_BONES)])), cams, rng)
    windows *= rng.uniform(*cams.scale, size=(batch, 1, 1, 1))

    hips = windows[:, half, JOINT_INDEX["hips"]]
    yaw = rng.uniform(0, 2 * np.pi, batch)
    elevation = np.radians(rng.uniform(*cams.elevation_deg, batch))
    distance = rng.uniform(*cams.distance_m, batch)
    direction = np.stack([np.cos(elevation) * np.cos(yaw), np.cos(elevation) * np.sin(yaw), np.sin(elevation)], -1)
    target = hips + rng.uniform(-cams.aim_offset_m, cams.aim_offset_m, (batch, 3))
    position = target + distance[:, None] * direction
    rotation = _look_at(position, target, np.radians(rng.uniform(-cams.roll_deg, cams.roll_deg, batch)))
    camera = np.einsum("bij,btkj->btki", rotation, windows - position[:, None, None])

    image = camera[:, :, INPUT_INDEX, :2] / camera[:, :, INPUT_INDEX, 2:3]
    inputs = normalize_keypoints(image)
    inputs += rng.normal(0.0, cams.keypoint_noise, inputs.shape)
    centre = camera[:, half]
    targets = centre - centre[:, JOINT_INDEX["hips"] : JOINT_INDEX["hips"] + 1]
    return inputs.astype(np.float32), targets.astype(np.float32)


def mpjpe_loss(prediction: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Mean per-joint position error (metres)."""
    return torch.linalg.norm(prediction - target, dim=-1).mean()


def train_lifter(config: TrainLifterConfig, progress: bool = True) -> dict:
    """Train, log to TensorBoard, write the checkpoint atomically; return a summary."""
    from torch.utils.tensorboard import SummaryWriter
    from tqdm import tqdm

    torch.set_num_threads(config.threads)
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    clips, used, skipped = load_clips(config.mocap_dir, config.fps)
    window = config.lifter.receptive_field
    cut = [max(window, int(len(c) * (1 - config.validation_fraction))) for c in clips]
    train = [c[:n] for c, n in zip(clips, cut) if n >= window]
    held = [c[n - window // 2 :] for c, n in zip(clips, cut) if len(c) - n + window // 2 >= window]
    weights = np.sqrt([len(c) for c in train])
    weights /= weights.sum()
    val_weights = np.full(len(held), 1.0 / len(held)) if held else None
    val_inputs, val_targets = sample_batch(
        held or train, val_weights if held else weights, 1024, window, config.cameras, np.random.default_rng(config.seed + 1)
    )

    model = TemporalLifter(config.lifter)
    optimizer = torch.optim.AdamW(model.parameters(), lr=config.learning_rate, weight_decay=1e-4)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimizer, config.learning_rate, total_steps=config.steps)
    writer = SummaryWriter(str(config.log_dir))
    val_mm = float("nan")
    bar = tqdm(range(config.steps), desc="train-lifter", disable=not progress)
    for step in bar:
        model.train()
        inputs, targets = sample_batch(train, weights, config.batch_size, window, config.cameras, rng)
        loss = mpjpe_loss(model(torch.from_numpy(inputs))[:, 0], torch.from_numpy(targets))
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        schedule.step()
        writer.add_scalar("train/mpjpe_mm", 1000 * loss.item(), step)
        if step % 200 == 0 or step == config.steps - 1:
            model.eval()
            with torch.no_grad():
                val_mm = 1000 * mpjpe_loss(model(torch.from_numpy(val_inputs))[:, 0], torch.from_numpy(val_targets)).item()
            writer.add_scalar("val/mpjpe_mm", val_mm, step)
        bar.set_postfix(train_mm=f"{1000 * loss.item():.0f}", val_mm=f"{val_mm:.0f}")
    writer.close()
    summary = {
        "steps": config.steps,
        "seed": config.seed,
        "final_train_mpjpe_mm": round(1000 * loss.item(), 1),
        "held_out_mpjpe_mm": round(val_mm, 1),
        "clips": used,
        "skipped": skipped,
        "config": {k: str(v) for k, v in asdict(config).items()},
    }
    save_lifter(model.eval(), config.out, summary)
    return summary
