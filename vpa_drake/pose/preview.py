"""A PNG of a few frames of a `HumanMotion` as 3D stick figures, so a person can check a conversion by eye."""

from __future__ import annotations

import os

import numpy as np

from vpa_drake.fileio import atomic_path
from vpa_drake.pose.motion import HUMAN_BONES, JOINT_INDEX, HumanMotion

_LEFT_COLOUR, _RIGHT_COLOUR, _CENTRE_COLOUR = "tab:blue", "tab:red", "black"


def _bone_colour(child: str) -> str:
    return _LEFT_COLOUR if child.startswith("left") else _RIGHT_COLOUR if child.startswith("right") else _CENTRE_COLOUR


def write_motion_preview(motion: HumanMotion, path: str | os.PathLike, *, num_frames: int = 6) -> None:
    """Write a PNG with `num_frames` evenly spaced frames drawn as 3D stick figures (left blue, right red)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    frames = np.unique(np.linspace(0, motion.num_frames - 1, num_frames).round().astype(int))
    extent = motion.joints[frames].max(axis=1) - motion.joints[frames].min(axis=1)  # per-frame body size
    half = 0.5 * float(extent.max()) + 0.1
    fig = plt.figure(figsize=(3.2 * len(frames), 3.6))
    for k, f in enumerate(frames):
        ax = fig.add_subplot(1, len(frames), k + 1, projection="3d")
        pts = motion.joints[f]
        for parent, child in HUMAN_BONES:
            seg = pts[[JOINT_INDEX[parent], JOINT_INDEX[child]]]
            ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=_bone_colour(child), linewidth=2)
        seen = motion.confidence[f] > 0
        ax.scatter(*pts[seen].T, s=6, color="grey")
        ax.scatter(*pts[~seen].T, s=12, color="orange", marker="x")
        centre = pts.mean(axis=0)
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_zlim(0.0, 2.0 * half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_title(f"frame {f} ({f / motion.fps:.2f} s)", fontsize=9)
        ax.tick_params(labelsize=6)
    fig.suptitle(f"{motion.source}\n(orange x: unobserved joints)", fontsize=7)
    fig.tight_layout()
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=100)
    plt.close(fig)
