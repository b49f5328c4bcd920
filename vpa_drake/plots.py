"""Plots people look at after a run: joint tracking, contact forces, slip and impacts against the gate, centre of
pressure and ZMP in the support polygon."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vpa_drake import robot  # noqa: E402
from vpa_drake.contact import SIDES, polygon_margins  # noqa: E402
from vpa_drake.evaluation import RunLog  # noqa: E402
from vpa_drake.feasibility import ZMP_SMOOTH_SAMPLES, zmp_xy  # noqa: E402
from vpa_drake.fileio import atomic_path  # noqa: E402

# Joints shown in the tracking panel: the ones that carry a construction action.
TRACKED_JOINTS = (
    "left_hip_pitch_joint",
    "left_knee_joint",
    "right_hip_pitch_joint",
    "right_knee_joint",
    "waist_yaw_joint",
    "left_shoulder_pitch_joint",
    "right_shoulder_pitch_joint",
    "left_elbow_joint",
)


def write_run_plots(log: RunLog, path: str | os.PathLike, *, title: str, evaluation: dict | None = None) -> None:
    """One PNG: joint targets vs actual, foot forces, per-stance slip and touchdown impacts against the gate, the CoP
    margin over time, the CoP in the support polygon and (with `evaluation`) each gate check."""
    fig = plt.figure(figsize=(14, 12), constrained_layout=True)
    grid = fig.add_gridspec(4, 2, width_ratios=(2.2, 1))
    t = log.times
    ax = fig.add_subplot(grid[0, 0])
    if log.joint_pos is not None and log.reference_joint_pos is not None:
        for name in TRACKED_JOINTS:
            j = robot.JOINT_INDEX[name]
            (line,) = ax.plot(t, log.joint_pos[:, j], lw=1.2, label=name.removesuffix("_joint"))
            ax.plot(t, log.reference_joint_pos[:, j], "--", lw=0.8, color=line.get_color())
        ax.legend(fontsize=7, ncol=4, loc="upper left")
    ax.set(ylabel="joint angle (rad)", title="joint tracking: actual (solid) vs reference (dashed)")
    ax = fig.add_subplot(grid[1, 0], sharex=ax)
    weight = log.body_weight_n if log.body_weight_n is not None else robot.BODY_WEIGHT_N
    for k, side in enumerate(SIDES):
        (line,) = ax.plot(t, log.foot_force_n[:, k] / weight, lw=1.0, label=f"{side} foot")
        if log.foot_force_mean_n is not None:
            ax.plot(t, log.foot_force_mean_n[:, k] / weight, ":", lw=0.8, color=line.get_color())
    if evaluation is not None:
        limit = _limit(evaluation, "touchdown_peak_body_weights_p99")
        ax.axhline(limit, color="tab:red", lw=0.8, ls="--", label=f"gate: touchdown peak {limit:g} BW")
    ax.set(ylabel="normal force (body weights)", title="contact forces (dotted: averaged over each control period)")
    ax.legend(fontsize=8)
    _stance_panel(fig.add_subplot(grid[2, 0]), log, evaluation)
    ax = fig.add_subplot(grid[3, 0], sharex=fig.axes[0])
    ax.plot(t, 1000 * log.support_margin_m, color="tab:purple", lw=1.0, label="CoP")
    if log.com is not None and log.support_polygon_xy is not None and len(t) >= 3:
        zmp = zmp_xy(t, log.com, smooth_samples=ZMP_SMOOTH_SAMPLES)
        ax.plot(
            t,
            1000 * polygon_margins(zmp, log.support_polygon_xy),
            color="tab:orange",
            lw=0.8,
            label="ZMP (cart-table model: CoM only, no angular momentum; noisy at 50 Hz)",
        )
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set(
        xlabel="time (s)",
        ylabel="margin (mm)",
        title="CoP and ZMP to the edge of the loaded contacts' polygon (+ inside; 0 on an edge or point support)",
    )
    ax.legend(fontsize=8)
    ax = fig.add_subplot(grid[:3, 1])
    _cop_in_polygon(ax, log)
    ax = fig.add_subplot(grid[3, 1])
    _gate_table(ax, evaluation)
    fig.suptitle(title)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=80, format="png")
    plt.close(fig)


def _limit(evaluation: dict, figure: str) -> float:
    return next(row["limit"] for row in evaluation["gate_checks"] if row["figure"] == figure)


def _stance_panel(ax, log: RunLog, evaluation: dict | None) -> None:
    """Per-stance slip (bars at each stance's start) and touchdown peaks (dots), each against its gate limit."""
    if evaluation is None or evaluation.get("stance_slip_mm") is None:
        ax.text(0.5, 0.5, "no foot poses logged", ha="center", transform=ax.transAxes)
        return
    ax.bar(
        evaluation["stance_start_s"],
        evaluation["stance_slip_mm"],
        width=0.08,
        color="tab:blue",
        label="stance slip (mm)",
    )
    ax.axhline(_limit(evaluation, "stance_slip_mm_p95"), color="tab:blue", ls="--", lw=0.8, label="gate: slip p95")
    ax.set(ylabel="slip per stance (mm)", title="contact integrity: slip per stance and touchdown impacts")
    twin = ax.twinx()
    twin.plot(
        evaluation["touchdown_s"],
        evaluation["touchdown_peak_body_weights"],
        "o",
        color="tab:red",
        ms=4,
        label="touchdown peak (BW)",
    )
    twin.axhline(_limit(evaluation, "touchdown_peak_body_weights_p99"), color="tab:red", ls="--", lw=0.8)
    twin.set_ylabel("touchdown peak (body weights)")
    ax.legend(fontsize=8, loc="upper left")
    twin.legend(fontsize=8, loc="upper right")


def _gate_table(ax, evaluation: dict | None) -> None:
    """The gate's checks as a small table: figure, value, limit, pass/fail."""
    ax.axis("off")
    if evaluation is None:
        return
    rows = [
        [
            r["figure"],
            "–" if r["value"] is None else f"{r['value']:.3g}",
            f"{r['limit']:g}",
            "–" if r["passed"] is None else ("pass" if r["passed"] else "FAIL"),
        ]
        for r in evaluation["gate_checks"]
    ]
    table = ax.table(cellText=rows, colLabels=["figure", "value", "limit", ""], loc="center", cellLoc="left")
    table.auto_set_font_size(False)
    table.set_fontsize(7)
    for i, r in enumerate(evaluation["gate_checks"], start=1):
        if r["passed"] is False:
            for j in range(4):
                table[i, j].set_facecolor("#f4c7c3")
    verdict = "passes the gate" if evaluation["success"] else "fails: " + ", ".join(evaluation["gate_failures"])
    ax.set_title(verdict, fontsize=9)


def _cop_in_polygon(ax, log: RunLog) -> None:
    """Top view: support polygons at a few instants and the CoP path coloured by time."""
    if log.cop_xy is None or log.support_polygon_xy is None:
        ax.text(0.5, 0.5, "no CoP logged", ha="center", transform=ax.transAxes)
        return
    for i in np.linspace(0, len(log.times) - 1, 24).astype(int):
        poly = log.support_polygon_xy[i]
        poly = poly[np.isfinite(poly).all(axis=1)]
        if len(poly) >= 2:  # two points: the foot rests on an edge
            closed = np.vstack([poly, poly[:1]])
            ax.plot(closed[:, 0], closed[:, 1], color="0.6", lw=0.8)
    ok = np.isfinite(log.cop_xy).all(axis=1)
    points = ax.scatter(log.cop_xy[ok, 0], log.cop_xy[ok, 1], c=log.times[ok], s=4, cmap="viridis")
    plt.colorbar(points, ax=ax, label="time (s)", shrink=0.6)
    ax.set(xlabel="x (m)", ylabel="y (m)", title="CoP (dots) in support polygons (grey)")
    ax.set_aspect("equal", adjustable="datalim")  # a long walk widens the y range instead of flattening the plot
