"""The paper's retargeting network: E_h (human -> latent), E_r (robot -> latent), D_r (latent -> robot).

Each is an MLP with 8 hidden layers of 128 ReLU units. D_r ends in a differentiable-FK head: it outputs the robot's
joint angles (23 on the G1, 19 on the H1; tanh-squashed into its position limits, so limits always hold) and the
pelvis tilt, and forward kinematics turns them into the 14 keypoints. A network is trained for one robot (a
RobotSpec); its checkpoint records which (`robot`), and loading it builds that robot's head. Inference is
D_r(E_h(human)), then the limb stage: a batched IK step of the issue's "14 keypoints -> 23 joint angles" that moves
each limb's four joints (hip pitch/roll/yaw + knee, shoulder pitch/roll/yaw + elbow) a few damped Gauss-Newton steps
so its two distal keypoints lie along the human's bone directions at the robot's bone lengths (the IK's
bone-direction rule), starting from the network's angles. Poses are in canonical body frames
(vpa_drake/retarget/features.py).
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import nn

from vpa_drake.errors import InputError
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.retarget.features import (
    HUMAN_FEATURES,
    ROBOT_FEATURES,
    canonical_human,
    human_heading,
    tilt_matrix,
    yaw_rotation,
)
from vpa_drake.retarget.limb_stage import LIMB_STAGE, LimbStage, LimbStageConfig
from vpa_drake.retarget.losses import LossWeights
from vpa_drake.retarget.motion import RobotMotion, smooth_in_time
from vpa_drake.retarget.torch_fk import RobotForwardKinematics
from vpa_drake.robots import G1, RobotSpec, get_robot
from vpa_drake.robots.spec import QPOS_ROOT_POS, QPOS_ROOT_QUAT
from vpa_drake.validation import load_torch

# Gaussian smoothing in time (s) of a clip's joints and pelvis tilt, after the limb stage: the network sees each
# frame alone, and on unseen mocap 18 % of its frames had a joint moving faster than 10 rad/s (a knee or elbow
# jumping 0.2 rad in one frame at 50 fps; the stance pinning turned the jumps of the legs into root jumps of up to
# 8.7 m/s). The smallest sigma at which no training clip's joint-speed p99 exceeds its IK ground truth's (0.02 s:
# 6 % of the training clips still did); seen MPJPE unchanged (13.3 mm); unseen, with the stage's damping of
# LIMB_STAGE, 46.8 -> 44.2 mm and 2 % of frames above 10 rad/s (BENCHMARKS.md).
SMOOTHING_SIGMA_S = 0.04
# D_r's pre-tanh outputs beyond this get the saturation penalty (tanh' = 0.07 at 2: 96 % of a joint's half-range).
SATURATION_BOUND = 2.0
DEFAULT_WEIGHTS = G1.retarget_weights  # relative to vpa_drake.paths.models_dir(); a robot's: spec.retarget_weights


@dataclass(frozen=True)
class NetConfig:
    """Architecture and loss choices; where the paper is ambiguous the choice is stated here.

    Attributes:
        latent_dim: Latent size. The paper does not state it clearly ("d = 14" is read as the 14 robot
            keypoints that make a robot pose, not the latent size); 64 is our choice.
        hidden: Hidden units per layer (paper: 128).
        layers: Hidden layers per MLP (paper: 8).
        margin: Triplet margin c (paper: 0.3).
        normalise_latent: Latents live on the unit sphere, so the margin 0.3 has a fixed meaning.
        length_unit_m: L2 measures keypoint error in this unit (0.1 m), so L2 and L1 are of similar size.
        joint_weight: Weight of the joint-angle and tilt squared error (rad^2) inside L2 (0.1 beat 1 in short runs:
            the keypoints matter, the angles only disambiguate).
        paired_reconstruction: L2 also compares D_r(E_h(human)) with the human pose's IK robot pose (the
            pairs the ground-truth retargeter made); False = the paper's unsupervised D_r(E_r(robot)) only.
        paired_robot_prob: Probability that a triplet's robot pose is the IK pair of the anchor human pose
            (else a random robot pose), so both easy and hard triplets occur.
        max_tilt_rad: Bound of the pelvis roll/pitch output (tanh-squashed).
        saturation_weight: Weight of a penalty inside L2 on D_r's pre-tanh outputs beyond +-SATURATION_BOUND, where
            tanh's slope is under 7 %: an output pushed that far gets almost no gradient from the angle and keypoint
            losses and stays at its joint limit. The first H1 network (0) held the left elbow at its upper limit
            (2.61 rad) on the wood panel carry, whose IK angle is -0.45 (0 = the committed G1 network's setting).
        weights: Eq. 5 weights (9.3, 4.7, 1); a zero weight removes that loss (the ablations).
        limb_stage: The inference-time limb stage (checkpoints saved before it existed get the default).
    """

    latent_dim: int = 64
    hidden: int = 128
    layers: int = 8
    margin: float = 0.3
    normalise_latent: bool = True
    length_unit_m: float = 0.1
    joint_weight: float = 0.1
    paired_reconstruction: bool = True
    paired_robot_prob: float = 0.5
    max_tilt_rad: float = 1.0
    saturation_weight: float = 0.0
    weights: LossWeights = field(default_factory=LossWeights)
    limb_stage: LimbStageConfig = field(default_factory=LimbStageConfig)

    @classmethod
    def from_dict(cls, raw: dict) -> NetConfig:
        """Rebuild from `asdict` output (as stored in checkpoints)."""
        raw = dict(raw)
        raw["weights"] = LossWeights(**raw.get("weights", {}))
        raw["limb_stage"] = LimbStageConfig.from_dict(raw.get("limb_stage", {}))
        return cls(**raw)


def mlp(inputs: int, outputs: int, hidden: int, layers: int) -> nn.Sequential:
    """`layers` hidden layers of `hidden` ReLU units, linear output."""
    sizes = [inputs] + [hidden] * layers
    mods: list[nn.Module] = []
    for a, b in zip(sizes[:-1], sizes[1:], strict=False):
        mods += [nn.Linear(a, b), nn.ReLU()]
    return nn.Sequential(*mods, nn.Linear(hidden, outputs))


def _tilt_matrix_torch(tilt: torch.Tensor) -> torch.Tensor:
    roll, pitch = tilt[:, 0], tilt[:, 1]
    cr, sr, cp, sp = torch.cos(roll), torch.sin(roll), torch.cos(pitch), torch.sin(pitch)
    zero, one = torch.zeros_like(roll), torch.ones_like(roll)
    rx = torch.stack(
        [torch.stack([one, zero, zero], -1), torch.stack([zero, cr, -sr], -1), torch.stack([zero, sr, cr], -1)], -2
    )
    ry = torch.stack(
        [torch.stack([cp, zero, sp], -1), torch.stack([zero, one, zero], -1), torch.stack([-sp, zero, cp], -1)], -2
    )
    return ry @ rx


class RetargetNet(nn.Module):
    """E_h, E_r, D_r and the FK head of the robot `spec`."""

    def __init__(self, config: NetConfig = NetConfig(), spec: RobotSpec = G1):
        super().__init__()
        self.config = config
        self.spec = spec
        c = config
        self.E_h = mlp(HUMAN_FEATURES, c.latent_dim, c.hidden, c.layers)
        self.E_r = mlp(ROBOT_FEATURES, c.latent_dim, c.hidden, c.layers)
        self.D_r = mlp(c.latent_dim, spec.num_joints + 2, c.hidden, c.layers)
        self.fk = RobotForwardKinematics(spec)
        lo = torch.tensor(spec.position_lower, dtype=torch.float32)
        hi = torch.tensor(spec.position_upper, dtype=torch.float32)
        self.register_buffer("joint_mid", (lo + hi) / 2)
        self.register_buffer("joint_half", (hi - lo) / 2)
        # Input standardisation (set from the training pairs by `set_normalisation`; saved with the weights).
        for name, size in (("human", HUMAN_FEATURES), ("robot", ROBOT_FEATURES)):
            self.register_buffer(f"{name}_mean", torch.zeros(size))
            self.register_buffer(f"{name}_std", torch.ones(size))
        self.stage = (
            LimbStage(config.limb_stage, self.fk, self.joint_mid, self.joint_half, spec)
            if config.limb_stage.limbs
            else None
        )

    def set_normalisation(self, bones: torch.Tensor, keypoints: torch.Tensor) -> None:
        """Standardise the encoders' inputs with the training set's per-feature mean and std."""
        for name, x in (("human", bones.reshape(len(bones), -1)), ("robot", keypoints.reshape(len(keypoints), -1))):
            getattr(self, f"{name}_mean").copy_(x.mean(0))
            getattr(self, f"{name}_std").copy_(x.std(0).clamp_min(1e-3))

    def _latent(self, z: torch.Tensor) -> torch.Tensor:
        return nn.functional.normalize(z, dim=-1) if self.config.normalise_latent else z

    def encode_human(self, bones: torch.Tensor) -> torch.Tensor:
        """Canonical unit bone directions (B, 20, 3) -> latent (B, latent_dim)."""
        return self._latent(self.E_h((bones.reshape(len(bones), -1) - self.human_mean) / self.human_std))

    def encode_robot(self, keypoints: torch.Tensor) -> torch.Tensor:
        """Canonical robot keypoints (B, 14, 3) -> latent (B, latent_dim)."""
        return self._latent(self.E_r((keypoints.reshape(len(keypoints), -1) - self.robot_mean) / self.robot_std))

    def _angles(self, z: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        raw = self.D_r(z)
        n = self.spec.num_joints
        joints = self.joint_mid + self.joint_half * torch.tanh(raw[:, :n])
        return joints, self.config.max_tilt_rad * torch.tanh(raw[:, n:]), raw

    def decode(self, z: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Latent -> (joint angles (B, J) within limits, pelvis tilt (B, 2), canonical keypoints (B, 14, 3))."""
        return self.decode_with_saturation(z)[:3]

    def decode_with_saturation(self, z: torch.Tensor) -> tuple[torch.Tensor, ...]:
        """`decode` and the mean squared excess of D_r's pre-tanh outputs beyond +-SATURATION_BOUND (training)."""
        joints, tilt, raw = self._angles(z)
        excess = torch.relu(raw.abs() - SATURATION_BOUND).square().mean()
        return joints, tilt, self.fk(joints, _tilt_matrix_torch(tilt)), excess

    def forward(self, bones: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """D_r(E_h(human)): the raw network (what training and the losses use)."""
        return self.decode(self.encode_human(bones))

    def infer(self, bones: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Inference: D_r(E_h(human)), then the limb stage if configured (joints stay within limits)."""
        if self.stage is None:
            return self(bones)
        joints, tilt, _ = self._angles(self.encode_human(bones))
        rotation = _tilt_matrix_torch(tilt)
        rots, poss = self.fk.frames(joints, rotation)
        joints, keypoints = self.stage(bones, joints, rotation, rots, poss, self.fk.keypoints_of(poss))
        return joints, tilt, keypoints


def save_checkpoint(path: str | os.PathLike, net: RetargetNet, extra: dict | None = None) -> None:
    """Weights + config + robot (+ training state) as a torch file that `torch.load(weights_only=True)` reads."""
    from vpa_drake.fileio import atomic_path

    payload = {"config": asdict(net.config), "robot": net.spec.name, "state_dict": net.state_dict(), **(extra or {})}
    with atomic_path(path) as tmp:
        torch.save(payload, tmp)


def load_net(path: str | os.PathLike | None = None, robot: RobotSpec | None = None) -> tuple[RetargetNet, dict]:
    """Load a checkpoint (default: the committed weights of `robot`, the G1 if None); returns the net (eval mode,
    built for the checkpoint's robot: its `robot` field, the G1 for checkpoints older than the field) and the raw
    payload. A checkpoint of another robot than a given `robot` is refused."""
    from vpa_drake.paths import models_dir

    path = Path(path) if path is not None else models_dir() / (robot or G1).retarget_weights
    if not path.is_file():
        raise InputError(
            f"{path}: no retargeting network checkpoint for the {(robot or G1).name} (train one with "
            "`vpa train-retargeter`, or retarget by IK)"
        )
    payload = load_torch(path, "retargeting network checkpoint")
    try:
        spec = get_robot(str(payload.get("robot", G1.name))) if isinstance(payload, dict) else G1
    except InputError as err:
        raise InputError(f"{path}: {err}") from None
    if robot is not None and spec is not robot:
        raise InputError(f"{path}: a retargeting network for the {spec.name}, not the {robot.name}")
    try:
        net = RetargetNet(NetConfig.from_dict(payload["config"]), spec)
        net.load_state_dict(payload["state_dict"])
    except (KeyError, RuntimeError, TypeError, ValueError, AttributeError) as err:
        raise InputError(f"{path}: not a retargeting network checkpoint ({' '.join(str(err).split())[:160]})") from None
    return net.eval(), payload


class NetRetargeter:
    """HumanMotion -> RobotMotion with the network (batched over all frames)."""

    def __init__(self, net: RetargetNet):
        self.net = net.eval()

    @torch.no_grad()
    def predict(self, bones: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Canonical bone directions (N, 20, 3) -> joints (N, J), tilt (N, 2), canonical keypoints (N, 14, 3)
        (the network and its limb stage)."""
        out = self.net.infer(torch.as_tensor(bones, dtype=torch.float32))
        return tuple(t.numpy().astype(np.float64) for t in out)

    def retarget(self, motion: HumanMotion, *, fps: float | None = G1.control_rate_hz) -> RobotMotion:
        """Retarget a motion: joints and pelvis tilt from the network (smoothed in time, `SMOOTHING_SIGMA_S`; the
        online `sim.retargeter_system` runs frame by frame and does not), root position (scaled, on the ground) and
        heading from the human, as in the IK retargeter's targets; a root below ground is lifted, and moved in xy
        so that the feet in stance (the human's, `contact.HUMAN_FOOT`) do not slide (`feet.pin_stance_feet`); the arms
        kept off the body (retarget/clearance.py)."""
        from vpa_drake.retarget.clearance import keep_arms_clear
        from vpa_drake.retarget.feet import pin_stance_feet, sole_heights
        from vpa_drake.retarget.targets import make_targets

        spec = self.net.spec
        if fps is not None:
            motion = motion.resample(fps)
        targets = make_targets(motion, spec=spec)
        bones, _ = canonical_human(motion.joints)
        joints, tilt, _ = self.predict(bones)
        joints, tilt = (smooth_in_time(x, SMOOTHING_SIGMA_S * motion.fps) for x in (joints, tilt))
        rot = yaw_rotation(human_heading(motion.joints.astype(np.float64))) @ tilt_matrix(tilt)
        qpos = np.zeros((motion.num_frames, len(spec.qpos_names)))
        qpos[:, QPOS_ROOT_POS] = targets.keypoints[:, 0]
        qpos[:, QPOS_ROOT_QUAT] = _matrix_to_quat(rot)
        qpos[:, spec.qpos_joints] = joints
        qpos[:, 2] += np.maximum(0.0, -sole_heights(qpos, spec).min(axis=(1, 2)))
        qpos = pin_stance_feet(qpos, targets.stance, spec)
        out = RobotMotion.from_qpos(qpos, motion.fps, source=f"net retarget of {motion.source}", robot=spec)
        return keep_arms_clear(out)


def with_limb_stage(net: RetargetNet, stage: LimbStageConfig = LIMB_STAGE) -> RetargetNet:
    """The same trained network (shared weights) run with `stage` after D_r(E_h(.)), in eval mode."""
    staged = RetargetNet(dataclasses.replace(net.config, limb_stage=stage), net.spec)
    staged.load_state_dict(net.state_dict())
    return staged.eval()


def load_retargeter(
    path: str | os.PathLike | None = None, *, limb_stage: bool = False, robot: RobotSpec | None = None
) -> NetRetargeter:
    """The network retargeter from a checkpoint (default: `robot`'s committed weights, the G1's
    models/retarget/retarget_net.pt if None), with `LIMB_STAGE` when `limb_stage`."""
    net = load_net(path, robot)[0]
    return NetRetargeter(with_limb_stage(net) if limb_stage else net)


def _matrix_to_quat(r: np.ndarray) -> np.ndarray:
    """Rotation matrices (T, 3, 3) -> unit quaternions wxyz (T, 4), w >= 0."""
    from scipy.spatial.transform import Rotation

    xyzw = Rotation.from_matrix(r).as_quat()
    wxyz = np.concatenate([xyzw[:, 3:], xyzw[:, :3]], axis=1)
    return wxyz * np.where(wxyz[:, :1] < 0, -1.0, 1.0)
