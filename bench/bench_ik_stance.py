"""How far the G1's stance feet drift in the IK's references of the shared mocap (and three of the eight actions),
for stance heading weights side by side: per clip the drift of each stance's contact point (`feet.stance_drift_mm`,
95th percentile and max) and the keypoints' mean distance from the IK targets (what holding the feet costs).

    nice -n 10 python bench/bench_ik_stance.py [--weights 1,20,100] [--output out/bench_ik_stance.json]
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np
from rich.console import Console
from rich.table import Table

from vpa_drake.fileio import write_json_atomic
from vpa_drake.kinematics import keypoints_from_qpos
from vpa_drake.retarget.clips import load_clips
from vpa_drake.retarget.dataset import clip_loaders
from vpa_drake.retarget.feet import stance_drift_mm
from vpa_drake.retarget.ik import IKConfig, IKRetargeter
from vpa_drake.retarget.targets import make_targets

ACTIONS = ("eight/flagger_signaling", "eight/wheelbarrow_pushing", "eight/over_shoulder_carry")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", default="1,20,100", help="stance heading weights, comma-separated")
    parser.add_argument("--output", default="out/bench_ik_stance.json")
    args = parser.parse_args()
    weights = [float(w) for w in args.weights.split(",")]
    loaders = clip_loaders(mocap=None, suite="eight", trial_subjects=0, seed=0)
    names = [n for n in loaders if n.startswith("mocap/") and not n.endswith("_reference")] + list(ACTIONS)
    humans, skipped = load_clips({n: loaders[n] for n in names})
    results: dict[str, dict[str, dict]] = {}
    for w in weights:
        ik = IKRetargeter(dataclasses.replace(IKConfig(), stance_heading_weight=w))
        for name, human in humans.items():
            motion, _ = ik.retarget(human)
            drift = stance_drift_mm(motion.qpos, motion.fps)
            target = make_targets(human.resample(motion.fps)).keypoints
            error = np.linalg.norm(keypoints_from_qpos(motion.qpos) - target, axis=-1).mean() * 1000
            results.setdefault(name, {})[str(w)] = {
                "drift_mm_p95": float(np.percentile(drift, 95)) if len(drift) else 0.0,
                "drift_mm_max": float(drift.max()) if len(drift) else 0.0,
                "keypoints_vs_targets_mm": float(error),
            }
    table = Table("clip", *(f"w={w:g}: drift p95 / max, keypoints mm" for w in weights))
    for name, row in results.items():
        cells = [row[str(w)] for w in weights]
        text = [f"{c['drift_mm_p95']:.1f} / {c['drift_mm_max']:.1f}, {c['keypoints_vs_targets_mm']:.1f}" for c in cells]
        table.add_row(name, *text)
    Console().print(table)
    for w in weights:
        over = sum(row[str(w)]["drift_mm_p95"] > 10.0 for row in results.values())
        Console().print(f"w={w:g}: {over} of {len(results)} clips drift more than 10 mm at the 95th percentile")
    write_json_atomic(args.output, {"weights": weights, "clips": results, "skipped": skipped})


if __name__ == "__main__":
    main()
