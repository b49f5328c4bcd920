# DAgger student distilled from the teacher on the same clips: the student acts, the teacher labels.
env:
  motions:
    - "models/motions/eight/*.npz"
    - "models/motions/eight_net/*.npz"
    - "../shared/data/mocap/omomo/sub3_largebox_003_g1_reference.npz"
  num_envs: 256
distill:
  teacher_checkpoint: runs/teacher/latest.pt
  # Start from the committed student (then keep distilling from the current teacher).
  student_init: models/policy/checkpoints/student_latest.pt
seed: 0
run_dir: runs/student
checkpoint_every_s: 180
