"""Body dimensions of a generated subject, scaled from standing height.

Segment lengths are fractions of height from Winter, *Biomechanics and Motor Control of Human Movement*,
4th ed. (2009), Fig. 4.1 (after Drillis & Contini, 1966): thigh 0.245 H, shank 0.246 H, ankle height
0.039 H, foot length 0.152 H, upper arm 0.186 H, forearm 0.146 H, shoulder width 0.259 H. Trunk joint
offsets place the shoulder joints at about 0.82 H and the head centre at about 0.93 H, as in that figure.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Fractions of height H. Trunk offsets are (x forward, y left, z up) from the parent joint, standing upright.
PROPORTIONS: dict[str, float] = {
    "thigh": 0.245,
    "shank": 0.246,
    "ankle_height": 0.039,
    "heel_back": 0.038,  # heel behind the ankle, along the sole
    "ball_front": 0.072,  # metatarsal heads (toe_base) ahead of the ankle, along the sole
    "ball_height": 0.012,  # toe_base joint above the sole
    "hip_half_width": 0.05,  # hip joint centres either side of the pelvis centre
    "pelvis_above_hip": 0.02,
    "upper_arm": 0.186,
    "forearm": 0.146,
}
TRUNK_OFFSETS: dict[str, tuple[float, float, float]] = {
    "spine": (0.0, 0.0, 0.10),  # from hips
    "thorax": (0.0, 0.0, 0.10),  # from spine
    "neck": (0.0, 0.0, 0.09),  # from thorax
    "head": (0.012, 0.0, 0.08),  # from neck
    "shoulder": (0.0, 0.02, 0.06),  # from thorax (left; mirrored for right)
    "arm": (0.0, 0.085, 0.01),  # from shoulder (left; mirrored for right)
}


@dataclass(frozen=True)
class BodyDims:
    """Segment lengths (metres) of one subject, derived from standing height."""

    height: float

    def length(self, key: str) -> float:
        """A length from `PROPORTIONS`, in metres."""
        return PROPORTIONS[key] * self.height

    def offset(self, key: str, side: int = 1) -> np.ndarray:
        """A trunk offset from `TRUNK_OFFSETS` in metres; side -1 mirrors y (right body half)."""
        x, y, z = TRUNK_OFFSETS[key]
        return np.array([x, side * y, z]) * self.height

    @property
    def arm_length(self) -> float:
        """Shoulder joint to wrist with the elbow straight."""
        return self.length("upper_arm") + self.length("forearm")

    @property
    def hip_height(self) -> float:
        """Hip joint height standing straight."""
        return self.length("thigh") + self.length("shank") + self.length("ankle_height")
