"""Plots people look at after a run: joint tracking, contact forces, centre of pressure in the support polygon."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vpa_drake import robot  # noqa: E402
from vpa_drake.evaluation import RunLog  # noqa: E402
from vpa_drake.fileio import atomic_path  # noqa: E402

# Joints shown in the tracking panel: the ones that carry a construction action.
TRACKED_JOINTS = ("left_hip_pitch_joint", "left_knee_joint", "right_hip_pitch_joint", "right_knee_joint",
                  "waist_yaw_joint", "left_shoulder_pitch_joint", "right_shoulder_pitch_joint", "left_elbow_joint")


def write_run_plots(log: RunLog, path: str | os.PathLike, *, title: str) -> None:
    """One PNG: joint targets vs actual, foot forces, CoP margin over time, and the CoP in the support polygon."""
    fig = plt.figure(figsize=(13, 9), constrained_layout=True)
    grid = fig.add_gridspec(3, 2, width_ratios=(2.2, 1))
    t = log.times
    ax = fig.add_subplot(grid[0, 0])
    if log.joint_pos is not None and log.reference_joint_pos is not None:
        for k, name in enumerate(TRACKED_JOINTS):
            j = robot.JOINT_INDEX[name]
            (line,) = ax.plot(t, log.joint_pos[:, j], lw=1.2, label=name.removesuffix("_joint"))
            ax.plot(t, log.reference_joint_pos[:, j], "--", lw=0.8, color=line.get_color())
        ax.legend(fontsize=7, ncol=4, loc="upper left")
    ax.set(ylabel="joint angle (rad)", title="joint tracking: actual (solid) vs reference (dashed)")
    ax = fig.add_subplot(grid[1, 0], sharex=ax)
    ax.plot(t, log.foot_force_n[:, 0], label="left foot")
    ax.plot(t, log.foot_force_n[:, 1], label="right foot")
    ax.plot(t, log.foot_force_n.sum(axis=1), "k:", lw=0.8, label="total")
    ax.set(ylabel="normal force (N)", title="contact forces")
    ax.legend(fontsize=8)
    ax = fig.add_subplot(grid[2, 0], sharex=ax)
    ax.plot(t, 1000 * log.support_margin_m, color="tab:purple")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set(xlabel="time (s)", ylabel="CoP margin (mm)", title="centre of pressure to support-polygon edge (+ inside)")
    ax = fig.add_subplot(grid[:, 1])
    _cop_in_polygon(ax, log)
    fig.suptitle(title)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=90, format="png")
    plt.close(fig)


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
