"""IK retargeting of the eight construction actions and the shared OMOMO box carry to each robot (the G1, the H1):
failed frames, joint-limit violations, the lowest sole point in stance, joint speed against its limit, and how
far the robot's 14 keypoints are from the IK targets (the human's, scaled to the robot).

    nice -n 19 python bench/bench_retarget_robots.py [--robots g1,h1] [--output out/bench_retarget_robots.json]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from vpa_drake.actions import suite
from vpa_drake.fileio import write_json_atomic
from vpa_drake.pose.readers import read_motion
from vpa_drake.retarget.evaluate import joint_limit_violations
from vpa_drake.retarget.feet import reference_stance, sole_heights
from vpa_drake.retarget.ik import IKConfig, IKRetargeter
from vpa_drake.retarget.targets import make_targets
from vpa_drake.robots import get_robot

OMOMO = Path(__file__).resolve().parents[1] / "../shared/data/mocap/omomo/sub3_largebox_003.npz"


def clip_figures(retargeter: IKRetargeter, human) -> dict:
    """One clip's figures for one robot."""
    spec = retargeter.spec
    motion, report = retargeter.retarget(human)
    targets = make_targets(human.resample(motion.fps), spec=spec).keypoints
    error = np.linalg.norm(motion.keypoints - targets[: motion.num_frames], axis=-1)
    stance = reference_stance(motion.qpos, motion.fps, spec)
    lowest = sole_heights(motion.qpos, spec).min(axis=2)  # (T, 2) per foot
    speed = np.abs(motion.qvel[:, spec.qvel_joints]) / np.array([spec.velocity_limit[n] for n in spec.joint_names])
    return {
        "frames": motion.num_frames,
        "failed_frames": len(report.failed_frames),
        "joint_limit_violations": joint_limit_violations(motion.qpos, spec=spec),
        "stance_lowest_sole_mm_min": float(lowest[stance].min() * 1e3),
        "stance_lowest_sole_mm_max": float(lowest[stance].max() * 1e3),
        "joint_speed_over_limit_max": float(speed.max()),
        "frames_over_speed_limit": [int(t) for t in np.flatnonzero((speed > 1.0).any(axis=1))],
        "joint_speed_over_limit_max_after_frame_0": float(speed[1:].max()),
        "keypoint_error_mm_mean": float(error.mean() * 1e3),
        "keypoint_error_mm_p95": float(np.percentile(error, 95) * 1e3),
        "solve_ms_per_frame": report.solve_ms_per_frame,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--robots", default="g1,h1")
    parser.add_argument("--output", type=Path, default=Path("out/bench_retarget_robots.json"))
    args = parser.parse_args()
    humans = dict(suite("eight", seed=0, real=False))
    if OMOMO.is_file():
        humans["omomo_largebox"] = read_motion(OMOMO)
    results = {}
    for name in args.robots.split(","):
        spec = get_robot(name)
        retargeter = IKRetargeter(IKConfig(fps=50.0), spec)
        results[spec.name] = {clip: clip_figures(retargeter, human) for clip, human in humans.items()}
    write_json_atomic(args.output, results)
    table = Table(
        "robot",
        "clip",
        "frames",
        "failed",
        "limit viol.",
        "stance sole mm (min..max)",
        "speed/limit (frames over)",
        "keypoints vs targets mm (mean / p95)",
    )
    for robot, clips in results.items():
        for clip, r in clips.items():
            table.add_row(
                robot,
                clip,
                str(r["frames"]),
                str(r["failed_frames"]),
                str(r["joint_limit_violations"]),
                f"{r['stance_lowest_sole_mm_min']:.2f}..{r['stance_lowest_sole_mm_max']:.2f}",
                f"{r['joint_speed_over_limit_max']:.2f} ({r['frames_over_speed_limit']})",
                f"{r['keypoint_error_mm_mean']:.1f} / {r['keypoint_error_mm_p95']:.1f}",
            )
    Console().print(table)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
