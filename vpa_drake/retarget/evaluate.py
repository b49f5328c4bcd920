"""Evaluation of the network against the IK ground truth on held-out clips: MPJPE per Table 3 group (per clip
too; the network as configured, and with the limb stage), the ablation, joint-limit violations, feet below
ground, and network vs IK throughput on the same frames."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import torch

from vpa_drake.evaluation import tracking_metrics
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.retarget.features import canonical_human, canonical_robot
from vpa_drake.retarget.feet import sole_heights, stance_drift_mm
from vpa_drake.retarget.motion import RobotMotion
from vpa_drake.retarget.network import NetRetargeter
from vpa_drake.robots import G1, RobotSpec


def mpjpe_groups(predicted: np.ndarray, truth: np.ndarray) -> dict[str, float]:
    """MPJPE (mm) per KEYPOINT_GROUPS column and overall (mean over the 14 keypoints), (N, 14, 3) inputs."""
    metrics = tracking_metrics(predicted, truth)
    return {**metrics["mpjpe_by_group_mm"], "overall": metrics["mpjpe_mm"]}


def joint_limit_violations(qpos: np.ndarray, tolerance: float = 1e-6, spec: RobotSpec = G1) -> int:
    """Joint values outside the robot's position limits (beyond `tolerance` rad), counted over frames and joints."""
    j = qpos[:, spec.qpos_joints]
    return int(((j < spec.position_lower - tolerance) | (j > spec.position_upper + tolerance)).sum())


@dataclass(frozen=True)
class ClipResult:
    """One held-out clip: network and IK motions of the same frames, and their timings."""

    net: RobotMotion
    ik: RobotMotion
    human: HumanMotion
    net_s: float
    ik_s: float


def evaluate_clip(net: NetRetargeter, ik, human: HumanMotion, fps: float) -> ClipResult:
    """Retarget one clip with both methods (human resampled once to `fps`, so the frames are the same)."""
    human = human.resample(fps)
    t0 = time.perf_counter()
    ik_motion, _ = ik.retarget(human)
    t1 = time.perf_counter()
    net_motion = net.retarget(human, fps=None)
    t2 = time.perf_counter()
    return ClipResult(net_motion, ik_motion, human, t2 - t1, t1 - t0)


def network_throughput(net: NetRetargeter, bones: np.ndarray, *, repeats: int = 20) -> float:
    """Frames/s of the batched network on `bones` (N, 20, 3): `infer` (D_r(E_h(.)) + FK, + its limb stage if
    configured); best of `repeats` (the best run is the one least disturbed by other work on the machine)."""
    x = torch.as_tensor(bones, dtype=torch.float32)
    best = np.inf
    with torch.no_grad():
        for _ in range(repeats):
            t0 = time.perf_counter()
            net.net.infer(x)
            best = min(best, time.perf_counter() - t0)
    return len(bones) / best


@torch.no_grad()
def raw_keypoints(net: NetRetargeter, bones: np.ndarray) -> np.ndarray:
    """Canonical keypoints of D_r(E_h(.)) alone (no limb stage), (N, 14, 3)."""
    return net.net(torch.as_tensor(bones, dtype=torch.float32))[2].numpy().astype(np.float64)


def per_clip(results: dict[str, ClipResult]) -> dict[str, dict]:
    """Per held-out clip: frames and the world / canonical MPJPE (mm) per group, to show which clips carry the error."""
    out = {}
    for name, r in sorted(results.items()):
        out[name] = {
            "frames": r.net.num_frames,
            "mpjpe_world_mm": mpjpe_groups(r.net.keypoints, r.ik.keypoints),
            "mpjpe_canonical_mm": mpjpe_groups(
                canonical_robot(r.net.qpos, r.net.keypoints)[0], canonical_robot(r.ik.qpos, r.ik.keypoints)[0]
            ),
            "stance_drift_mm_p95": {m: stance_drift_summary([getattr(r, m)])["p95"] for m in ("ik", "net")},
        }
    return out


def _mpjpe(motions: list[RobotMotion], truth_world: np.ndarray, truth_canonical: np.ndarray) -> dict[str, dict]:
    """World and canonical (pelvis-relative, heading removed) MPJPE per group of motions vs the IK's keypoints."""
    return {
        "world": mpjpe_groups(np.concatenate([m.keypoints for m in motions]), truth_world),
        "canonical": mpjpe_groups(
            np.concatenate([canonical_robot(m.qpos, m.keypoints)[0] for m in motions]), truth_canonical
        ),
    }


