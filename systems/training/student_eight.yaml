# The deployable student: DAgger from the deployable teacher (teacher_eight.yaml) on the eight actions alone,
# starting from the committed student's weights (stage s8 in stages.yaml).
base: student.yaml
env:
  library: ""
distill:
  teacher_checkpoint: runs/teacher_eight/latest.pt
run_dir: runs/student_eight
