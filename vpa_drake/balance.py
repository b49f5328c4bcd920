"""Ankle-strategy balance for standing, shared by the Drake and MuJoCo stand scenarios.

With the paper's ankle gain (Kp 40 N*m/rad per ankle) the standing G1 is an inverted pendulum whose
gravity stiffness (m g h, about 200 N*m/rad) exceeds the ankles' (2 x 40): under plain PD on the default
pose it falls in about a second. The stand scenario therefore moves the ankle targets with the pelvis tilt
(PD gains unchanged), the smallest controller that stands; tracking policies replace it later. An integral
term removes the steady lean that the default pose's centre of mass (ahead of the ankles) would cause.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vpa_drake import robot


@dataclass(frozen=True)
class BalanceGains:
    """Ankle target offsets per unit pelvis tilt (rad/rad), tilt rate (rad per rad/s), tilt integral (1/s)."""

    tilt: float = 4.0
    tilt_rate: float = 0.3
    tilt_integral: float = 1.0


_ANKLE_PITCH = [robot.JOINT_INDEX[f"{s}_ankle_pitch_joint"] for s in ("left", "right")]
_ANKLE_ROLL = [robot.JOINT_INDEX[f"{s}_ankle_roll_joint"] for s in ("left", "right")]


def roll_pitch(quat_wxyz: np.ndarray) -> tuple[float, float]:
    """Pelvis roll and pitch (rad) from its orientation quaternion."""
    w, x, y, z = quat_wxyz
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - x * z), -1.0, 1.0))
    return float(roll), float(pitch)


def stand_targets(
    quat_wxyz: np.ndarray,
    angvel_body: np.ndarray,
    tilt_integral: np.ndarray,
    dt: float,
    gains: BalanceGains = BalanceGains(),
) -> tuple[np.ndarray, np.ndarray]:
    """Joint targets (JOINT_NAMES order) holding the default pose on balancing ankles, and the new integral.

    quat_wxyz: pelvis orientation in the world. angvel_body: pelvis angular velocity in the pelvis frame.
    tilt_integral: integral of (roll, pitch) so far (rad*s); dt: control period (s).
    """
    roll, pitch = roll_pitch(quat_wxyz)
    tilt_integral = tilt_integral + dt * np.array([roll, pitch])
    targets = robot.as_vector(robot.DEFAULT_POSE)
    targets[_ANKLE_PITCH] += gains.tilt * pitch + gains.tilt_rate * angvel_body[1] + gains.tilt_integral * tilt_integral[1]
    targets[_ANKLE_ROLL] += gains.tilt * roll + gains.tilt_rate * angvel_body[0] + gains.tilt_integral * tilt_integral[0]
    return targets, tilt_integral
