# `vpa train-retargeter`: the paper's retargeting network on (human, Drake-IK robot) pose pairs
# (vpa_drake/retarget/train.py: TrainRecipe; models/retarget/README.md). Flags on the command line (--steps, --seed,
# --robot, --output, --run, --cv-steps, ...) replace this file's values; `--config FILE` reads another recipe (it may
# refine this one: `base: retargeter.yaml`).
#
# The committed models/retarget/retarget_net.pt (session 15) is this recipe: one stage of 12,000 steps from random
# weights, no cross-validation or ablation runs. Its retarget_net.json records `config` (= `train` below) and the
# clips; the checkpoint its seed, steps and the clip split (the motion library's, models/library/split.yaml).
#   vpa train-retargeter        # writes models/retarget/retarget_net.pt and retarget_net.json

robot: g1
# IK ground truth cache (vpa retarget-all; missing clips are solved and cached): null = out/robot_motions.
motions: null
# Shared mocap folder: null = ../shared/data/mocap where present (pybullet's DeepMimic clips are always added).
mocap: null
# The eight construction actions and 3 sampled bodies per action (vpa_drake.actions), seeded by train.seed.
suite: eight
trial_subjects: 3
# TensorBoard logs and checkpoints: null = runs/retarget; the weights: null = models/retarget/retarget_net.pt.
run: null
output: null
# Extra runs (BENCHMARKS.md's figures): 5-fold cross-validation steps per fold, ablation variants' steps; 0 = none.
cv_steps: 0
ablation_steps: 0
train:
  steps: 12000
  batch: 256
  # Adam, cosine-decayed to lr / 20.
  lr: 3.0e-3
  # Seeds initialisation, batches and triplets, and the suite, its trials and the cross-validation folds.
  seed: 0
  eval_every: 250
  checkpoint_every: 500
  threads: 1
  net:
    latent_dim: 64
    hidden: 128
    layers: 8
    margin: 0.3
    normalise_latent: true
    length_unit_m: 0.1
    joint_weight: 0.1
    paired_reconstruction: true
    paired_robot_prob: 0.5
    max_tilt_rad: 1.0
    # Eq. 5: total = triplet * L1 + reconstruction * L2 + latent * L3.
    weights: {triplet: 9.3, reconstruction: 4.7, latent: 1.0}
    # The inference-time limb stage: none by default (`vpa retarget --limb-stage` adds legs and arms).
    limb_stage: {limbs: [], iterations: 2, damping: 1.0e-4}
