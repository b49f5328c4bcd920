# The deployable teacher: the committed recipe (teacher.yaml's terms) on the eight construction actions alone, so
# that the committed policy passes the verification gate (systems/verify.yaml) on them (issue #23).
# Stage t7 (stages.yaml), resumed from t5's checkpoint (iteration 8,344, 72.3 M samples: 8/8 in MuJoCo at 28.6 mm;
# under the gate 6/8 in Drake, 1/8 in MuJoCo: over_shoulder_carry's arm in the trunk, wheelbarrow_dragging's
# stances sliding 34 mm at p95 in Drake and 24-140 mm in MuJoCo). The generalist (teacher.yaml's t6) tracks the
# eight at 27-113 mm, so it is not the start.
#   git show 6f00714:models/policy/checkpoints/teacher_latest.pt > runs/teacher_eight/latest.pt
#   vpa train teacher --config systems/training/teacher_eight.yaml --resume
# Iterations 8,344-8,666 ran teacher.yaml's weights unchanged: 7/8 in Drake at 8,652 (the arm 0.02 s in the trunk),
# but tracking fell from 18-43 to 36-108 mm global (root-relative 16-29 to 29-45): the feet terms made it shuffle
# behind the reference. From 8,666 the feet terms are lighter and keypoint tracking heavier (below).
base: teacher.yaml
env:
  library: ""
  reward_weights:
    keypoint_tracking: 6.0
    feet_slip: -4.0
    feet_landing: -4.0
run_dir: runs/teacher_eight
