# Teacher PPO on the eight construction actions (models/motions/eight, and as the network retargets them) and the
# shared peer box clip. The committed teacher's stages (each resumed from the one before, `--resume`):
#   1. iterations 0-2,508: this file's clips, the paper's weights and scales, 256 envs.
#   2. 2,508-2,956: reference keypoints relative to the robot's own root in the observations; keypoint kernel 0.15 m.
#   3. 2,956-5,162: keypoint kernel 0.10 m (reward_scales.keypoint_sigma_m).
#   4. 5,162-8,344: feet air time -3, slip -0.5; 1024 envs from iteration 7,201.
#   5. from 8,344 (this file): the verification gate's terms (systems/verify.yaml). Contact is the loaded-foot rule
#      (vpa_drake/contact.py) against the reference's stance; slip -10 (the feet slid 55-120 mm per stance in MuJoCo,
#      26-41 mm in Drake, against the gate's 30 mm), touchdown impact above 2 body weights -5, torque above 90 % of
#      the effort limit -2, arms in the trunk -100 (the over-shoulder carry pressed an arm 2 cm into the torso);
#      air time -1 (was -3): the references' feet leave the ground about 60 ms before the other foot lands, which a
#      walking robot should not copy. Iterations 8,344-8,8xx on this file's eight actions and the peer box clip.
#   6. the generalist (this file): the motion library's train split (`vpa library build --output out/library`:
#      shared mocap of the train subjects, DeepMimic clips, the catalogue with 4 seeds, mirrored and at 0.8x/1.2x)
#      beside the eight actions; the peer box clip left out (its source, OMOMO's subject 3, is held out); starts
#      drawn toward recent failures (env.sampling); payload, motor strength, latency and observation noise in the
#      domain randomisation (env.randomization's defaults). From iteration 9,030 with the landing-speed term (feet
#      landing -10): the generalist stopped sliding (stance slip p95 3-9 mm in Drake on the eight) but stomped
#      (touchdown p99 3.2-3.4 body weights in Drake, where MuJoCo's soft contact read under 1.2).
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
