# The deployable teacher under MuJoCo's stiffer contact (mujoco.contact_time_constant_s 0.01, issue #23): t5's own
# objective (models/policy/README.md) on the eight construction actions as the IK and the network retarget them, with
# the gate's terms (systems/verify.yaml) at a fifth of teacher.yaml's, so tracking is not traded for feet that stand
# still behind the reference (t7's outcome at full weight). No held-out file: the peer box clip that t5 saw is a
# held-out source since the split (models/library/split.yaml) and is left out here. The slip term is -4 since t10
# (from t9's 8,843; at -2 t9's walking carries slid 31-52 mm at the 95th percentile in MuJoCo against the gate's 30).
#   cp models/policy/checkpoints/teacher_latest.pt runs/teacher_contact/latest.pt   # the stage it resumes
#   vpa train teacher --config systems/training/teacher_contact.yaml --resume
base: teacher.yaml
env:
  motions:
    - "models/motions/eight/*.npz"
    - "models/motions/eight_net/*.npz"
  library: ""
  randomization:
    friction: [0.5, 1.25]
    motor_strength: [1.0, 1.0]
    hand_payload_kg: [0.0, 0.0]
    latency_s: [0.0, 0.0]
    obs_noise: 0.0
  reward_weights:
    feet_air_time: -1.0
    feet_slip: -4.0
    feet_impact: -1.0
    feet_landing: -2.0
    torque_limit: -0.4
    self_collision: -20.0
max_iterations: 9400
run_dir: runs/teacher_contact
