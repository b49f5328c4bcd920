"""Stick-figure previews of a generated action: a side-view strip and a front view (PNG), or a short MP4."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from vpa_drake.errors import InputError
from vpa_drake.fileio import atomic_path
from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX, HumanMotion

COLOURS = {"left": "tab:blue", "right": "tab:red", "": "black"}
STRIP_FRAMES = 6
STRIP_GAP_M = 0.7  # standing actions are spread out this far so the strip frames do not overlap


def _colour(joint: str) -> str:
    return next(c for prefix, c in COLOURS.items() if joint.startswith(prefix))


def _draw(ax, pts: np.ndarray, h: int, v: int, alpha: float = 1.0) -> None:
    """Draw one skeleton projected on axes (h, v) of the world."""
    for parent, child in HUMAN_BONES:
        seg = pts[[JOINT_INDEX[parent], JOINT_INDEX[child]]]
        ax.plot(seg[:, h], seg[:, v], color=_colour(child), linewidth=1.6, alpha=alpha)


def _figure(motion: HumanMotion, title: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (side, front) = plt.subplots(1, 2, figsize=(9.0, 3.0), gridspec_kw={"width_ratios": [3.2, 1.0]})
    fig.suptitle(title, fontsize=8)
    return plt, fig, side, front


def _strip(motion: HumanMotion, side, front) -> None:
    frames = np.linspace(0, motion.num_frames - 1, STRIP_FRAMES).round().astype(int)
    travel = np.ptp(motion.joint("hips")[:, 0])
    spread = 0.0 if travel > STRIP_GAP_M * (STRIP_FRAMES - 1) else STRIP_GAP_M
    for k, f in enumerate(frames):
        pts = motion.joints[f].copy()
        pts[:, 0] += k * spread
        _draw(side, pts, 0, 2)
        side.annotate(
            f"{f / motion.fps:.1f}s", (pts[JOINT_INDEX["head"], 0], pts[:, 2].max() + 0.08), fontsize=6, ha="center"
        )
    side.axhline(0.0, color="grey", linewidth=0.8)
    side.set_aspect("equal")
    side.set_xlabel("x (m), side view", fontsize=7)
    mid = motion.joints[frames[len(frames) // 2]]
    _draw(front, mid, 1, 2)
    front.axhline(0.0, color="grey", linewidth=0.8)
    front.set_aspect("equal")
    front.set_xlim(mid[:, 1].mean() + 0.9, mid[:, 1].mean() - 0.9)  # viewer faces the person: left on the right
    front.set_xlabel("y (m), front view", fontsize=7)
    for ax in (side, front):
        ax.tick_params(labelsize=6)
        ax.set_ylim(-0.05, max(2.0, float(motion.joints[:, :, 2].max()) + 0.15))


def write_preview(motion: HumanMotion, path: str | os.PathLike, title: str = "") -> None:
    """PNG (side strip + front view) or MP4 (side and front views per frame), written atomically."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".png", ".mp4"):
        raise InputError(f"preview {path}: must end in .png or .mp4")
    title = title or motion.source
    if suffix == ".png":
        plt, fig, side, front = _figure(motion, title)
        _strip(motion, side, front)
        fig.tight_layout()
        with atomic_path(path, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=80)
        plt.close(fig)
        return
    _write_mp4(motion, path, title)


def _write_mp4(motion: HumanMotion, path: Path, title: str) -> None:
    import cv2

    plt, fig, side, front = _figure(motion, title)
    lo, hi = motion.joints.min(axis=(0, 1)), motion.joints.max(axis=(0, 1))
    with atomic_path(path, suffix=".mp4") as tmp:
        writer = None
        for f in range(motion.num_frames):
            for ax, (h, v) in ((side, (0, 2)), (front, (1, 2))):
                ax.cla()
                _draw(ax, motion.joints[f], h, v)
                ax.axhline(0.0, color="grey", linewidth=0.8)
                ax.set_aspect("equal")
                ax.set_ylim(-0.05, hi[2] + 0.15)
            side.set_xlim(lo[0] - 0.4, hi[0] + 0.4)
            front.set_xlim(hi[1] + 0.6, lo[1] - 0.6)
            side.set_title(f"{f / motion.fps:.2f} s", fontsize=7)
            fig.canvas.draw()
            image = np.asarray(fig.canvas.buffer_rgba())[:, :, :3]
            if writer is None:
                size = (image.shape[1] // 2 * 2, image.shape[0] // 2 * 2)
                writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), motion.fps, size)
            writer.write(cv2.cvtColor(image[: size[1], : size[0]], cv2.COLOR_RGB2BGR))
        writer.release()
    plt.close(fig)
