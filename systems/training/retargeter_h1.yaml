# `vpa train-retargeter --config systems/training/retargeter_h1.yaml`: the paper's retargeting network for the
# Unitree H1 (the paper's Fig. 13), the G1 recipe (retargeter.yaml) with the robot changed. The IK ground truth is
# solved for the H1 where out/robot_motions_h1 lacks a clip; the clip split is the motion library's committed one,
# as for the G1, so no held-out subject is trained on. The weights go to the H1 spec's retarget_weights.
base: retargeter.yaml
robot: h1
train:
  net:
    # D_r's outputs kept where tanh still has slope: without it the H1 network held its left elbow at the joint's
    # upper limit through the wood panel carry (IK: -0.45 rad), 168 mm from the IK on the held-out clips.
    saturation_weight: 1.0
