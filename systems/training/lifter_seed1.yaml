# The committed lifter's second member (models/pose/lifter.pt, meta.members[1]): lifter.yaml with seed 1.
#   OMP_NUM_THREADS=1 vpa train-lifter --config systems/training/lifter_seed1.yaml
base: lifter.yaml
seed: 1
out: runs/lifter_v4s1/lifter.pt
log_dir: runs/lifter_v4s1
