# Sagittal joint angles of normal walking over one gait cycle (0 = heel strike of this leg), in degrees:
#   hip   = thigh flexion from the vertical (pelvis held level), + flexion
#   knee  = knee flexion, + flexion
#   ankle = dorsiflexion of the foot from perpendicular to the shank, + dorsiflexion
# angle(p) = a0 + sum_n a_n cos(2 pi n p) + b_n sin(2 pi n p),  n = 1..6.
# Coefficients are a least-squares fit (written down once, project-authored) to key points read by eye
# from the mean normative curves at natural cadence in D. A. Winter, "The Biomechanics and Motor Control of
# Human Gait: Normal, Elderly and Pathological", 2nd ed., Univ. of Waterloo Press (1991), ch. 2, and
# J. Perry & J. M. Burnfield, "Gait Analysis: Normal and Pathological Function", 2nd ed. (2010), ch. 4-6
# (thigh 22 deg flexed at heel strike, 14 deg extended at 50 %, 25 deg at 87 %; knee 17 deg loading peak at
# 12 %, 60 deg swing peak at 73 %; ankle -5 deg at 5 %, +11 deg at 45 %, -16 deg at 63 %). Fit error < 1 deg.
# Stance lasts 62 % of the cycle (toe-off), double support 0-12 % and 50-62 % (Perry & Burnfield, ch. 1).
curves:
  hip:
    a0: 7.87
    a: [18.42, -3.48, -0.15, -0.50, -0.28, 0.03]
    b: [-2.62, -1.80, 0.93, -0.02, 0.31, 0.03]
  knee:
    a0: 22.60
    a: [-2.11, -13.16, -1.45, -1.72, -0.51, -0.20]
    b: [-21.69, 6.24, 3.43, 0.87, 0.40, 0.09]
  ankle:
    a0: 0.56
    a: [-0.74, 0.39, -2.79, 2.08, -0.40, 0.35]
    b: [5.62, -7.02, 1.20, -1.17, -0.78, -0.04]
toe_off: 0.62
loading_end: 0.12
pre_swing_start: 0.50
# Natural cadence: about 105-115 steps/min (Winter 1991), i.e. 0.92 strides/s.
natural_stride_hz: 0.92
# Upright stance and the deepest squat of the `cycle` signal; ankle = knee - hip keeps the foot flat.
stand: {hip: 3.0, knee: 5.0, ankle: 2.0}
squat: {hip: 80.0, knee: 105.0, ankle: 25.0}
# Pelvis sway toward the stance foot (fraction of height) and half the step width between ankle centres.
sway: 0.012
half_step_width: 0.03
