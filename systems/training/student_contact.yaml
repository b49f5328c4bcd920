# The deployable student under MuJoCo's stiffer contact (mujoco.contact_time_constant_s 0.01, issue #23): DAgger
# from the teacher of teacher_contact.yaml on the eight actions alone, starting from the committed student's weights,
# with s7's randomisation (that of the teacher it learns from); twice s7's length (at 510 iterations, 3.1 M samples,
# `vpa demo` passed 4 / 8 where the teacher passes 8 / 8; at 1,020, 7 / 8).
#   vpa train student --config systems/training/student_contact.yaml
base: student.yaml
env:
  library: ""
  randomization:
    friction: [0.5, 1.25]
    motor_strength: [1.0, 1.0]
    hand_payload_kg: [0.0, 0.0]
    latency_s: [0.0, 0.0]
    obs_noise: 0.0
distill:
  teacher_checkpoint: runs/teacher_contact/latest.pt
max_iterations: 1020
run_dir: runs/student_contact
