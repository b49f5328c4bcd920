# Teacher PPO on the eight construction actions (models/motions/eight) and the shared peer box clip.
env:
  motions:
    - "models/motions/eight/*.npz"
    - "models/motions/eight_net/*.npz"
    - "../shared/data/mocap/omomo/sub3_largebox_003_g1_reference.npz"
  num_envs: 256
  # Fine-tuned from iteration 2956 with a tighter global keypoint kernel (was 0.15 m): the policy trailed the
  # reference by 0.1-0.15 m on the walking carries.
  reward_scales:
    keypoint_sigma_m: 0.10
seed: 0
run_dir: runs/teacher
checkpoint_every_s: 180
