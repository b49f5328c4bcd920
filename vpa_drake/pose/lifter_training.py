"""Train the temporal lifter on 2D projections of 3D poses seen from random virtual cameras.

The poses: windows of the real mocap clips (resampled to the lifter's `fps`), of the action catalogue's generated
trials (`vpa_drake.actions`: squats, bends, lifts, carries), and procedurally composed poses
(`synthetic_poses`: sitting, kneeling, squatting, reaching, arms raised) on mocap torsos and bone lengths.
Every window is optionally mirrored, scaled, frozen into one repeated frame (single images), viewed by a
random pinhole camera around the person and projected to 2D with MediaPipe-like errors (per-sample noise
level, larger at wrists and ankles, occasional gross outliers, landmark definitions offset from the mocap joint centres), normalized like video
keypoints; the target is the centre frame's 21 joints in that camera's frame relative to the hips. One seed
drives the sampling, the initialization and dropout.
Held out: the last part of every mocap clip and, by file name (`held_out_clips`), whole clips, so that what a
new data source adds can be scored on clips of it that were never trained on.
Fine-tuning (`init`, `own_dirs`): start from a trained lifter (one network or an ensemble, each member fitting the
targets) and give the user's own recordings (e.g. `vpa pose --calibration` outputs) a fixed share of every batch,
the rest drawn as in training so that the general prior is kept.
"""

from __future__ import annotations

import fnmatch
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import torch

from vpa_drake.errors import InputError
from vpa_drake.pose.lifting import (
    INPUT_INDEX,
    LIFTER_INPUT_JOINTS,
    MIRROR_BONES,
    MIRROR_JOINTS,
    Lifter,
    LifterConfig,
    LifterEnsemble,
    TemporalLifter,
    lifter_from_checkpoint,
    normalize_keypoints,
    read_checkpoint,
    save_lifter,
)
from vpa_drake.pose.motion import HUMAN_BONES, HUMAN_JOINTS, JOINT_INDEX
from vpa_drake.pose.synthetic_poses import Donors, make_donors, synthetic_windows
from vpa_drake.validation import load_torch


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
    elevation_deg: tuple[float, float] = (-10.0, 45.0)  # eye-level lab cameras to high site cameras
    roll_deg: float = 5.0
    aim_offset_m: float = 0.4  # the person is off the optical axis by up to this much
    scale: tuple[float, float] = (0.85, 1.15)
    bone_scale: float = 0.1  # every bone (left and right alike) scaled by up to this fraction
    limb_rotation_deg: float = 60.0  # a limb's subtree turned about its joint by up to this angle ...
    limb_rotation_probability: float = 0.25  # ... this often per limb, for poses the mocap lacks (sitting)
    static_fraction: float = 0.2  # samples that are one repeated frame (single images)


@dataclass(frozen=True)
class KeypointNoiseConfig:
    """2D errors like MediaPipe's, in units of the body's RMS radius unless stated."""

    std: float = 0.04  # mean 2D noise std ...
    level: tuple[float, float] = (0.3, 1.7)  # ... times a per-sample factor (clean and noisy detections)
    distal_factor: float = 1.5  # wrists, ankles and toes are noisier
    outlier_probability: float = 0.04  # per joint and sample: a gross error held over the window
    outlier_std: float = 0.3
    definition_offset_m: float = 0.02  # per joint and sample: the landmark is not the mocap joint centre


@dataclass(frozen=True)
class PoseMixConfig:
    """Where the training poses come from (fractions of every batch; the rest is real mocap)."""

    synthetic_fraction: float = 0.35
    action_fraction: float = 0.2
    moving_fraction: float = 0.5  # synthetic windows that move between two poses instead of holding one
    action_subjects: int = 3  # generated trials per catalogue action (one repetition each)
    donors_per_clip: int = 200  # upright mocap frames per clip lending torsos to the synthetic poses
    own_fraction: float = 0.3  # of every batch from the own recordings (`TrainLifterConfig.own_dirs`), if any

    def __post_init__(self) -> None:
        if not 0.0 <= self.own_fraction < 1.0:
            raise InputError(f"lifter training mix: own_fraction must be in [0, 1), got {self.own_fraction}")


@dataclass(frozen=True)
class TrainingPoses:
    """Everything a batch is drawn from: clips (mocap and actions) with sampling weights, and donors."""

    clips: list[np.ndarray]
    weights: np.ndarray
    donors: Donors | None = None
    synthetic_fraction: float = 0.0
    moving_fraction: float = 0.5


