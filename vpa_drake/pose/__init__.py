"""Humanoid-PoseNet part 1: human motion from video and mocap, in the paper's 21-joint skeleton."""

from vpa_drake.pose.motion import HUMAN_JOINTS, HumanMotion

__all__ = ["HUMAN_JOINTS", "HumanMotion"]