def stance_drift_summary(motions: list[RobotMotion]) -> dict:
    """How far stance feet drift in retargeted motions (`feet.stance_drift_mm`, the gate's stance rule): 95th
    percentile and maximum over every stance phase (mm); the issue's goal is <= 10 mm per stance."""
    drift = np.concatenate([stance_drift_mm(m.qpos, m.fps, m.robot) for m in motions] + [np.zeros(0)])
    return {
        "p95": float(np.percentile(drift, 95)) if drift.size else 0.0,
        "max": float(drift.max()) if drift.size else 0.0,
        "stances": int(drift.size),
    }


def summarise(results: dict[str, ClipResult], net: NetRetargeter, variants: dict[str, NetRetargeter]) -> dict:
    """The evaluation report (JSON-ready) over held-out clips: `net` as configured, the same weights with
    `LIMB_STAGE`, and the ablation `variants` (canonical, raw and with the stage)."""
    from vpa_drake.retarget.network import with_limb_stage

    staged = NetRetargeter(with_limb_stage(net.net))
    ik_world = np.concatenate([r.ik.keypoints for r in results.values()])
    canon_ik = np.concatenate([canonical_robot(r.ik.qpos, r.ik.keypoints)[0] for r in results.values()])
    own = _mpjpe([r.net for r in results.values()], ik_world, canon_ik)
    staged_motions = [staged.retarget(r.human, fps=None) for r in results.values()]
    with_stage = _mpjpe(staged_motions, ik_world, canon_ik)
    bones = np.concatenate([canonical_human(r.human.joints)[0] for r in results.values()])
    ablation, ablation_staged = {}, {}
    for name, variant in variants.items():
        ablation[name] = mpjpe_groups(raw_keypoints(variant, bones), canon_ik)["overall"]
        ablation_staged[name] = mpjpe_groups(NetRetargeter(with_limb_stage(variant.net)).predict(bones)[2], canon_ik)[
            "overall"
        ]
    report = {
        "clips": sorted(results),
        "frames": len(bones),
        "limb_stage": list(net.net.config.limb_stage.limbs),
        "mpjpe_world_mm": own["world"],
        "mpjpe_canonical_mm": own["canonical"],
        "mpjpe_world_limb_stage_mm": with_stage["world"],
        "mpjpe_canonical_limb_stage_mm": with_stage["canonical"],
        "per_clip": per_clip(results),
        "ablation_canonical_mpjpe_mm": ablation,
        "ablation_canonical_mpjpe_limb_stage_mm": ablation_staged,
        "joint_limit_violations": {
            "net": sum(joint_limit_violations(r.net.qpos, spec=r.net.robot) for r in results.values()),
            "ik": sum(joint_limit_violations(r.ik.qpos, spec=r.ik.robot) for r in results.values()),
        },
        "feet": {},
        "throughput_fps": {
            "net_batched_forward": network_throughput(net, bones),
            "net_batched_forward_limb_stage": network_throughput(staged, bones),
            "net_end_to_end": len(bones) / sum(r.net_s for r in results.values()),
            "ik": len(bones) / sum(r.ik_s for r in results.values()),
        },
    }
    for method in ("net", "ik"):
        heights = np.concatenate(
            [sole_heights(getattr(r, method).qpos, getattr(r, method).robot).min(axis=(1, 2)) for r in results.values()]
        )
        report["feet"][method] = {
            "lowest_mm": float(heights.min() * 1e3),
            "frames_below_1cm": int((heights < -0.01).sum()),
        }
    motions = {
        "ik": [r.ik for r in results.values()],
        "net": [r.net for r in results.values()],
        "net_limb_stage": staged_motions,
    }
    report["stance_drift_mm"] = {method: stance_drift_summary(ms) for method, ms in motions.items()}
    tp = report["throughput_fps"]
    tp["net_over_ik"] = tp["net_batched_forward"] / tp["ik"]
    tp["net_limb_stage_over_ik"] = tp["net_batched_forward_limb_stage"] / tp["ik"]
    return report
