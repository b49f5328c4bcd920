"""Humanoid-PoseNet part 2: human-to-G1 retargeting.

Public API:
- `RobotMotion` (motion.py): the G1 reference-motion format.
- `IKRetargeter(IKConfig()).retarget(human) -> (RobotMotion, IKReport)` (ik.py): the ground truth; Newton SQP by default, the same problem as a Drake InverseKinematics program
  with SNOPT selectable (IKConfig.solver).
- `load_retargeter(path=None).retarget(human) -> RobotMotion` (network.py): the paper's network (`limb_stage=True`: + the limb stage).
- `make_targets` (targets.py; a human is resampled to the robot's rate first: `HumanMotion.resample`); `foot_metrics`, `sole_heights` (feet.py).
- `vpa_drake.sim.retargeter_system.RetargeterSystem`: the network as a Drake LeafSystem.
Heavy modules are imported on use; only RobotMotion is imported here.
"""

from vpa_drake.retarget.motion import RobotMotion

__all__ = ["RobotMotion"]
