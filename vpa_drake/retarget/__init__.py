"""Humanoid-PoseNet part 2: human-to-G1 retargeting."""

from vpa_drake.retarget.motion import RobotMotion

__all__ = ["RobotMotion"]
