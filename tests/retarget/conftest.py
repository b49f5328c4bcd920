"""A short real human motion (the action suite's walk-and-carry, generated in the repo, no shared data)."""

import pytest

from vpa_drake.actions import make_action
from vpa_drake.pose.motion import HumanMotion


@pytest.fixture(scope="session")
def walk() -> HumanMotion:
    """0.6 s of `concrete_block_carry` at 50 fps."""
    motion = make_action("concrete_block_carry", 0).resample(50.0)
    return HumanMotion(motion.joints[:30], motion.fps, motion.confidence[:30], "test walk")
