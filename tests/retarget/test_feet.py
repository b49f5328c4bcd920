"""The network retargeter's anti-skate (feet.pin_stance_feet): planted feet stay put, one by a translation, two by a
turn and a translation."""

import numpy as np

from vpa_drake import robot
from vpa_drake.contact import lowest_point_motion
from vpa_drake.retarget.feet import pin_stance_feet, sole_sphere_centres, stance_drift_mm
from vpa_drake.rotations import yaw_of_quat


def turning_in_place(frames: int = 50) -> np.ndarray:
    """The default pose on the ground, the whole robot turning 0.4 rad about its pelvis and drifting 5 cm sideways:
    both feet, planted throughout, sweep arcs."""
    qpos = np.tile(robot.default_qpos(), (frames, 1))
    yaw = np.linspace(0.0, 0.4, frames)
    qpos[:, robot.QPOS_ROOT_QUAT] = np.stack([np.cos(yaw / 2), 0 * yaw, 0 * yaw, np.sin(yaw / 2)], axis=1)
    qpos[:, 1] = np.linspace(0.0, 0.05, frames)
    return qpos


def test_two_planted_feet_are_held_by_a_turn_and_a_translation():
    qpos = turning_in_place()
    stance = np.ones((len(qpos), 2), dtype=bool)
    assert stance_drift_mm(qpos, 50.0).max() > 50.0  # the arcs, unpinned
    pinned = pin_stance_feet(qpos, stance)
    _, moves = lowest_point_motion(sole_sphere_centres(pinned))
    assert np.abs(moves).max() < 1e-9  # not a sphere moves
    assert np.abs(yaw_of_quat(pinned[:, robot.QPOS_ROOT_QUAT])).max() < 1e-9  # the turn is undone
    np.testing.assert_allclose(pinned[:, robot.QPOS_JOINTS], qpos[:, robot.QPOS_JOINTS])  # poses unchanged
    np.testing.assert_allclose(pinned[:, 2], qpos[:, 2])  # heights unchanged


def test_one_planted_foot_is_held_by_a_translation_and_the_swing_foot_goes_with_the_body():
    qpos = turning_in_place()
    stance = np.zeros((len(qpos), 2), dtype=bool)
    stance[:, 0] = True  # the left foot only
    pinned = pin_stance_feet(qpos, stance)
    _, moves = lowest_point_motion(sole_sphere_centres(pinned))
    assert np.abs(moves[:, 0]).max() < 1e-9
    np.testing.assert_allclose(yaw_of_quat(pinned[:, robot.QPOS_ROOT_QUAT]), np.linspace(0.0, 0.4, len(qpos)))
