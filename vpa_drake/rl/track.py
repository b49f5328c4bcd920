"""`vpa track`: run a policy on one clip in MuJoCo from its first frame and write metrics.json.

The env is the training env with one instance, no domain randomisation and no automatic reset; each control
step is recorded from the exact post-step state (MjData) by the shared MuJoCo recorder, and scored by the
shared evaluation (global and root-relative MPJPE, per-group MPJPE, success, fall time).
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import mujoco
import torch

from vpa_drake import robot
from vpa_drake.evaluation import evaluate_run
from vpa_drake.falls import AFTER_FALL_S
from vpa_drake.fileio import write_json_atomic
from vpa_drake.rl.clips import load_clip
from vpa_drake.rl.config import EnvConfig, Randomization
from vpa_drake.rl.env import TrackingEnv
from vpa_drake.rl.export import Policy, load_policy
from vpa_drake.rl.mujoco_monitor import MujocoRecorder
from vpa_drake.run_checks import apply_run_failure, run_failure
from vpa_drake.validation import unique_names


def rollout_policy(
    policy: Policy, motion, env_cfg: EnvConfig | None = None, *, through_terminations: bool = False
) -> tuple[dict, dict]:
    """Track `motion` from t = 0 until it ends or a failure terminates it; (evaluation, extras).

    extras: terminated, terminated_at_s, termination (failure names), log (the RunLog). With
    `through_terminations` the run ignores the training env's terminations and, like the Drake verification,
    goes on until the clip ends or AFTER_FALL_S after a fall (the shared evaluation then judges it).
    """
    cfg = dataclasses.replace(
        env_cfg or EnvConfig(),
        num_envs=1,
        nthread=1,
        randomization=Randomization(enabled=False),
        episode_length_s=motion.duration_s + 1.0,
        action_scale=policy.action_scale,
    )
    env = TrackingEnv(cfg, [motion], seed=0)
    env.auto_reset = False
    env.place(torch.tensor([0]), torch.tensor([0]), torch.tensor([0.0]))
    env._obs = env._observe(torch.tensor([0]))
    backend = env.backend
    data = mujoco.MjData(backend.models[0])
    recorder = MujocoRecorder(backend.models[0])
    failure = None

    def record() -> None:
        mujoco.mj_setState(backend.models[0], data, backend.full[0], backend.spec)
        data.ctrl[:] = backend.ctrl[0]  # FULLPHYSICS has no ctrl: without it the contact forces are wrong
        mujoco.mj_forward(backend.models[0], data)
        reference = env.reference()
        recorder.record(
            data,
            reference.keypoints[0].numpy(),
            reference.joint_pos[0].numpy(),
            foot_force_mean=backend.foot_force_mean[0],
            reference_stance=reference.stance[0].numpy(),
            reference_root_quat=reference.root_quat[0].numpy(),
        )

    record()
    start = time.perf_counter()
    try:
        while True:
            obs = env.get_observations()
            action = policy(torch.cat([obs[g] for g in policy.input_groups], dim=-1))
            _, _, done, extras = env.step(action)
            record()
            if through_terminations:
                if bool(extras["time_outs"][0]) or _fallen_for(recorder, AFTER_FALL_S):
                    break
                continue
            if bool(done[0]):
                if not bool(extras["time_outs"][0]):
                    failure = [
                        k.removeprefix("/termination/")
                        for k, v in extras["log"].items()
                        if k.startswith("/termination/") and v > 0
                    ]
                break
    finally:
        env.close()
    wall = time.perf_counter() - start
    log = recorder.run_log(wall)
    ended = float(log.times[-1]) if failure is not None else None
    warnings = sum(int(d.warning[i].number) for d in backend.datas for i in range(len(d.warning)))
    check = run_failure(
        simulated_s=float(log.times[-1]),
        clip_s=(motion.num_frames - 1) / motion.fps,
        tolerance_s=robot.CONTROL_PERIOD_S / 2,
        times=log.times,
        warnings=warnings,
        state=(log.keypoints, log.joint_pos, log.pelvis_quat_wxyz),
    )
    return apply_run_failure(evaluate_run(log), check), {
        "terminated": failure is not None,
        "terminated_at_s": ended,
        "termination": failure,
        "log": log,
    }


def _fallen_for(recorder: MujocoRecorder, seconds: float) -> bool:
    """The recorded robot has counted as fallen (`falls.fallen`) for `seconds`."""
    samples = recorder.samples_since_fall()
    return samples is not None and samples * robot.CONTROL_PERIOD_S >= seconds


def track(policy_path: str | Path, motion_path: str | Path, output_dir: str | Path) -> dict:
    """Evaluate a policy file on a clip in MuJoCo; write OUTPUT/metrics.json (and run_log.npz); return it.

    success: the whole clip ran without a termination (fall, tilt, height or keypoint failure);
    fell_at_s: when the run fell or was terminated, else null.
    """
    policy = load_policy(policy_path)
    motion = load_clip(motion_path)
    metrics, extra = rollout_policy(policy, motion)
    log = extra.pop("log")
    metrics.update(
        simulator="mujoco",
        policy=str(policy_path),
        policy_kind=policy.meta["kind"],
        motion=str(motion_path),
        clip_duration_s=motion.duration_s,
        success=bool(metrics["success"] and not extra["terminated"]),
        fell_at_s=metrics["fell_at_s"] if metrics["fell_at_s"] is not None else extra["terminated_at_s"],
        **extra,
    )
    log.save(Path(output_dir) / "run_log.npz")
    write_json_atomic(Path(output_dir) / "metrics.json", metrics)
    return metrics


def track_many(policy_path: str | Path, motion_paths: list[str], output_dir: str | Path) -> dict:
    """`track` each clip into OUTPUT/<clip name>/ (names sanitised and made distinct); write OUTPUT/summary.json
    (means, completions)."""
    output_dir = Path(output_dir)
    runs = {
        name: track(policy_path, m, output_dir / name)
        for name, m in zip(unique_names(motion_paths), motion_paths, strict=False)
    }
    summary = {
        "policy": str(policy_path),
        "clips": len(runs),
        "completed": sum(r["success"] for r in runs.values()),
        "mean_mpjpe_mm": sum(r["mpjpe_mm"] for r in runs.values()) / len(runs),
        "mean_mpjpe_root_relative_mm": sum(r["mpjpe_root_relative_mm"] for r in runs.values()) / len(runs),
        "per_clip": {
            k: {f: r[f] for f in ("mpjpe_mm", "mpjpe_root_relative_mm", "success", "fell_at_s")}
            for k, r in runs.items()
        },
    }
    write_json_atomic(output_dir / "summary.json", summary)
    return summary
