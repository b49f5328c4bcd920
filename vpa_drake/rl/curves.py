"""Learning curves of a training run (its progress.jsonl) as one PNG: figures against samples."""

from __future__ import annotations

import json
from pathlib import Path

from vpa_drake.errors import InputError
from vpa_drake.fileio import atomic_path

# (progress key, axis label, scale) for each panel.
PANELS = (
    ("episode_length_s", "episode length (s)", 1.0),
    ("failures_per_env_step", "failures per env step", 1.0),
    ("/metrics/keypoint_error_m", "keypoint error (mm, global)", 1000.0),
    ("/metrics/joint_error_rad", "joint error (rad)", 1.0),
    ("episode_return", "episode return", 1.0),
    ("samples_per_s", "samples / s (whole loop)", 1.0),
)


def plot_curves(run_dir: str | Path, output: str | Path) -> None:
    """Plot the run's progress.jsonl into `output` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log = Path(run_dir) / "progress.jsonl"
    if not log.is_file():
        raise InputError(f"no progress.jsonl in {run_dir}")
    rows = [json.loads(line) for line in log.read_text().splitlines() if line]
    if not rows:
        raise InputError(f"{log} is empty")
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5))
    for ax, (key, label, scale) in zip(axes.flat, PANELS):
        pts = [(r["samples"] / 1e6, r[key] * scale) for r in rows if r.get(key) is not None]
        if pts:
            ax.plot(*zip(*pts), lw=1)
        ax.set_xlabel("samples (M)")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
    last = rows[-1]
    fig.suptitle(f"{Path(run_dir).name}: {last['samples'] / 1e6:.2f}M samples, {last['wall_s'] / 60:.0f} min")
    fig.tight_layout()
    with atomic_path(output) as tmp:
        fig.savefig(tmp, dpi=80)
    plt.close(fig)
