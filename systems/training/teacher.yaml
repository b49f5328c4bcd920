# Teacher PPO on the eight construction actions (models/motions/eight) and the shared peer box clip.
env:
  motions:
    - "models/motions/eight/*.npz"
    - "models/motions/eight_net/*.npz"
    - "../shared/data/mocap/omomo/sub3_largebox_003_g1_reference.npz"
  # 1024 (was 256 to iteration 7,201): per-op overheads amortise over 4x the rows (bench/bench_rl_env.py).
  num_envs: 1024
  # Fine-tuned from iteration 2956 with a tighter global keypoint kernel (was 0.15 m): the policy trailed the
  # reference by 0.1-0.15 m on the walking carries.
  reward_scales:
    keypoint_sigma_m: 0.10
  # Fine-tuned from iteration 5,162 (session 3) with stronger feet terms (the paper's: air time -0.81, slip
  # -0.002): the feet slid 4-5 m per walking-carry clip in MuJoCo (2 m in Drake) and shuffled.
  reward_weights:
    feet_air_time: -3.0
    feet_slip: -0.5
seed: 0
run_dir: runs/teacher
checkpoint_every_s: 180
