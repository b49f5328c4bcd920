# How `vpa learn` adapts a policy to one new clip (vpa_drake/learn.py, `LearnConfig`). `vpa learn --learn-config FILE`
# takes another file of these keys; an unknown key or a wrong type is an error.

# Wall time of the adaptation (training rounds and their verification in Drake), minutes; --budget-min overrides.
# The first verification (pose, retargeting, the base policy on the clip and the eight actions) comes before it.
budget_min: 20.0

# A round: teacher PPO for teacher_s, DAgger of the student from that teacher for student_s (seconds of wall time),
# then the student is verified in Drake. 2.5 + 1 min: the clip's verdict every ~4 minutes, and the student stays one
# round behind its teacher (the committed student was re-distilled from its predecessor's weights after 28 M teacher
# samples in 8 min, models/policy/README.md; a round's teacher moves ~1 M samples, so a minute of DAgger from the last
# round's student follows it).
teacher_s: 150.0
student_s: 60.0
# A round that would get less than this share of a full one is not started: the budget is spent.
min_round_fraction: 0.25

# Episode starts: this share on the clip being learned (its failing stretches first, env.sampling), the rest on a
# replay of what the base policy knew. With a motion library (the one the base's teacher trained on, or --library), its
# train split joins the replay and the `replay` clips keep `replay_share` of the starts (else they have all the rest).
clip_share: 0.5
replay_share: 0.25
replay:
  - "models/motions/eight/*.npz"
  - "models/motions/eight_net/*.npz"

# The teacher fine-tunes under the env (rewards, domain randomisation, physics) and PPO settings its own checkpoint
# records, so it keeps the objective it was trained for; the student's distillation settings are this recipe's (under
# systems/). Their clips, envs and run folders are replaced by the ones above and below.
student_recipe: training/student.yaml
# Reward weights that replace the checkpoint's in the teacher's fine-tune (names of rl.config.RewardWeights; the rest
# stay the checkpoint's). The landing-speed and impact terms at 3x t9's (-2, -1): under t9's own weights the video walk
# learned to track (150 -> 82 mm) but stomped (touchdown p99 3.17 body weights, the gate's 3.0); with these it passed
# in the second round (touchdown p99 2.89, 94 mm; BENCHMARKS.md).
teacher_reward_weights:
  feet_landing: -6.0
  feet_impact: -3.0
teacher_envs: 1024
student_envs: 256

# The regression set, verified in Drake whenever the clip passes: the adapted student must still pass at least
# regression_min_passes of it (the issue's 7 of the eight actions), or, where the base policy passes fewer, as many as
# the base did.
regression:
  - "models/motions/eight/*.npz"
regression_min_passes: 7

seed: 0
