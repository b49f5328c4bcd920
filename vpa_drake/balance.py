"""Ankle-strategy balance for standing, shared by the Drake and MuJoCo stand scenarios.

With the paper's ankle gain (Kp 40 N*m/rad per ankle) the standing G1 is an inverted pendulum whose
gravity stiffness (m g h, about 200 N*m/rad) exceeds the ankles' (2 x 40): under plain PD on the default
pose it falls in about a second. The stand scenario therefore moves the ankle targets with the body's lean
(PD gains unchanged), the smallest controller that stands; tracking policies replace it later. An integral
term removes the steady lean that the default pose's centre of mass (ahead of the ankles) would cause.

The lean is the spec's `balance_lean`:
- "pelvis": the pelvis roll and pitch (the G1: its legs are stiff enough that the pelvis tilts with the body);
- "com": the centre of mass's lean over the feet (the angle of the feet -> COM line from the default pose's),
  for the H1: 51 kg on 40 N*m ankles leaves the COM a basin of about +-8 cm over them, and its knees and hips
  (Kp 200, 150) sag enough that the pelvis pitches back while the body falls forward, so a pelvis-tilt law
  pushes the ankles the wrong way (it falls within 2 s at any gain; the COM law stands).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vpa_drake.robots import G1, RobotSpec


@dataclass(frozen=True)
class BalanceGains:
    """Ankle target offsets per unit lean (rad/rad), lean rate (rad per rad/s), lean integral (1/s).

    The defaults are the G1's (RobotSpec.balance_gains); `BalanceGains.of(spec)` gives a robot's."""

    tilt: float = 4.0
    tilt_rate: float = 0.3
    tilt_integral: float = 1.0

    @classmethod
    def of(cls, spec: RobotSpec) -> BalanceGains:
        """The stand gains of a robot."""
        return cls(*spec.balance_gains)


def roll_pitch(quat_wxyz: np.ndarray) -> tuple[float, float]:
    """Pelvis roll and pitch (rad) from its orientation quaternion."""
    w, x, y, z = quat_wxyz
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - x * z), -1.0, 1.0))
    return float(roll), float(pitch)


def heading_yaw(quat_wxyz: np.ndarray) -> float:
    """The pelvis heading (yaw, rad) from its orientation quaternion."""
    w, x, y, z = quat_wxyz
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def com_lean(com: np.ndarray, com_velocity: np.ndarray, feet: np.ndarray, yaw: float) -> tuple[np.ndarray, np.ndarray]:
    """The centre of mass's lean over the feet as (roll, pitch) angles (rad) in the heading frame, and its rate.

    com, com_velocity: (3,) world; feet: (2, 3) world positions of the foot bodies; yaw: the pelvis heading (rad).
    A forward lean is a positive pitch and a lean to the right a positive roll, as for the pelvis.
    """
    c, s = np.cos(yaw), np.sin(yaw)
    to_heading = np.array([[c, s], [-s, c]])
    base = feet.mean(axis=0)
    height = com[2] - base[2]
    dx, dy = to_heading @ (com[:2] - base[:2])
    vx, vy = to_heading @ com_velocity[:2]
    return np.array([np.arctan2(-dy, height), np.arctan2(dx, height)]), np.array([-vy, vx]) / height


def stand_targets(
    quat_wxyz: np.ndarray,
    angvel_body: np.ndarray,
    tilt_integral: np.ndarray,
    dt: float,
    gains: BalanceGains = BalanceGains(),
    spec: RobotSpec = G1,
) -> tuple[np.ndarray, np.ndarray]:
    """Joint targets holding the default pose on ankles balancing the pelvis tilt, and the new integral (the
    "pelvis" lean).

    quat_wxyz: pelvis orientation in the world. angvel_body: pelvis angular velocity in the pelvis frame.
    tilt_integral: integral of (roll, pitch) so far (rad*s); dt: control period (s).
    """
    roll, pitch = roll_pitch(quat_wxyz)
    return lean_targets(np.array([roll, pitch]), angvel_body[:2], tilt_integral, dt, gains, spec)


def lean_targets(
    lean: np.ndarray, lean_rate: np.ndarray, integral: np.ndarray, dt: float, gains: BalanceGains, spec: RobotSpec
) -> tuple[np.ndarray, np.ndarray]:
    """Joint targets (spec.joint_names order): the default pose with the spec's balance_pitch_joints turned by the
    (roll, pitch) lean's pitch and its balance_roll_joints (if any) by its roll (PD + I), and the new integral."""
    roll, pitch = lean
    integral = integral + dt * np.array([roll, pitch])
    targets = spec.as_vector(spec.default_pose)
    index = spec.joint_index
    pitch_joints = [index[n] for n in spec.balance_pitch_joints]
    roll_joints = [index[n] for n in spec.balance_roll_joints]
    targets[pitch_joints] += gains.tilt * pitch + gains.tilt_rate * lean_rate[1] + gains.tilt_integral * integral[1]
    targets[roll_joints] += gains.tilt * roll + gains.tilt_rate * lean_rate[0] + gains.tilt_integral * integral[0]
    return targets, integral
