"""Where a Drake verification run's time goes (issue #30): one of the eight actions, the committed student, the
Meshcat recording on, as `vpa verify` runs it.

A first run warms the imports and caches; then the run is timed without a profiler (real-time factor = simulated
seconds / wall seconds of the whole run: diagram, simulation, evaluation, recording), and once more under cProfile,
whose total is split into the simulator's own time (`AdvanceTo`'s C++ work: the plant, SAP, geometry, the Meshcat
recorder) and the Python it calls back (the policy's update, the contact monitor, the fall monitor), plus the run's
setup and evaluation. cProfile slows Python, so its shares are upper bounds for the Python parts. Usage:

    python bench/bench_drake_verify.py [--action pipe_carry] [--policy models/policy/student.onnx]
"""

from __future__ import annotations

import argparse
import cProfile
import json
import pstats
import tempfile
import time
from pathlib import Path

from vpa_drake.paths import models_dir
from vpa_drake.sim.scenario import load_scenario
from vpa_drake.sim.verify import run_drake, suite_motions

# Python called back during AdvanceTo, by (file suffix, function name).
CALLBACKS = {
    "policy update (observation, ONNX, state)": ("sim/policy_system.py", "_update"),
    "contact monitor (foot forces, contact points)": ("sim/monitors.py", "_calc_foot_force"),
    "fall monitor": ("sim/tracking.py", "stop_after_fall"),
}


def cumulative(stats: pstats.Stats, suffix: str, name: str) -> float:
    """Cumulative seconds of the function `name` defined in a file ending with `suffix`."""
    return sum(v[3] for (file, _, func), v in stats.stats.items() if func == name and file.endswith(suffix))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--action", default="pipe_carry")
    parser.add_argument("--policy", default=str(models_dir() / "policy" / "student.onnx"))
    args = parser.parse_args()
    motion = suite_motions("eight")[args.action]
    with tempfile.TemporaryDirectory() as tmp:
        html = Path(tmp) / "run.html"
        run_drake(args.policy, motion, load_scenario(), html)  # warm-up: imports, caches
        t = time.perf_counter()
        run_drake(args.policy, motion, load_scenario(), html)
        wall = time.perf_counter() - t
        profiler = cProfile.Profile()
        profiler.enable()
        run_drake(args.policy, motion, load_scenario(), html)
        profiler.disable()
    stats = pstats.Stats(profiler)
    total = stats.total_tt
    advance = sum(v[3] for (_, _, func), v in stats.stats.items() if "AdvanceTo" in func)
    parts = {label: cumulative(stats, *where) for label, where in CALLBACKS.items()}
    callbacks = sum(parts.values())
    shares = {
        "simulator's own (C++) time": advance - callbacks,
        **parts,
        "setup, evaluation, recording file": total - advance,
    }
    simulated = motion.duration_s
    print(
        json.dumps(
            {
                "action": args.action,
                "simulated_s": round(simulated, 2),
                "wall_s": round(wall, 2),
                "realtime_factor": round(simulated / wall, 2),
                "profiled_s": round(total, 2),
                "shares_of_profiled": {k: round(v / total, 3) for k, v in shares.items()},
            }
        )
    )


if __name__ == "__main__":
    main()