@dataclass(frozen=True)
class TrainLifterConfig:
    """`vpa train-lifter` settings."""

    mocap_dirs: tuple[Path, ...]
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


def load_clips(mocap_dirs: tuple[Path, ...], fps: float, min_frames: int) -> tuple[list[np.ndarray], list[str], list[str]]:
    """Every readable human mocap file under each of `mocap_dirs` with at least `min_frames` frames once
    resampled to `fps`, but those of the motion library's held-out groups (models/library/split.yaml: no learned
    stage trains on them). Returns (clips, used, skipped)."""
    from vpa_drake.library.sources import SHARED
    from vpa_drake.library.split import HELDOUT, load_split
    from vpa_drake.pose.readers import MOCAP_KINDS, READERS, read_motion

    split = load_split()

    suffixes = tuple(ext for ext, (kind, _) in READERS.items() if kind in MOCAP_KINDS)
    missing = [str(d) for d in mocap_dirs if not Path(d).is_dir()]
    if missing:
        raise InputError(f"mocap folder(s) not found: {', '.join(missing)}")
    clips, used, skipped = [], [], []
    files = [sorted(p for p in Path(d).rglob("*") if p.suffix.lower() in suffixes) for d in mocap_dirs]
    for path in (p for folder in files for p in folder):
        if path.stem in SHARED and split.of(SHARED[path.stem][0]) == HELDOUT:
            skipped.append(f"{path}: held out (models/library/split.yaml)")
            continue
        try:
            clip = read_motion(path).resample(fps).joints
        except InputError as err:
            skipped.append(f"{path}: {err}")
            continue
        if len(clip) < min_frames:
            skipped.append(f"{path}: {len(clip)} frames at {fps:g} fps, shorter than a window ({min_frames})")
            continue
        clips.append(clip)
        used.append(str(path))
    if not clips:
        raise InputError(f"{', '.join(map(str, mocap_dirs)) or 'no mocap folder'}: no readable mocap clips ({', '.join(suffixes)}) "
                         f"of at least {min_frames} frames found")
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


def scale_bones(windows: np.ndarray, factors: np.ndarray) -> np.ndarray:
    """Windows (B, T, 21, 3) with bone b of sample i lengthened by factors[i, b], from the hips out."""
    out = windows.copy()
    for b, (parent, child) in enumerate(HUMAN_BONES):
        p, c = JOINT_INDEX[parent], JOINT_INDEX[child]
        out[:, :, c] = out[:, :, p] + factors[:, b, None, None] * (windows[:, :, c] - windows[:, :, p])
    return out


def action_clips(subjects: int, seed: int) -> list[np.ndarray]:
    """Generated trials of every catalogue action (parametric: the same on every machine), joints (T, 21, 3)."""
    from vpa_drake.actions import catalogue, trials

    return [m.joints.astype(np.float32) for name in catalogue().actions
            for m in trials(name, subjects=subjects, reps=1, seed=seed, real=False).values()]  # fmt: skip


DISTAL = np.array([n.endswith(("_hand", "_foot", "_toe_base")) for n in LIFTER_INPUT_JOINTS])

def pose_windows(poses: TrainingPoses, batch: int, window: int, rng: np.random.Generator) -> np.ndarray:
    """World windows (batch, window, 21, 3): random clip windows, and composed poses for a fraction."""
    synthetic = rng.random(batch) < (poses.synthetic_fraction if poses.donors is not None else 0.0)
    windows = np.empty((batch, window, len(HUMAN_JOINTS), 3))
    for b, k in zip(np.flatnonzero(~synthetic), rng.choice(len(poses.clips), size=int((~synthetic).sum()), p=poses.weights)):
        clip = poses.clips[k]
        start = rng.integers(0, len(clip) - window + 1)
        windows[b] = clip[start : start + window]
    if synthetic.any():
        windows[synthetic] = synthetic_windows(poses.donors, int(synthetic.sum()), window, poses.moving_fraction, rng)
    return windows


