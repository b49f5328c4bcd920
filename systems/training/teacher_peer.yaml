# Teacher PPO on the shared peer clip (box pick-up/carry/put-down), until the eight actions land.
env:
  motions: ["../shared/data/mocap/omomo/sub3_largebox_003_g1_reference.npz"]
  num_envs: 256
seed: 0
run_dir: runs/teacher
checkpoint_every_s: 180
