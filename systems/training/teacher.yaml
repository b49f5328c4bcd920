# Teacher PPO: the committed recipe's rewards on the eight construction actions (models/motions/eight, and as the
# network retargets them) and the motion library's train split (`vpa library build --output out/library`: shared
# mocap of the train subjects, DeepMimic clips, the catalogue with 4 seeds, mirrored and at 0.8x/1.2x): the
# generalist. Starts drawn toward recent failures (env.sampling); payload, motor strength, latency and observation
# noise in the domain randomisation (env.randomization's defaults). teacher_eight.yaml refines this file for the
# deployable teacher (the eight actions alone). Every stage that made the committed policies, with its commit and
# the commands that replay it: systems/training/stages.yaml (`vpa train stages`).
# The gate's terms (systems/verify.yaml; contact is the loaded-foot rule of vpa_drake/contact.py, against the
# reference's stance): slip -10 (the feet slid 55-120 mm per stance in MuJoCo, 26-41 mm in Drake, against the gate's
# 30 mm), touchdown impact above 2 body weights -5, torque above 90 % of the effort limit -2, arms in the trunk -100
# (the over-shoulder carry pressed an arm 2 cm into the torso), air time -1 (was -3: the references' feet leave the
# ground about 60 ms before the other foot lands, which a walking robot should not copy), feet landing -10 (the
# generalist stopped sliding, stance slip p95 3-9 mm in Drake, but stomped: touchdown p99 3.2-3.4 body weights in
# Drake; MuJoCo's figure then read under 1.2 only because its run log kept the last period's force for every sample,
# fixed since).
env:
  motions:
    - "models/motions/eight/*.npz"
    - "models/motions/eight_net/*.npz"
  library: out/library
  # 1024 (was 256 to iteration 7,201): per-op overheads amortise over 4x the rows (bench/bench_rl_env.py).
  num_envs: 1024
  reward_scales:
    keypoint_sigma_m: 0.10
  reward_weights:
    feet_air_time: -1.0
    feet_slip: -10.0
    feet_impact: -5.0
    feet_landing: -10.0
    torque_limit: -2.0
    self_collision: -100.0
seed: 0
run_dir: runs/teacher
checkpoint_every_s: 180