def view_windows(
    windows: np.ndarray, cams: VirtualCameraConfig, noise: KeypointNoiseConfig, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Augment world windows (B, T, 21, 3), view them by random cameras: inputs (B, T, 14, 2) with 2D
    errors, targets (B, 21, 3) = the centre frame in the camera frame relative to the hips."""
    batch, window = windows.shape[:2]
    half = window // 2
    windows = windows.copy()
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

    seen = camera[:, :, INPUT_INDEX] + rng.normal(0.0, noise.definition_offset_m, (batch, 1, len(INPUT_INDEX), 3))
    inputs = normalize_keypoints(seen[..., :2] / seen[..., 2:3])
    std = noise.std * rng.uniform(*noise.level, (batch, 1, 1, 1)) * np.where(DISTAL, noise.distal_factor, 1.0)[:, None]
    inputs += rng.normal(0.0, 1.0, inputs.shape) * std
    outliers = rng.random((batch, 1, len(INPUT_INDEX), 1)) < noise.outlier_probability
    inputs += outliers * rng.normal(0.0, noise.outlier_std, (batch, 1, len(INPUT_INDEX), 2))
    centre = camera[:, half]
    targets = centre - centre[:, JOINT_INDEX["hips"] : JOINT_INDEX["hips"] + 1]
    return inputs.astype(np.float32), targets.astype(np.float32)


def sample_batch(
    poses: TrainingPoses, batch: int, window: int, cams: VirtualCameraConfig, noise: KeypointNoiseConfig, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Inputs (B, window, 14, 2) and targets (B, 21, 3): random poses seen by random cameras."""
    return view_windows(pose_windows(poses, batch, window, rng), cams, noise, rng)


def mpjpe_loss(prediction: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Mean per-joint position error (metres)."""
    return torch.linalg.norm(prediction - target, dim=-1).mean()


def _networks(model: Lifter) -> list[TemporalLifter]:
    """The networks of a lifter: an ensemble's members, or the one network."""
    return list(model.members) if isinstance(model, LifterEnsemble) else [model]


def training_loss(model: Lifter, inputs: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    """`mpjpe_loss` of one network, or the mean of an ensemble's members' own (each stays a lifter by itself)."""
    return torch.stack([mpjpe_loss(m(inputs), targets) for m in _networks(model)]).mean()


def initial_model(config: TrainLifterConfig) -> tuple[Lifter, TrainLifterConfig]:
    """A fresh `TemporalLifter`, or the lifter of `config.init` (with `config.lifter` set to its shape)."""
    if config.init is None:
        return TemporalLifter(config.lifter), config
    model = lifter_from_checkpoint(read_checkpoint(config.init), str(config.init))
    return model, replace(config, lifter=model.config)


def split_held_out_clips(
    clips: list[np.ndarray], used: list[str], patterns: tuple[str, ...]
) -> tuple[list[np.ndarray], list[np.ndarray], list[str]]:
    """(clips to train on, whole clips held out, `used` with the held-out ones marked): a clip is held out when its
    file name matches one of `patterns`; a pattern that matches nothing, or leaves nothing to train on, is an error."""
    names = [Path(u).name for u in used]
    for pattern in patterns:
        if not any(fnmatch.fnmatch(n, pattern) for n in names):
            raise InputError(f"held-out clip pattern {pattern!r} matches none of the {len(names)} mocap clips")
    held = [any(fnmatch.fnmatch(n, p) for p in patterns) for n in names]
    if all(held):
        raise InputError(f"held-out clip patterns {list(patterns)} leave no mocap clip to train on")
    marked = [f"{u} (held out)" if h else u for u, h in zip(used, held)]
    return [c for c, h in zip(clips, held) if not h], [c for c, h in zip(clips, held) if h], marked


def split_tails(clips: list[np.ndarray], fraction: float, window: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """(heads to train on, held-out tails): the last `fraction` of every clip (>= `window` frames) is held out,
    where that leaves a whole window beyond the head's last centre frame."""
    cut = [max(window, int(len(c) * (1 - fraction))) for c in clips]
    heads = [c[:n] for c, n in zip(clips, cut)]
    tails = [c[n - window // 2 :] for c, n in zip(clips, cut) if len(c) - n + window // 2 >= window]
    return heads, tails


def training_poses(config: TrainLifterConfig, rng: np.random.Generator) -> tuple[TrainingPoses, dict[str, list[np.ndarray]], list[str], list[str]]:
    """The training poses (mocap heads, action trials, own recordings' heads, donors), the held-out clips
    ("mocap": every training clip's tail; "clips": the whole clips of `held_out_clips`, if any; "own": the own
    recordings' tails, if long enough), used, skipped."""
    window = config.lifter.receptive_field
    clips, used, skipped = load_clips(config.mocap_dirs, config.lifter.fps, window)
    clips, whole, used = split_held_out_clips(clips, used, config.held_out_clips)
    train, held = split_tails(clips, config.validation_fraction, window)  # every clip has >= window frames (load_clips)
    own_train, own_held = [], []
    if config.own_dirs:
        own, own_used, own_skipped = load_clips(config.own_dirs, config.lifter.fps, window)
        own_train, own_held = split_tails(own, config.validation_fraction, window)
        used, skipped = used + [f"{u} (own)" for u in own_used], skipped + own_skipped
    mix = config.mix
    actions = [c for c in action_clips(mix.action_subjects, config.seed) if len(c) >= window] if mix.action_fraction > 0 else []
    action_share = mix.action_fraction / (1.0 - mix.synthetic_fraction) if actions else 0.0
    own_share = mix.own_fraction / (1.0 - mix.synthetic_fraction) if own_train else 0.0
    if action_share + own_share >= 1.0:
        raise InputError(f"lifter training mix: actions {mix.action_fraction} + own recordings {mix.own_fraction} leave no real mocap")
    mocap_weights = np.sqrt([len(c) for c in train])
    own_weights = np.sqrt([len(c) for c in own_train])
    weights = np.concatenate([
        (1.0 - action_share - own_share) * mocap_weights / mocap_weights.sum(),
        np.full(len(actions), action_share / max(len(actions), 1)),
        own_share * own_weights / max(own_weights.sum(), 1.0),
    ])  # fmt: skip
    donors = make_donors(train, mix.donors_per_clip, rng) if mix.synthetic_fraction > 0 else None
    poses = TrainingPoses(train + actions + own_train, weights, donors, mix.synthetic_fraction, mix.moving_fraction)
    held_out = {"mocap": held or train, **({"clips": whole} if whole else {}), **({"own": own_held} if own_held else {})}
    return poses, held_out, used + [f"vpa_drake.actions: {len(actions)} generated trials"], skipped


def _uniform(clips: list[np.ndarray]) -> TrainingPoses:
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
        return {name: 1000 * mpjpe_loss(model(torch.from_numpy(x)), torch.from_numpy(y)).item() for name, (x, y) in batches.items()}


def combine_lifters(
    paths: list[Path], out: Path, mocap_dirs: tuple[Path, ...], seed: int = 0, held_out_clips: tuple[str, ...] = ()
) -> dict:
    """Average independently trained lifters into one ensemble checkpoint; score every member and the
    ensemble on the same held-out batches (`validation_batches` of `seed`, `held_out_clips` held out as the members
    were trained). Returns those scores (mm)."""
    checkpoints = [read_checkpoint(p) for p in paths]
    members = [lifter_from_checkpoint(c, str(p)) for c, p in zip(checkpoints, paths)]
    if any(isinstance(m, LifterEnsemble) for m in members) or len(members) < 2:
        raise InputError("combine at least two single lifters (not ensembles)")
    ensemble = LifterEnsemble(members)
    config = TrainLifterConfig(mocap_dirs=mocap_dirs, seed=seed, lifter=ensemble.config, held_out_clips=held_out_clips)
    poses, held, _, _ = training_poses(config, np.random.default_rng(seed))
    batches = validation_batches(config, poses, held)
    scores = {str(p): held_out_mm(m, batches) for p, m in zip(paths, members)}
    scores["ensemble"] = held_out_mm(ensemble, batches)
    save_lifter(ensemble, out, {"members": [c["meta"] for c in checkpoints], "held_out_mpjpe_mm": scores})
    return scores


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
    stream = torch.utils.data.DataLoader(BatchStream(poses, config, (config.seed, start)), batch_size=None, num_workers=1, prefetch_factor=4)
    val_mm = {name: float("nan") for name in validation}
    train_mm = float("nan")
    bar = tqdm(range(start, config.steps), desc="train-lifter", disable=not progress, initial=start, total=config.steps)
    for step, (inputs, targets) in zip(bar, stream):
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
                torch.save({"steps": config.steps, "step": step + 1, "model": model.state_dict(), "optimizer": optimizer.state_dict(),
                            "schedule": schedule.state_dict(), "torch_rng": torch.get_rng_state()}, tmp)  # fmt: skip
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
