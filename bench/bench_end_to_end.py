"""End to end: a 10 s 720p video -> verified Drake report (`vpa run`), wall time per stage.

    python bench/bench_end_to_end.py [--policy P]

Builds the clip from ../shared/data/video/walk_side_whitebg.mp4 (resized to 1280x720, played forward,
backward and forward again to reach 10 s) and runs the pipeline on it. Target: < 120 s on 2 cores.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import cv2

SOURCE = Path(__file__).resolve().parents[1].parent / "shared/data/video/walk_side_whitebg.mp4"


def make_clip(path: Path, seconds: float = 10.0, size: tuple[int, int] = (1280, 720)) -> float:
    """Write a `seconds`-long clip at `size` from the shared video; return its fps."""
    capture = cv2.VideoCapture(str(SOURCE))
    fps = capture.get(cv2.CAP_PROP_FPS)
    frames = []
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        frames.append(cv2.resize(frame, size))
    sequence = (frames + frames[::-1] + frames)[: int(round(seconds * fps))]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, size)
    for frame in sequence:
        writer.write(frame)
    writer.release()
    return fps


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--policy", default=None)
    args = parser.parse_args()
    if not SOURCE.is_file():
        raise SystemExit(f"needs {SOURCE}")
    from vpa_drake.pipeline import run_pipeline

    with tempfile.TemporaryDirectory() as tmp:
        clip = Path(tmp) / "walk_720p_10s.mp4"
        make_clip(clip)
        start = time.perf_counter()
        report = run_pipeline(clip, Path(tmp) / "out", policy=args.policy)
        wall = time.perf_counter() - start
    print(f"10 s 720p video -> verified report: {wall:.1f} s wall (target < 120 s)")
    for name, entry in report["actions"].items():  # one entry per stretch that shows the person
        at = f" ({entry['failure']} at {entry['at_s']:.2f} s)" if entry["verdict"] != "pass" else ""
        print(
            f"  {name}: {entry['verdict']}{at}, {entry['drake']['duration_s']:.2f} s simulated, "
            f"Drake {entry['drake']['realtime_factor']:.1f}x real time"
        )


if __name__ == "__main__":
    main()
