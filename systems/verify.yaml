# The default verification gate (vpa_drake/gate.py, `Gate`). A run passes in a simulator when it does not fall,
# its tracking does not break down (mean keypoint deviation over 0.5 m) and every figure below is within its bound.
# `vpa verify|run|demo --gate FILE` takes another file of these keys; an unknown key or a wrong type is an error.

# Poor tracking: mean global keypoint error over the run (mm). The paper's mean is 82.45 mm over its eight
# actions, ExBody2's 87.48; a run 1.5x the paper's mean does not do the motion it was given.
max_mpjpe_mm: 120.0

# Foot skating: horizontal slip of a loaded sole's centre during one stance, from where it touched down (mm).
# A flat-footed robot that rolls over heel or toe moves its sole centre by 1-2 cm without slipping; 30 mm at the
# 95th percentile leaves that and catches a skate. No stance may slide more than 80 mm (a third of a foot length).
max_stance_slip_mm_p95: 30.0
max_stance_slip_mm: 80.0

# Stomping: the largest normal force within 0.1 s of a touchdown, in body weights, 99th percentile. Walking loads a
# foot with 1.1-1.5 body weights and brisk walking up to about 2 (human gait data, and the G1 in simulation); 3 is
# an impact a real robot's feet and gearboxes should not see every step.
max_touchdown_peak_body_weights_p99: 3.0

# Torque saturation: the largest share of the run that any actuator spends at its effort limit. A controller that
# relies on clamped torques has no authority left for a disturbance; 5 % allows brief peaks.
max_torque_saturation_fraction: 0.05

# Self-collision: time (s) an arm (upper arm or forearm) spends deeper than self_collision_depth_m (m) in the trunk,
# head or legs. The primitive capsules and boxes are fitted to the meshes within about a centimetre, so an arm
# resting against the body touches them by a few millimetres; deeper is through the robot.
max_self_collision_s: 0.0
self_collision_depth_m: 0.01
