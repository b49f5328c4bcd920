# DAgger student distilled from the teacher on the same clips: the student acts, the teacher labels.
# Stage 6 (the generalist): the motion library's train split beside the eight actions, as the teacher's stage 6;
# the peer box clip left out (its source is held out). Starts from the committed student (distill.student_init).
env:
  motions:
    - "models/motions/eight/*.npz"
    - "models/motions/eight_net/*.npz"
  library: out/library
  num_envs: 256
distill:
  teacher_checkpoint: runs/teacher/latest.pt
  # Start from the committed student (then keep distilling from the current teacher).
  student_init: models/policy/checkpoints/student_latest.pt
seed: 0
run_dir: runs/student
checkpoint_every_s: 180
