"""MuJoCo Warp (CPU device) against C MuJoCo along a tracking run of the committed teacher (BENCHMARKS.md).

    python bench/bench_warp_parity.py [--envs 3] [--steps 200]

Prints the per-step and open-loop figures of vpa_drake.rl.backend_parity.compare_backends as JSON, and the
wall time of one control step of each backend.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numpy as np

from vpa_drake.paths import models_dir
from vpa_drake.rl.backend import make_backend
from vpa_drake.rl.backend_parity import compare_backends
from vpa_drake.rl.clips import load_clips
from vpa_drake.rl.config import EnvConfig
from vpa_drake.rl.export import load_policy

CLIPS = ["models/motions/eight/pipe_carry.npz", "models/motions/eight/wheelbarrow_pushing.npz"]


def step_time(cfg: EnvConfig, steps: int = 20) -> float:
    """Seconds per control step of cfg's backend, standing envs at their default targets."""
    backend = make_backend(cfg)
    try:
        from vpa_drake import robot

        qpos = np.tile(
            np.r_[0.0, 0.0, 0.80, 1.0, 0.0, 0.0, 0.0, robot.as_vector(robot.DEFAULT_POSE)], (cfg.num_envs, 1)
        )
        backend.set_state(np.arange(cfg.num_envs), qpos, np.zeros((cfg.num_envs, 29)))
        backend.step(qpos[:, 7:])
        start = time.perf_counter()
        for _ in range(steps):
            backend.step(qpos[:, 7:])
        return (time.perf_counter() - start) / steps
    finally:
        backend.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=3)
    parser.add_argument("--steps", type=int, default=200)
    args = parser.parse_args()
    cfg = EnvConfig(num_envs=args.envs, nthread=1)
    warp = dataclasses.replace(cfg, backend="warp", device="cpu")
    figures = compare_backends(
        cfg,
        warp,
        load_clips(CLIPS),
        load_policy(models_dir() / "policy" / "teacher.onnx"),
        steps=args.steps,
        checkpoints=(25, 50, 100, 150),
    )
    figures["control_step_s"] = {"mujoco": step_time(cfg), "warp_cpu": step_time(warp)}
    print(json.dumps(figures, indent=1))


if __name__ == "__main__":
    main()
