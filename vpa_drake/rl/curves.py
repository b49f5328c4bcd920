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


# Milestones: mean training episode length (s, smoothed over 10 iterations) first reaching each value.
EPISODE_LENGTH_MILESTONES_S = (1.0, 1.5, 2.0, 3.0, 4.0, 5.0)


def _rows(run_dir: str | Path) -> list[dict]:
    log = Path(run_dir) / "progress.jsonl"
    if not log.is_file():
        raise InputError(f"no progress.jsonl in {run_dir}")
    rows = [json.loads(line) for line in log.read_text().splitlines() if line]
    if not rows:
        raise InputError(f"{log} is empty")
    return rows


def milestones(run_dir: str | Path, window: int = 10) -> list[dict]:
    """Samples and wall time at which the smoothed episode length first reached each milestone."""
    rows = [r for r in _rows(run_dir) if r.get("episode_length_s") is not None]
    out, k = [], 0
    for i in range(len(rows)):
        recent = [r["episode_length_s"] for r in rows[max(0, i - window + 1) : i + 1]]
        mean = sum(recent) / len(recent)
        while k < len(EPISODE_LENGTH_MILESTONES_S) and mean >= EPISODE_LENGTH_MILESTONES_S[k]:
            out.append(
                {
                    "episode_length_s": EPISODE_LENGTH_MILESTONES_S[k],
                    "iteration": rows[i]["iteration"],
                    "samples": rows[i]["samples"],
                    "wall_min": round(rows[i]["wall_s"] / 60, 1),
                }
            )
            k += 1
    return out


def plot_curves(run_dir: str | Path, output: str | Path) -> None:
    """Plot the run's progress.jsonl into `output` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = _rows(run_dir)
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5))
    for ax, (key, label, scale) in zip(axes.flat, PANELS, strict=False):
        pts = [(r["samples"] / 1e6, r[key] * scale) for r in rows if r.get(key) is not None]
        if pts:
            ax.plot(*zip(*pts, strict=False), lw=1)
        ax.set_xlabel("samples (M)")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
    last = rows[-1]
    fig.suptitle(f"{Path(run_dir).name}: {last['samples'] / 1e6:.2f}M samples, {last['wall_s'] / 60:.0f} min")
    fig.tight_layout()
    with atomic_path(output) as tmp:
        fig.savefig(tmp, dpi=80)
    plt.close(fig)


def heldout_points(report_dirs: list[str | Path]) -> list[dict]:
    """One point per `vpa verify --suite heldout` report: the policy's training samples, the share of clips that
    pass in Drake, and the mean global / root-relative MPJPE (Drake), sorted by samples."""
    points = []
    for folder in report_dirs:
        path = Path(folder) / "report.json"
        if not path.is_file():
            raise InputError(f"{folder}: no report.json (make one with vpa verify --suite heldout)")
        report = json.loads(path.read_text())
        s = report["summary"]
        points.append(
            {
                "samples": report.get("policy_training", {}).get("samples"),
                "pass_rate": s["passed"] / s["actions"],
                "mpjpe_mm": s["drake_mean_mpjpe_mm"],
                "mpjpe_root_relative_mm": s["drake_mean_mpjpe_root_relative_mm"],
                "policy": report["policy"],
                "folder": str(folder),
            }
        )
    return sorted((p for p in points if p["samples"] is not None), key=lambda p: p["samples"])


def plot_heldout_curve(report_dirs: list[str | Path], output: str | Path) -> list[dict]:
    """Held-out pass rate and MPJPE (Drake) against training samples, one PNG; returns the points."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    points = heldout_points(report_dirs)
    if not points:
        raise InputError("no held-out report with the policy's training samples")
    x = [p["samples"] / 1e6 for p in points]
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    a.plot(x, [100 * p["pass_rate"] for p in points], "o-")
    a.set(xlabel="samples (M)", ylabel="held-out clips passing the gate in Drake (%)", ylim=(0, 100))
    b.plot(x, [p["mpjpe_mm"] for p in points], "o-", label="global")
    b.plot(x, [p["mpjpe_root_relative_mm"] for p in points], "s-", label="root-relative")
    b.set(xlabel="samples (M)", ylabel="mean MPJPE over held-out clips (mm)")
    b.legend()
    for ax in (a, b):
        ax.grid(alpha=0.3)
    fig.suptitle("unseen clips (the motion library's held-out split), Drake")
    fig.tight_layout()
    with atomic_path(output) as tmp:
        fig.savefig(tmp, dpi=80)
    plt.close(fig)
    return points
