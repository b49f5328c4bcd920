"""`RobotMotionSource`: plays a RobotMotion into a diagram at the control rate."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, Context, DiagramBuilder, DiscreteValues, EventStatus, LeafSystem

from vpa_drake import robot
from vpa_drake.retarget.motion import RobotMotion


def sample_frame(motion: RobotMotion, time_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(qpos, qvel, keypoints) of `motion` at `time_s`, linearly interpolated, held after the end."""
    position = min(max(time_s * motion.fps, 0.0), motion.num_frames - 1.0)
    lo = int(np.floor(position))
    hi = min(lo + 1, motion.num_frames - 1)
    w = position - lo
    qpos = (1 - w) * motion.qpos[lo] + w * motion.qpos[hi]
    quat = qpos[robot.QPOS_ROOT_QUAT]
    qpos[robot.QPOS_ROOT_QUAT] = quat / np.linalg.norm(quat)
    qvel = (1 - w) * motion.qvel[lo] + w * motion.qvel[hi]
    keypoints = (1 - w) * motion.keypoints[lo] + w * motion.keypoints[hi]
    return qpos, qvel, keypoints


class RobotMotionSource(LeafSystem):
    """Outputs the reference frame of a RobotMotion `lookahead_s` ahead of the current time.

    The default lookahead is one control period: a controller updating at time t reads the frame its action
    aims at (t + period), as in the training env. Like a TrajectorySource, the outputs are functions of time,
    so a controller's discrete update at t sees the frame for t (not the previous tick's).
    Output ports: `reference_qpos` (30, robot.QPOS_NAMES), `reference_qvel` (29, MuJoCo convention),
    `reference_keypoints` (14*3, robot.KEYPOINT_NAMES, flattened xyz).
    """

    def __init__(self, motion: RobotMotion, lookahead_s: float = robot.CONTROL_PERIOD_S):
        super().__init__()
        self._motion = motion
        self._lookahead_s = lookahead_s
        for name, size, part in (
            ("reference_qpos", len(robot.QPOS_NAMES), 0),
            ("reference_qvel", 6 + robot.NUM_JOINTS, 1),
            ("reference_keypoints", 3 * len(robot.KEYPOINT_NAMES), 2),
        ):
            self.DeclareVectorOutputPort(name, size, self._calc(part), prerequisites_of_calc={self.time_ticket()})

    @property
    def motion(self) -> RobotMotion:
        """The motion being played."""
        return self._motion

    def _calc(self, part: int):
        def calc(context: Context, output: BasicVector) -> None:
            frame = sample_frame(self._motion, context.get_time() + self._lookahead_s)
            output.SetFromVector(np.ravel(frame[part]))

        return calc


class ReferencePDController(LeafSystem):
    """The no-policy baseline: PD straight onto the reference joints (what a zero policy output gives).

    Input port `reference_qpos`; output `desired_state` (23 reference joint positions, 23 zero velocities).
    """

    def __init__(self, period: float = robot.CONTROL_PERIOD_S):
        super().__init__()
        self._qpos_input = self.DeclareVectorInputPort("reference_qpos", len(robot.QPOS_NAMES))
        default = np.concatenate([robot.as_vector(robot.DEFAULT_POSE), np.zeros(robot.NUM_JOINTS)])
        self._desired = self.DeclareDiscreteState(default)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("desired_state", self._desired)

    def _update(self, context: Context, state: DiscreteValues) -> EventStatus:
        qpos = self._qpos_input.Eval(context)
        state.set_value(self._desired, np.concatenate([qpos[robot.QPOS_JOINTS], np.zeros(robot.NUM_JOINTS)]))
        return EventStatus.Succeeded()


def AddRobotMotionSource(builder: DiagramBuilder, motion: RobotMotion) -> RobotMotionSource:
    """Add a RobotMotionSource named `motion_source`."""
    return builder.AddNamedSystem("motion_source", RobotMotionSource(motion))
