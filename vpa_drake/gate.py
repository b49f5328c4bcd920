"""The verification gate: the thresholds a run must meet to pass, loaded from `systems/verify.yaml`.

A run passes when it neither falls nor breaks down (the paper's three failure modes, `evaluation.py`) and every
figure the gate bounds is within its threshold; each exceeded threshold is a named failure mode beside the
paper's: *poor tracking*, *foot skating*, *stomping*, *torque saturation*, *self-collision*. The defaults and why
they are what they are: `systems/verify.yaml`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from vpa_drake.config import load_typed
from vpa_drake.errors import InputError
from vpa_drake.paths import systems_dir

POOR_TRACKING = "poor tracking"
FOOT_SKATING = "foot skating"
STOMPING = "stomping"
TORQUE_SATURATION = "torque saturation"
SELF_COLLISION = "self-collision"


@dataclass(frozen=True)
class Gate:
    """Thresholds of a passing run (see systems/verify.yaml for the reasons behind the defaults)."""

    # Mean global keypoint error over the run (mm).
    max_mpjpe_mm: float = 120.0
    # 95th percentile and maximum of the per-stance horizontal slip of a sole (mm).
    max_stance_slip_mm_p95: float = 30.0
    max_stance_slip_mm: float = 80.0
    # 99th percentile of the touchdown impact (body weights).
    max_touchdown_peak_body_weights_p99: float = 3.0
    # Largest share of the run that any actuator spends at its effort limit.
    max_torque_saturation_fraction: float = 0.05
    # Time an arm may spend deeper than `self_collision_depth_m` in the trunk, head or legs (s).
    max_self_collision_s: float = 0.0
    self_collision_depth_m: float = 0.01

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if value < 0:
                raise InputError(f"gate: {name} must not be negative, got {value}")


# (failure mode, figure in the evaluation, Gate field bounding it), in the order a report names them.
CHECKS: tuple[tuple[str, str, str], ...] = (
    (POOR_TRACKING, "mpjpe_mm", "max_mpjpe_mm"),
    (FOOT_SKATING, "stance_slip_mm_p95", "max_stance_slip_mm_p95"),
    (FOOT_SKATING, "stance_slip_mm_max", "max_stance_slip_mm"),
    (STOMPING, "touchdown_peak_body_weights_p99", "max_touchdown_peak_body_weights_p99"),
    (TORQUE_SATURATION, "torque_saturation_fraction", "max_torque_saturation_fraction"),
    (SELF_COLLISION, "self_collision_s", "max_self_collision_s"),
)


def default_gate_path() -> Path:
    """systems/verify.yaml."""
    return systems_dir() / "verify.yaml"


def load_gate(path: str | Path | None = None) -> Gate:
    """The gate in `path` (default systems/verify.yaml); a typo or wrong type is an error naming the key."""
    return load_typed(Gate, default_gate_path() if path is None else path)


def gate_checks(figures: dict, gate: Gate) -> list[dict]:
    """Each bounded figure against its threshold: [{mode, figure, value, limit, passed}]; a figure the run did not
    produce (None) is listed with passed None (not checked)."""
    rows = []
    for mode, figure, field in CHECKS:
        value, limit = figures.get(figure), getattr(gate, field)
        rows.append(
            {
                "mode": mode,
                "figure": figure,
                "value": value,
                "limit": limit,
                "passed": None if value is None else bool(value <= limit),
            }
        )
    return rows


def gate_failures(checks: list[dict]) -> list[str]:
    """The failure modes of the checks that failed, each once, in CHECKS order."""
    modes: list[str] = []
    for row in checks:
        if row["passed"] is False and row["mode"] not in modes:
            modes.append(row["mode"])
    return modes
