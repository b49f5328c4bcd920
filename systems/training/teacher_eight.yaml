# The deployable teacher: the committed recipe (teacher.yaml's terms) on the eight construction actions alone, so
# that the committed policy passes the verification gate (systems/verify.yaml) on them (issue #23).
# Stage 7, resumed from stage 4's checkpoint (iteration 8,344, 72.3 M samples: 8/8 in MuJoCo at 28.6 mm; its
# student passed 6/8 of the gate in Drake: over_shoulder_carry's arm in the torso, wheelbarrow_dragging's longest
# stance slide). The generalist (teacher.yaml's stage 6) tracks the eight at 27-113 mm, so it is not the start.
#   git show 6f00714:models/policy/checkpoints/teacher_latest.pt > runs/teacher_eight/latest.pt
#   vpa train teacher --config systems/training/teacher_eight.yaml --resume
base: teacher.yaml
env:
  library: ""
run_dir: runs/teacher_eight
