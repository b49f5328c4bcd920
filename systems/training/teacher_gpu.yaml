# The teacher on one GPU (tools/gpu_run.sh): 4,096 envs in MuJoCo Warp on the GPU, the policy and its update on the
# GPU too; the env's observation and reward math stays on the CPU. Resumed from the committed teacher (or
# runs/teacher/latest.pt when carried): its weights, normaliser and optimizer continue; the env starts afresh (other
# num_envs). The clips are the committed ones (the motion library in out/ does not travel to a device machine).
# The rewards are systems/training/teacher.yaml's.
env:
  motions:
    - "models/motions/eight/*.npz"
    - "models/motions/eight_net/*.npz"
  num_envs: 4096
  backend: warp
  device: cuda
  # The C backend's threads when the run falls back to it (tools/gpu_run.sh mujoco): the device machine's 16 cores.
  nthread: 16
  reward_scales:
    keypoint_sigma_m: 0.10
  reward_weights:
    feet_air_time: -1.0
    feet_slip: -10.0
    feet_impact: -5.0
    torque_limit: -2.0
    self_collision: -100.0
device: cuda
torch_threads: 16
seed: 0
run_dir: runs/teacher_gpu
checkpoint_every_s: 120
