"""A fall is judged against the reference: a bend or a crouch the reference makes is not a fall."""

import numpy as np
import pytest
import torch

from vpa_drake import robot
from vpa_drake.falls import FALL_DROP_M, FALL_TILT_RAD, fall_index, fallen, stand_metrics, tilt_between
from vpa_drake.rl import quat


def pitched(angle: float) -> np.ndarray:
    """wxyz of a pitch by `angle` about the world y axis."""
    return np.array([np.cos(angle / 2), 0.0, np.sin(angle / 2), 0.0])


def test_a_robot_that_follows_a_deep_bend_has_not_fallen() -> None:
    bend = np.linspace(0.0, 1.3, 50)  # the reference bends over a box: 1.3 rad, pelvis down to 0.46 m
    reference_z = np.linspace(0.78, 0.46, 50)
    reference_q = np.stack([pitched(a) for a in bend])
    assert fall_index(reference_z + 0.02, reference_q, reference_z, reference_q) is None
    upright = np.tile([1.0, 0, 0, 0], (50, 1))
    assert fall_index(np.full(50, 0.78), upright, np.full(50, 0.78), upright) is None


def test_a_drop_or_a_tilt_away_from_the_reference_is_a_fall() -> None:
    reference_z = np.full(10, 0.78)
    z = reference_z.copy()
    z[6:] = 0.78 - FALL_DROP_M - 0.01
    assert fall_index(z, np.tile([1.0, 0, 0, 0], (10, 1)), reference_z) == 6
    tilts = np.stack([pitched(a) for a in np.linspace(0, 1.5, 10)])
    first = fall_index(reference_z, tilts, reference_z)
    assert np.linspace(0, 1.5, 10)[first] > FALL_TILT_RAD >= np.linspace(0, 1.5, 10)[first - 1]
    # the same tilt is no fall when the reference makes it
    assert not fallen(reference_z, tilts, reference_z, tilts).any()
    assert not fallen(0.9, pitched(0.0), 0.78)  # higher than the reference (a jump) is no fall


def test_tilt_matches_the_training_terminations_quaternion_math() -> None:
    rng = np.random.default_rng(0)
    q1, q2 = rng.normal(size=(2, 20, 4))
    q1 /= np.linalg.norm(q1, axis=-1, keepdims=True)
    q2 /= np.linalg.norm(q2, axis=-1, keepdims=True)
    expected = quat.tilt_between(torch.tensor(q1), torch.tensor(q2)).numpy()
    np.testing.assert_allclose(tilt_between(q1, q2), expected, atol=1e-9)


def test_stand_is_judged_against_the_default_pose() -> None:
    times = np.arange(5) * 0.1
    upright = np.tile([1.0, 0, 0, 0], (5, 1))
    stood = stand_metrics(times, np.full(5, robot.DEFAULT_BASE_HEIGHT), upright, wall_s=1.0, simulator="drake")
    slumped = stand_metrics(times, np.array([0.78, 0.7, 0.6, 0.5, 0.4]), upright, wall_s=1.0, simulator="drake")
    assert not stood["fell"] and slumped["fell"] and slumped["fell_at_s"] == pytest.approx(0.3)
