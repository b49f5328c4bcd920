# `vpa train-lifter`: the 2D -> 3D pose lifter (vpa_drake/pose/lifter_training.py: TrainLifterConfig; the
# training poses and views: models/pose/README.md). Flags on the command line (--steps, --seed, -o, --log-dir,
# --init, --own, ...) replace this file's values; `--config FILE` reads another recipe (it may refine this one:
# `base: lifter.yaml`).
#
# The committed models/pose/lifter.pt (session 6) is an ensemble of two members, each trained by this recipe from
# random weights (one stage, 40,000 steps), then averaged; its meta.members[*].config records these settings:
#   OMP_NUM_THREADS=1 vpa train-lifter                                                # member 1: this file, seed 0
#   OMP_NUM_THREADS=1 vpa train-lifter --config systems/training/lifter_seed1.yaml    # member 2: seed 1
#   vpa combine-lifters runs/lifter_v4s0/lifter.pt runs/lifter_v4s1/lifter.pt -o models/pose/lifter.pt
# Today's code leaves the clips of the motion library's held-out groups out (models/library/split.yaml), so a
# rebuild trains on fewer mocap clips than the committed file's (its meta lists them).

# Folders of mocap files, searched recursively; [] = ../shared/data/mocap and pybullet's DeepMimic clips
# (pybullet_data/data/motions), where present (as for the committed lifter).
mocap_dirs: []
out: runs/lifter_v4s0/lifter.pt
# TensorBoard logs and the resumable training state (latest.pt, every checkpoint_every steps; --resume).
log_dir: runs/lifter_v4s0
steps: 40000
batch_size: 256
# Peak of the one-cycle schedule (AdamW); fine-tuning takes a lower one (1e-4, models/pose/README.md).
learning_rate: 1.0e-3
# One seed for the sampling, the initialisation and dropout.
seed: 0
# torch CPU threads (one sampling worker beside them).
threads: 1
# The last part of every mocap clip, never trained on (the held-out batches).
validation_fraction: 0.1
# File-name patterns of whole mocap clips never trained on, scored apart (to judge a data source blind).
held_out_clips: []
checkpoint_every: 1000
lifter:
  channels: 256
  filter_widths: [3, 3, 3]
  dropout: 0.25
  fps: 30.0
cameras:
  distance_m: [2.0, 8.0]
  elevation_deg: [-10.0, 45.0]
  roll_deg: 5.0
  aim_offset_m: 0.4
  scale: [0.85, 1.15]
  bone_scale: 0.1
  limb_rotation_deg: 60.0
  limb_rotation_probability: 0.25
  static_fraction: 0.2
noise:
  std: 0.04
  level: [0.3, 1.7]
  distal_factor: 1.5
  outlier_probability: 0.04
  outlier_std: 0.3
  definition_offset_m: 0.02
mix:
  synthetic_fraction: 0.35
  action_fraction: 0.2
  moving_fraction: 0.5
  action_subjects: 3
  donors_per_clip: 200
  # Share of every batch from own_dirs (none here: unused).
  own_fraction: 0.3
# Folders of your own recordings (fine-tuning: --own), and a lifter to start from (--init; null = random weights).
own_dirs: []
init: null
