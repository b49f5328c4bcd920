"""Planting stance feet: the body follows its feet on the ground; poses, heights and flight are untouched."""

import numpy as np

from vpa_drake.actions import make_action
from vpa_drake.pose.contacts import FOOT_POINTS, FootPlantConfig, foot_contacts, plant_feet
from vpa_drake.pose.motion import JOINT_INDEX

HIPS = JOINT_INDEX["hips"]


def _stance_slip(joints: np.ndarray, contact: np.ndarray) -> float:
    """Metres the feet move horizontally while on the ground, summed over both feet."""
    feet = np.stack(
        [joints[:, [JOINT_INDEX[n] for n in names], :2].mean(axis=1) for names in FOOT_POINTS.values()], axis=1
    )
    held = contact[1:] & contact[:-1]
    return float((np.linalg.norm(np.diff(feet, axis=0), axis=-1) * held).sum())


def test_planting_removes_a_root_drift_that_slides_the_stance_feet():
    walk = make_action("pipe_carry", seed=1, real=False)
    t = np.arange(walk.num_frames) / walk.fps
    drifting = walk.joints + np.stack([0.3 * t, 0.1 * t, 0 * t], axis=1)[:, None, :].astype(np.float32)
    contact = foot_contacts(drifting, walk.fps)
    assert 0.3 < contact.mean() < 0.9  # the stance foot of a walk, not every foot always
    planted = plant_feet(drifting, walk.fps)
    assert _stance_slip(planted, contact) < 0.1 * _stance_slip(drifting, contact)
    relative = planted - planted[:, HIPS : HIPS + 1]
    assert np.allclose(relative, drifting - drifting[:, HIPS : HIPS + 1], atol=1e-5)  # a translation only
    assert np.array_equal(planted[..., 2], drifting[..., 2])


def test_flight_keeps_its_horizontal_motion_and_off_leaves_the_motion_as_is():
    walk = make_action("pipe_carry", seed=1, real=False)
    jump = walk.joints.copy()
    flight = slice(40, 60)
    jump[flight, :, 2] += 0.3  # both feet well above the ground
    jump[flight.start :, :, 0] += 0.02 * np.arange(len(jump) - flight.start)[:, None]  # moving forward
    planted = plant_feet(jump, walk.fps)
    assert not foot_contacts(jump, walk.fps)[flight].any()
    assert np.allclose(np.diff(planted[flight, HIPS, 0]), np.diff(jump[flight, HIPS, 0]), atol=1e-6)
    assert plant_feet(jump, walk.fps, FootPlantConfig(enabled=False)) is jump
