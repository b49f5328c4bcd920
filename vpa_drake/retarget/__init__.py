"""Humanoid-PoseNet part 2: human-to-robot retargeting (the G1 by default; any robot of vpa_drake.robots).

Public API:
- `RobotMotion` (motion.py): the reference-motion format (its `robot` says whose).
- `IKRetargeter(IKConfig(), spec=G1).retarget(human) -> (RobotMotion, IKReport)` (ik.py): the ground truth; Newton
  SQP by default, the same problem as a Drake InverseKinematics program with SNOPT selectable (IKConfig.solver).
- `load_retargeter(path=None, robot=None).retarget(human) -> RobotMotion` (network.py): the paper's network, trained
  per robot (`limb_stage=True`: + the limb stage).
- `make_targets` (targets.py; a human is resampled to the robot's rate first: `HumanMotion.resample`);
  `foot_metrics`, `sole_heights` (feet.py).
- `vpa_drake.sim.retargeter_system.RetargeterSystem`: the network as a Drake LeafSystem.
Heavy modules are imported on use; only RobotMotion is imported here.
"""

from vpa_drake.retarget.motion import RobotMotion

__all__ = ["RobotMotion"]
