"""The prepared GPU run's Python entry (tools/gpu_run.sh calls it): resume the teacher, train for a fixed wall time,
write the checkpoint, policy, progress and a throughput figure to an output folder.

    python tools/gpu_train.py --out OUT [--budget-s 540] [--backend warp|mujoco] [--envs 4096]

The recipe is the committed teacher's (systems/training/teacher.yaml: clips, rewards, randomisation), with what a
GPU run changes: `--envs` envs on `--backend` (MuJoCo Warp on the GPU, or C MuJoCo on the machine's cores), the
policy and its update on the GPU, and no motion library (out/library does not travel to a device machine; the
committed clips do). It resumes the committed teacher (or runs/teacher/latest.pt when carried): weights,
normalisers and optimizer continue; the env starts afresh (another num_envs).

The budget covers this whole process (imports, env build, kernel compilation, training); training stops
`--reserve-s` before it, which leaves the final checkpoint, ONNX export and copies their time.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import shutil
import statistics
import time
from pathlib import Path

START = time.monotonic()

import torch  # noqa: E402

from vpa_drake.fileio import write_json_atomic  # noqa: E402
from vpa_drake.paths import models_dir  # noqa: E402
from vpa_drake.rl.config import load_config  # noqa: E402
from vpa_drake.rl.train import load_checkpoint, train  # noqa: E402

STARTS = (Path("runs/teacher/latest.pt"), models_dir() / "policy" / "checkpoints" / "teacher_latest.pt")
MAX_FILE_BYTES = 15 * 2**20  # what comes back from the device machine: 16 MiB a file


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="output folder ($OUT on the device machine)")
    parser.add_argument("--config", default="systems/training/teacher.yaml")
    parser.add_argument("--budget-s", type=float, default=540.0, help="wall time of this whole process (s)")
    parser.add_argument("--reserve-s", type=float, default=60.0, help="kept for the final save and copies (s)")
    parser.add_argument("--backend", choices=("warp", "mujoco"), default="warp")
    parser.add_argument("--envs", type=int, default=4096)
    parser.add_argument("--run-dir", default="runs/teacher_gpu", help="the run's own folder (checkpoints, logs)")
    parser.add_argument("--device", default="cuda", help="where the policy learns (cpu: a dry run of this script)")
    parser.add_argument("--threads", type=int, default=os.cpu_count(), help="CPU threads (C MuJoCo and torch)")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    cfg = load_config(args.config)
    env = dataclasses.replace(
        cfg.env,
        num_envs=args.envs,
        backend=args.backend,
        library="",
        nthread=args.threads,
        device=args.device if args.backend == "warp" else "cpu",
    )
    cfg = dataclasses.replace(
        cfg, env=env, device=args.device, torch_threads=args.threads, run_dir=args.run_dir, checkpoint_every_s=120.0
    )
    torch.set_num_threads(cfg.torch_threads)
    start = next(p for p in STARTS if p.is_file())
    run_dir = Path(cfg.run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    shutil.copy(start, run_dir / "latest.pt")
    resumed = load_checkpoint(run_dir / "latest.pt")
    first, first_samples = resumed["iteration"], resumed["samples"]
    cfg.max_iterations = first + 10**7  # the wall time ends the run
    facts = {
        "start_checkpoint": str(start),
        "start_iteration": first,
        "backend": args.backend,
        "num_envs": args.envs,
        "torch": torch.__version__,
        "gpu": torch.cuda.get_device_name(0) if torch.cuda.is_available() else None,
    }
    print(json.dumps(facts), flush=True)

    time_limit = args.budget_s - args.reserve_s - (time.monotonic() - START)
    progress = train(cfg, "teacher", resume=True, show_progress=False, stop_after_s=time_limit)

    records = [json.loads(ln) for ln in (run_dir / "progress.jsonl").read_text().splitlines()]
    records = [r for r in records if r["iteration"] > first]
    steady = records[1:] or records  # the first iteration pays for kernel compilation and warm-up
    throughput = {
        **facts,
        "iterations": len(records),
        "end_iteration": progress["iteration"],
        "samples": progress["samples"] - first_samples,
        "samples_per_s_median": statistics.median(r["samples_per_s"] for r in steady) if steady else None,
        "collect_s_median": statistics.median(r["collect_s"] for r in steady) if steady else None,
        "update_s_median": statistics.median(r["update_s"] for r in steady) if steady else None,
        "first_iteration_s": records[0]["collect_s"] + records[0]["update_s"] if records else None,
        "process_wall_s": time.monotonic() - START,
    }
    write_json_atomic(out / "throughput.json", throughput)
    (out / "progress.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    for name in ("teacher_policy.onnx", "teacher_policy.json"):
        shutil.copy(run_dir / name, out / name)
    ckpt = torch.load(run_dir / "latest.pt", weights_only=True, map_location="cpu")
    if (run_dir / "latest.pt").stat().st_size > MAX_FILE_BYTES:
        ckpt = {k: v for k, v in ckpt.items() if k not in ("env", "rank_states")}  # weights, optimizer, progress
    torch.save(ckpt, out / "teacher_gpu_latest.pt")
    print(json.dumps(throughput), flush=True)


if __name__ == "__main__":
    main()
