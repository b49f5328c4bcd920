"""Temporal 2D -> 3D lifting network (VideoPose3D-style temporal convolutions) and its use.

Input: the 14 limb joints in `LIFTER_INPUT_JOINTS` as normalized image coordinates over a window of
`receptive_field` frames, each frame centred on its mid-hip point and divided by its RMS radius (so the
camera's focal length, the distance and the image size drop out).
Output: all 21 HUMAN_JOINTS of each window's centre frame, camera frame (x right, y down, z forward), metres,
relative to the hips, which `lift_sequence` puts at the midpoint of the two hip joints (`mid_hips`). The torso
joints (spine, thorax, neck, clavicles) and the head are not taken from MediaPipe: the network places them as
real mocap skeletons do. A single image is a window of one repeated frame.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from vpa_drake.errors import InputError
from vpa_drake.pose.camera import PinholeCamera
from vpa_drake.pose.motion import HUMAN_BONES, HUMAN_JOINTS, JOINT_INDEX, MIRROR_JOINTS, mirror_name
from vpa_drake.validation import load_torch

LIFTER_INPUT_JOINTS: tuple[str, ...] = (
    "left_arm", "left_forearm", "left_hand", "right_arm", "right_forearm", "right_hand",
    "left_up_leg", "left_leg", "left_foot", "left_toe_base",
    "right_up_leg", "right_leg", "right_foot", "right_toe_base",
)  # fmt: skip
INPUT_INDEX: tuple[int, ...] = tuple(JOINT_INDEX[n] for n in LIFTER_INPUT_JOINTS)
_HIP_PAIR = (LIFTER_INPUT_JOINTS.index("left_up_leg"), LIFTER_INPUT_JOINTS.index("right_up_leg"))


# Index permutations that swap left and right (for mirroring and symmetric bone lengths; joints: MIRROR_JOINTS).
MIRROR_BONES: tuple[int, ...] = tuple(HUMAN_BONES.index((mirror_name(p), mirror_name(c))) for p, c in HUMAN_BONES)
MIRROR_INPUT: tuple[int, ...] = tuple(LIFTER_INPUT_JOINTS.index(mirror_name(n)) for n in LIFTER_INPUT_JOINTS)
DEFAULT_WEIGHTS = "pose/lifter.pt"
LIFT_BATCH = 2048  # windows per forward pass in `lift_sequence`


@dataclass(frozen=True)
class LifterConfig:
    """Network shape. The receptive field is the product of `filter_widths` (3*3*3 = 27 frames) at `fps`:
    training clips are resampled to it and every video is sampled at it, whatever its own frame rate."""

    channels: int = 256
    filter_widths: tuple[int, ...] = (3, 3, 3)
    dropout: float = 0.25
    fps: float = 30.0

    @property
    def receptive_field(self) -> int:
        return int(np.prod(self.filter_widths))


class TemporalLifter(nn.Module):
    """Temporal convolutions with residual blocks over one window (Pavllo et al. 2019, VideoPose3D), in the
    single-frame form VideoPose3D trains with: strided convolutions, each block's residual taken from the
    centre of the frames it spans, so a window of `receptive_field` frames gives its centre frame's joints."""

    def __init__(self, config: LifterConfig = LifterConfig()) -> None:
        super().__init__()
        self.config = config
        c, widths = config.channels, config.filter_widths
        self.expand = nn.Sequential(
            nn.Conv1d(2 * len(LIFTER_INPUT_JOINTS), c, widths[0], stride=widths[0], bias=False),
            nn.BatchNorm1d(c), nn.ReLU(), nn.Dropout(config.dropout),
        )  # fmt: skip
        self.blocks = nn.ModuleList(
            nn.Sequential(
                nn.Conv1d(c, c, width, stride=width, bias=False),
                nn.BatchNorm1d(c),
                nn.ReLU(),
                nn.Dropout(config.dropout),
                nn.Conv1d(c, c, 1, bias=False),
                nn.BatchNorm1d(c),
                nn.ReLU(),
                nn.Dropout(config.dropout),
            )  # fmt: skip
            for width in widths[1:]
        )
        self.shrink = nn.Conv1d(c, 3 * len(HUMAN_JOINTS), 1)

    def forward(self, keypoints: torch.Tensor) -> torch.Tensor:
        """(B, receptive_field, 14, 2) normalized keypoints -> (B, 21, 3): each window's centre frame, hip-relative
        metres."""
        batch, frames = keypoints.shape[:2]
        if frames != self.config.receptive_field:
            raise ValueError(f"the lifter takes windows of {self.config.receptive_field} frames, got {frames}")
        x = self.expand(keypoints.reshape(batch, frames, -1).transpose(1, 2))
        for block, width in zip(self.blocks, self.config.filter_widths[1:], strict=False):
            x = x[:, :, width // 2 :: width] + block(x)
        return self.shrink(x)[:, :, 0].reshape(batch, len(HUMAN_JOINTS), 3)


def normalize_keypoints(image_xy: np.ndarray) -> np.ndarray:
    """Normalized image coordinates of the input joints (..., 14, 2) -> centred on mid-hips and divided
    by the per-frame RMS radius, the network's input."""
    centre = 0.5 * (image_xy[..., _HIP_PAIR[0], :] + image_xy[..., _HIP_PAIR[1], :])
    centred = image_xy - centre[..., None, :]
    radius = np.sqrt((centred**2).sum(-1).mean(-1))
    return centred / np.maximum(radius, 1e-6)[..., None, None]


class LifterEnsemble(nn.Module):
    """Independently trained lifters of one shape whose estimates are averaged (less variance than one)."""

    def __init__(self, members: list[TemporalLifter]) -> None:
        super().__init__()
        if len({m.config for m in members}) != 1:
            raise InputError("lifter ensemble members must share one LifterConfig")
        self.members = nn.ModuleList(members)
        self.config = members[0].config

    def forward(self, keypoints: torch.Tensor) -> torch.Tensor:
        """The members' estimates (`TemporalLifter.forward`), averaged."""
        return torch.stack([m(keypoints) for m in self.members]).mean(0)


Lifter = TemporalLifter | LifterEnsemble


def networks(model: Lifter) -> list[TemporalLifter]:
    """The networks of a lifter: an ensemble's members, or the one network."""
    return list(model.members) if isinstance(model, LifterEnsemble) else [model]


def save_lifter(model: Lifter, path: str | os.PathLike, meta: dict) -> None:
    """Checkpoint: the network config, the weights of each member and notes (plain types only)."""
    from vpa_drake.fileio import atomic_path

    with atomic_path(path) as tmp:
        torch.save(
            {"config": asdict(model.config), "state_dicts": [m.state_dict() for m in networks(model)], "meta": meta},
            tmp,
        )


def load_lifter(path: str | os.PathLike | None = None) -> Lifter:
    """The trained lifter (default: the committed `models/pose/lifter.pt`), in eval mode: one network, or
    the ensemble of several when the checkpoint holds several."""
    return lifter_from_checkpoint(read_checkpoint(path), "lifter checkpoint" if path is None else str(path))


def read_checkpoint(path: str | os.PathLike | None = None) -> dict:
    """A lifter checkpoint's contents (plain types and tensors only; default: the committed weights), with the
    keys a lifter needs (a retargeting network's or other checkpoint is refused)."""
    from vpa_drake.paths import models_dir

    path = Path(path) if path is not None else models_dir() / DEFAULT_WEIGHTS
    if not path.is_file():
        raise InputError(f"{path}: lifter weights not found (train them with `vpa train-lifter`)")
    checkpoint = load_torch(path, "lifter checkpoint")
    if not isinstance(checkpoint, dict) or not {"config", "state_dicts"} <= set(checkpoint):
        raise InputError(f"{path}: not a lifter checkpoint (from `vpa train-lifter`): no config and state_dicts")
    return checkpoint


def lifter_from_checkpoint(checkpoint: dict, what: str = "lifter checkpoint") -> Lifter:
    """The network(s) a checkpoint holds, in eval mode; a checkpoint whose config or weights do not fit is an
    InputError naming `what` (its file)."""
    try:
        config = dict(checkpoint["config"])
        if config.pop(
            "visibility_input", False
        ):  # lifters trained while the option existed say False: the same network
            raise InputError(
                f"{what}: the lifter takes joint visibility as input, an option no longer supported "
                "(docs/history/rejected-variants.md)"
            )
        config = LifterConfig(**{**config, "filter_widths": tuple(config["filter_widths"])})
        members = []
        for state in checkpoint["state_dicts"]:
            members.append(TemporalLifter(config))
            members[-1].load_state_dict(state)
    except (KeyError, TypeError, ValueError, RuntimeError, AttributeError) as err:
        raise InputError(
            f"{what}: not a lifter checkpoint (from `vpa train-lifter`): {' '.join(str(err).split())[:160]}"
        ) from None
    if not members:
        raise InputError(f"{what}: the lifter checkpoint holds no networks")
    return (members[0] if len(members) == 1 else LifterEnsemble(members)).eval()


def temporal_windows(frames: np.ndarray, step: float, width: int) -> np.ndarray:
    """Per frame of `frames` (T, ...), a window (T, width, ...) centred on it whose samples are `step`
    frames apart, linearly interpolated, clamped at the clip's ends (a window of one repeated frame for T = 1)."""
    count = len(frames)
    times = np.arange(count)[:, None] + step * (np.arange(width) - width // 2)[None]
    times = np.clip(times, 0, count - 1)
    low = np.floor(times).astype(int)
    high = np.minimum(low + 1, count - 1)
    frac = (times - low).reshape(*times.shape, *([1] * (frames.ndim - 1)))
    return (1 - frac) * frames[low] + frac * frames[high]


def lift_sequence(
    model: Lifter, pixels: np.ndarray, camera: PinholeCamera, fps: float | None = None, flip: bool = True
) -> np.ndarray:
    """Lift a gap-free 2D track (T, 21, 2) in pixels to hip-relative camera-frame joints (T, 21, 3), the hips at
    the midpoint of the two hip joints (`mid_hips`).

    Each frame's window is sampled at the lifter's frame rate (`LifterConfig.fps`) from a track at `fps`
    (None: the same rate), interpolated, the ends clamped, so any T >= 1 works (one image too).
    `flip`: also lift the mirror image (x -> -x, left <-> right) and average it, mirrored back, with the
    direct estimate (test-time flip augmentation, as in VideoPose3D).
    """
    step = 1.0 if fps is None else fps / model.config.fps
    keypoints = normalize_keypoints(camera.normalize(pixels[:, INPUT_INDEX]))
    windows = temporal_windows(keypoints, step, model.config.receptive_field).astype(np.float32)
    mirror = np.array([-1.0, 1.0], np.float32)  # x -> -x
    views = [windows, windows[:, :, list(MIRROR_INPUT)] * mirror] if flip else [windows]
    with torch.no_grad():
        out = [
            np.concatenate(
                [model(torch.from_numpy(v[i : i + LIFT_BATCH])).numpy() for i in range(0, len(v), LIFT_BATCH)]
            )
            for v in views
        ]
    joints = 0.5 * (out[0] + out[1][:, list(MIRROR_JOINTS)] * np.array([-1.0, 1.0, 1.0])) if flip else out[0]
    joints = mid_hips(joints)
    return joints - joints[:, JOINT_INDEX["hips"] : JOINT_INDEX["hips"] + 1]


def mid_hips(joints: np.ndarray) -> np.ndarray:
    """Joints (..., 21, 3) with the hips put at the midpoint of the two hip joints (up legs): the video path's
    definition (MediaPipe's mid-hips, Human3.6M's pelvis). The training mocap roots differ (CMU-style BVH and
    OMOMO roots sit ~10 cm above that midpoint, the other sources at it), so a network trained on them as they
    are outputs a mix of both, which `lift_sequence` replaces."""
    out = joints.copy()
    out[..., JOINT_INDEX["hips"], :] = 0.5 * (
        joints[..., JOINT_INDEX["left_up_leg"], :] + joints[..., JOINT_INDEX["right_up_leg"], :]
    )
    return out


def enforce_bone_lengths(joints: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Give every frame the clip's bone lengths: the weighted median of each bone, averaged over left
    and right, applied from the hips outwards along each bone's estimated direction. (T, 21, 3)."""
    parents = np.array([JOINT_INDEX[p] for p, _ in HUMAN_BONES])
    children = np.array([JOINT_INDEX[c] for _, c in HUMAN_BONES])
    vectors = joints[:, children] - joints[:, parents]
    lengths = np.linalg.norm(vectors, axis=-1)
    keep = weights > 0.5 * weights.max() if weights.max() > 0 else np.ones(len(weights), bool)
    median = np.median(lengths[keep], axis=0)
    target = 0.5 * (median + median[list(MIRROR_BONES)])
    units = vectors / np.maximum(lengths, 1e-9)[..., None]
    out = joints.copy()
    for b, (parent, child) in enumerate(zip(parents, children, strict=False)):
        out[:, child] = out[:, parent] + target[b] * units[:, b]
    return out
