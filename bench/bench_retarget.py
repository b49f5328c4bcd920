"""Retargeting bench on the shared BVH walks: IK frame rate (Newton SQP, and SNOPT as the reference, same
run), their keypoint agreement, lowest foot, stance slide at 120 fps, and the network's batched throughput on
the same frames.

    nice -n 10 python bench/bench_retarget.py [--seconds 2] [--output out/bench_retarget.json]

The peer figures (GMR on the same clips: 87-104 frames/s, lowest foot -10...-32 mm, stance slide 1.2-4.6 mm
per frame at 120 fps) are quoted from the project's retargeting issue, not measured here.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import torch
from rich.console import Console
from rich.table import Table

from vpa_drake.fileio import write_json_atomic
from vpa_drake.pose.motion import HumanMotion
from vpa_drake.pose.readers import read_motion
from vpa_drake.retarget.evaluate import network_throughput
from vpa_drake.retarget.features import canonical_human
from vpa_drake.retarget.ik import IKConfig, IKRetargeter
from vpa_drake.retarget.network import NetRetargeter, load_net

WALKS = (
    "131_01",
    "131_02",
    "neutral_01_000",
    "angry_13_000",
    "depressed_13_000",
    "old_13_000",
    "strutting_01_000",
    "walk_meredith",
)
SHARED_BVH = Path(__file__).resolve().parents[1] / "../shared/data/mocap/bvh"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=2.0, help="first seconds of each walk")
    parser.add_argument("--bvh", type=Path, default=SHARED_BVH)
    parser.add_argument("--output", type=Path, default=Path("out/bench_retarget.json"))
    args = parser.parse_args()
    torch.set_num_threads(1)
    native = IKRetargeter(IKConfig(fps=None))  # solve at the clip's own 120 fps
    snopt = IKRetargeter(IKConfig(fps=None, solver="snopt"))  # the reference solver, same frames
    fast = IKRetargeter(IKConfig())  # the fast path: resampled to 50 fps
    net = NetRetargeter(load_net()[0])
    rows, bones = {}, []
    for name in WALKS:
        full = read_motion(args.bvh / f"{name}.bvh")
        n = min(full.num_frames, int(args.seconds * full.fps))
        human = HumanMotion(full.joints[:n], full.fps, full.confidence[:n], full.source)
        t0 = time.perf_counter()
        motion, report = native.retarget(human)
        t1 = time.perf_counter()
        fast_motion, _ = fast.retarget(human)
        t2 = time.perf_counter()
        reference, snopt_report = snopt.retarget(human)
        t3 = time.perf_counter()
        bones.append(canonical_human(human.joints)[0])
        gap = np.linalg.norm(motion.keypoints - reference.keypoints, axis=-1) * 1e3
        rows[name] = {
            "frames_120fps": report.frames,
            "ik_fps_120": report.frames / (t1 - t0),
            "snopt_fps_120": report.frames / (t3 - t2),
            "keypoints_vs_snopt_mm_mean": float(gap.mean()),
            "keypoints_vs_snopt_mm_max": float(gap.max()),
            "snopt_failed": len(snopt_report.failed_frames),
            "ik_fps_fast_path_50": fast_motion.num_frames / (t2 - t1),
            "ik_source_fps_fast_path": report.frames / (t2 - t1),  # 120 fps input frames per second, 50 fps path
            "failed": len(report.failed_frames),
            "lowest_foot_mm": report.feet.lowest_m * 1e3,
            "stance_slide_mm_per_frame_mean": report.feet.slide_mm_per_frame_mean,
            "stance_slide_mm_per_frame_max": report.feet.slide_mm_per_frame_max,
        }
    all_bones = np.concatenate(bones)
    net_fps = network_throughput(net, all_bones)
    ik_frames = sum(r["frames_120fps"] for r in rows.values())
    ik_fps = ik_frames / sum(r["frames_120fps"] / r["ik_fps_120"] for r in rows.values())
    snopt_fps = ik_frames / sum(r["frames_120fps"] / r["snopt_fps_120"] for r in rows.values())
    fast_fps = ik_frames / sum(r["frames_120fps"] / r["ik_source_fps_fast_path"] for r in rows.values())
    gap_mean = sum(r["keypoints_vs_snopt_mm_mean"] * r["frames_120fps"] for r in rows.values()) / ik_frames
    gap_max = max(r["keypoints_vs_snopt_mm_max"] for r in rows.values())
    result = {
        "clips": rows,
        "ik_fps_120": ik_fps,
        "snopt_fps_120": snopt_fps,
        "ik_over_snopt": ik_fps / snopt_fps,
        "keypoints_vs_snopt_mm_mean": gap_mean,
        "keypoints_vs_snopt_mm_max": gap_max,
        "ik_source_fps_fast_path": fast_fps,
        "net_batched_fps": net_fps,
        "net_over_ik": net_fps / ik_fps,
        "frames": int(ik_frames),
        "load_average": os.getloadavg(),
    }
    write_json_atomic(args.output, result)

    table = Table(
        "walk (120 fps)",
        "frames",
        "IK fps",
        "SNOPT fps",
        "vs SNOPT mm mean/max",
        "50 fps path: out fps",
        "120 fps in/s",
        "failed",
        "lowest foot mm",
        "slide mm/frame mean",
        "max",
    )
    for name, r in rows.items():
        table.add_row(
            name,
            str(r["frames_120fps"]),
            f"{r['ik_fps_120']:.1f}",
            f"{r['snopt_fps_120']:.1f}",
            f"{r['keypoints_vs_snopt_mm_mean']:.3f} / {r['keypoints_vs_snopt_mm_max']:.2f}",
            f"{r['ik_fps_fast_path_50']:.1f}",
            f"{r['ik_source_fps_fast_path']:.1f}",
            str(r["failed"]),
            f"{r['lowest_foot_mm']:.1f}",
            f"{r['stance_slide_mm_per_frame_mean']:.2f}",
            f"{r['stance_slide_mm_per_frame_max']:.2f}",
        )
    console = Console()
    console.print(table)
    console.print(
        f"IK at 120 fps: {ik_fps:.1f} frames/s (SNOPT {snopt_fps:.1f}, {ik_fps / snopt_fps:.1f}x; keypoints "
        f"{gap_mean:.3f} mm mean, {gap_max:.2f} mm max from SNOPT's); 50 fps path: {fast_fps:.1f} "
        f"input frames/s; load average {result['load_average'][0]:.1f}"
    )
    console.print(
        f"network batched: {net_fps:,.0f} frames/s vs IK {ik_fps:.1f} frames/s "
        f"({net_fps / ik_fps:,.0f}x), {ik_frames} frames; wrote {args.output}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
