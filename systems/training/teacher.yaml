# Teacher PPO on the eight construction actions (models/motions/eight) and the shared peer box clip.
env:
  motions:
    - "models/motions/eight/*.npz"
    - "models/motions/eight_net/*.npz"
    - "../shared/data/mocap/omomo/sub3_largebox_003_g1_reference.npz"
  num_envs: 256
seed: 0
run_dir: runs/teacher
checkpoint_every_s: 180
