"""The one definition of contact and stance (vpa_drake.contact) and the support geometry built on it."""

import numpy as np
import pytest

from vpa_drake import contact
from vpa_drake.contact import convex_hull, support_margin

SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]])


def test_convex_hull_drops_interior_points():
    hull = convex_hull(SQUARE)
    assert len(hull) == 4 and not any(np.allclose(p, [0.5, 0.5]) for p in hull)


@pytest.mark.parametrize(
    "point, margin", [([0.5, 0.5], 0.5), ([0.9, 0.5], 0.1), ([1.5, 0.5], -0.5), ([2, 2], -np.sqrt(2))]
)
def test_support_margin_is_signed_distance(point, margin):
    assert support_margin(np.array(point, float), convex_hull(SQUARE)) == pytest.approx(margin)


def test_a_segment_or_point_support_has_no_area_and_margin_minus_the_distance_to_it():
    segment = convex_hull(np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]]))  # collinear: the two ends
    assert len(segment) == 2 and not contact.has_area(segment)
    assert support_margin(np.array([0.3, 0.0]), segment) == pytest.approx(0.0)  # on the edge
    assert support_margin(np.array([0.3, 0.2]), segment) == pytest.approx(-0.2)
    assert support_margin(np.array([1.0, 1.0]), np.array([[1.0, 0.0]])) == pytest.approx(-1.0)
    polygons = np.full((2, 16, 2), np.nan)
    polygons[0, :4] = SQUARE[:4]
    polygons[1, :2] = segment
    assert contact.polygon_has_area(polygons).tolist() == [True, False]


def test_centre_of_pressure_is_the_force_weighted_mean_inside_the_loaded_points():
    points = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    cop, hull = contact.centre_of_pressure(points, np.array([2.0, 1.0, 1.0]))
    assert cop == pytest.approx([0.25, 0.25]) and len(hull) == 3
    cop, hull = contact.centre_of_pressure(np.zeros((0, 2)), np.zeros(0))
    assert np.isnan(cop).all() and len(hull) == 0


def test_loaded_rule_merges_flicker_and_ignores_height():
    weight, dt = 350.0, 0.02
    force = np.zeros((20, 2))
    force[5:15, 0] = 300.0  # a stance of 0.2 s ...
    force[9, 0] = 0.0  # ... with one unloaded sample: flicker, merged
    force[3, 1] = 300.0  # one loaded sample on the other foot: flicker, merged
    force[:, 1] += 0.04 * weight  # under 5 % of body weight: never loaded
    stance = contact.loaded(force, weight, dt)
    assert contact.runs(stance[:, 0]) == [(5, 15)]
    assert not stance[:, 1].any()
    assert contact.loaded_now(np.array([20.0, 10.0]), weight).tolist() == [True, False]


def test_kinematic_stance_needs_low_and_slow():
    fps = 50.0
    height = np.zeros((100, 2))
    height[:, 1] = 0.1  # the right foot is held up, still: not in stance
    speed = np.zeros((100, 2))
    speed[50:, 0] = 1.0  # the left foot moves at 1 m/s after 1 s: swing
    stance = contact.kinematic_stance(height, speed, fps, contact.ROBOT_SOLE)
    assert stance[:45, 0].all() and not stance[55:, 0].any()
    assert not stance[:, 1].any()


def test_the_contact_point_of_a_rolling_foot_does_not_move():
    """A foot rotating about its heel spheres moves its toes, not the point on the ground."""
    heel, toe = np.array([0.0, 0.0, 0.01]), np.array([0.17, 0.0, 0.01])
    frames = []
    for angle in np.linspace(0.0, 0.3, 5):  # toe lifting about the heel
        lifted = heel + (toe - heel) @ np.array(
            [[np.cos(angle), 0, np.sin(angle)], [0, 1, 0], [-np.sin(angle), 0, np.cos(angle)]]
        )
        frames.append([[lifted, heel], [lifted + [0, 0.3, 0], heel + [0.01 * len(frames), 0.3, 0]]])
    height, moves = contact.lowest_point_motion(np.array(frames))  # (T, 2 feet, 2 spheres, 3)
    assert height == pytest.approx(0.0)
    assert np.abs(moves[:, 0]).max() == pytest.approx(0.0)  # left: rolls on its heel
    assert moves[1:, 1, 0] == pytest.approx(0.01)  # right: its heel slides 1 cm a frame


def test_stance_phases_measure_slip_and_yaw_from_touchdown():
    stance = np.zeros((10, 2), bool)
    stance[2:8, 0] = True
    moves = np.zeros((10, 2, 2))
    moves[3:8, 0, 0] = [0.01, 0.02, -0.01, 0.03, -0.01]  # out to 5 cm and back
    yaw = np.zeros((10, 2))
    yaw[2:8, 0] = [0.0, 0.1, -0.2, 0.0, 0.0, 0.0]
    (phase,) = contact.stance_phases(stance, moves, yaw)
    assert (phase.side, phase.start, phase.stop) == ("left", 2, 8)
    assert phase.slip_m == pytest.approx(0.05) and phase.yaw_slip_rad == pytest.approx(0.2)
