"""Benchmark: frames/s of video -> HumanMotion (decode, BlazePose, lifting, placement) at 720p and 1080p.

Usage: OMP_NUM_THREADS=2 python bench/bench_pose_video.py [--video PATH] [--frames N] [--method lifted]
The shared 1768x994 video is resized to each resolution first (mp4v, in a temporary folder), so decoding
the benchmark input costs what a real 720p / 1080p file costs.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

RESOLUTIONS = {"720p": (1280, 720), "1080p": (1920, 1080)}
DEFAULT_VIDEO = Path(__file__).resolve().parents[1] / "../shared/data/video/sports2d_walk_jump.mp4"


def resize_video(source: Path, target: Path, size: tuple[int, int], frames: int) -> int:
    """Write the first `frames` frames of `source` resized to `size`; return how many were written."""
    import cv2

    capture = cv2.VideoCapture(str(source))
    writer = cv2.VideoWriter(str(target), cv2.VideoWriter_fourcc(*"mp4v"), capture.get(cv2.CAP_PROP_FPS), size)
    count = 0
    while count < frames:
        ok, frame = capture.read()
        if not ok:
            break
        writer.write(cv2.resize(frame, size, interpolation=cv2.INTER_AREA))
        count += 1
    capture.release()
    writer.release()
    return count


def main() -> None:
    from vpa_drake.pose.methods import METHODS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--video", type=Path, default=DEFAULT_VIDEO)
    parser.add_argument("--frames", type=int, default=230)
    parser.add_argument("--method", default="blend", choices=METHODS)
    args = parser.parse_args()

    import torch

    from vpa_drake.pose.video import read_video

    torch.set_num_threads(int(os.environ.get("OMP_NUM_THREADS", "2")))
    print(
        "| resolution | frames | seconds | frames/s | method |  "
        f"(cores: {os.cpu_count()}, torch threads: {torch.get_num_threads()})"
    )
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, size in RESOLUTIONS.items():
            video = Path(tmp) / f"{name}.mp4"
            count = resize_video(args.video, video, size, args.frames)
            start = time.perf_counter()
            motion = read_video(video, method=args.method, progress=False)
            seconds = time.perf_counter() - start
            assert motion.num_frames == count
            print(f"| {name} ({size[0]}x{size[1]}) | {count} | {seconds:.2f} | {count / seconds:.1f} | {args.method} |")


if __name__ == "__main__":
    main()
