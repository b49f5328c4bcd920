"""Whether a simulation run counts at all, before its verdict: simulator-neutral (no simulator imports).

A run passes only if it simulated the whole clip from sane states: a run that stopped early, whose simulator
warned (MuJoCo zeroes a NaN control or resets an unstable state and goes on) or restarted its clock, or whose
logged state holds NaN or inf, is never a pass. Each check returns a failure name or None.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

INCOMPLETE = "incomplete simulation"
SIMULATOR_WARNING = "simulator warning"
SIMULATOR_RESET = "simulator reset"
NON_FINITE_STATE = "non-finite state"
# The failures that void a run's figures: they replace whatever failure the run was judged to have.
VOIDING = (NON_FINITE_STATE, SIMULATOR_WARNING, SIMULATOR_RESET)


def incomplete(simulated_s: float, clip_s: float, tolerance_s: float) -> str | None:
    """INCOMPLETE if the run simulated less of the clip than `clip_s - tolerance_s` (s)."""
    return INCOMPLETE if not simulated_s >= clip_s - tolerance_s else None


def warned(warnings: int) -> str | None:
    """SIMULATOR_WARNING if the simulator raised any warning (a bad control, an unstable state)."""
    return SIMULATOR_WARNING if warnings > 0 else None


def reset(times: np.ndarray) -> str | None:
    """SIMULATOR_RESET if the logged simulation time ever fails to increase (the simulator started over)."""
    times = np.asarray(times, dtype=float)
    return SIMULATOR_RESET if len(times) > 1 and not (np.diff(times) > 0).all() else None


def non_finite(arrays: Iterable[np.ndarray | None]) -> str | None:
    """NON_FINITE_STATE if any logged state array holds NaN or inf."""
    bad = any(a is not None and not np.isfinite(np.asarray(a, dtype=float)).all() for a in arrays)
    return NON_FINITE_STATE if bad else None


def run_failure(
    *,
    simulated_s: float,
    clip_s: float,
    tolerance_s: float,
    times: np.ndarray,
    state: Iterable[np.ndarray | None],
    warnings: int = 0,
) -> str | None:
    """The first failure of `non_finite`, `warned`, `reset` and `incomplete`, or None."""
    return non_finite(state) or warned(warnings) or reset(times) or incomplete(simulated_s, clip_s, tolerance_s)


def apply_run_failure(evaluation: dict, failure: str | None) -> dict:
    """Record `failure` in an evaluation (evaluation.evaluate_run's dict) as "run_check"; a failure fails the run.

    A voiding failure becomes the failure mode; INCOMPLETE only where the run was otherwise a success (a run that
    fell or broke down stops early by design, and that failure explains the stop).
    """
    evaluation["run_check"] = failure
    if failure is not None and (failure in VOIDING or evaluation["success"]):
        evaluation["success"] = False
        evaluation["failure_mode"] = failure
        if "gate_failures" in evaluation:  # the list of every failure mode, this one first
            evaluation["gate_failures"] = [failure, *evaluation["gate_failures"]]
    return evaluation
