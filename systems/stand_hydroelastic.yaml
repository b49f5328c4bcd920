# Stand scenario, hydroelastic feet: the G1 drops 2 cm onto its feet and holds the default pose under the paper's PD gains.
time_step: 0.002
contact_model: hydroelastic_feet
friction: 1.0
kp_scale: 1.0
kd_scale: 1.0
duration_s: 10.0
drop_height_m: 0.01
random_seed: 0
output_dir: out/stand_hydroelastic
record_meshcat: true
recording_fps: 30.0
mujoco:
  time_step: 0.005
