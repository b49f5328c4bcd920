<mujoco model="g1_23dof">
  <!-- Written by tools/make_robot_model.py from the Unitree G1 29-DoF description (Apache-2.0, via holosoma); wrists locked; primitive geometry. Do not edit by hand. -->
  <compiler angle="radian" autolimits="true" />
  <worldbody>
    <body name="pelvis" pos="0 0 0.78422">
      <inertial pos="0 0 -0.0760101707" mass="3.815" fullinertia="0.0105607774 0.00932065906 0.00791860167 0 2.10001288e-06 0" />
      <freejoint name="floating_base" />
      <geom type="box" pos="0 0 -0.06" size="0.07 0.11 0.06" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
      <geom name="pelvis_collision" type="box" pos="0 0 -0.06" size="0.06 0.1 0.05" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
      <body name="left_hip_pitch_link" pos="0 0.064452 -0.1027">
        <inertial pos="0.002741 0.047791 -0.02606" mass="1.35" fullinertia="0.00181100487 0.00141930299 0.00128120214 3.68000839e-05 -3.44002e-05 0.000171000371" />
        <joint name="left_hip_pitch_joint" axis="0 1 0" range="-2.5307 2.8798" armature="0.01017752" />
        <geom type="capsule" fromto="0 0 0 0 0.052 -0.030465" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
        <body name="left_hip_roll_link" pos="0 0.052 -0.030465" quat="0.996178686 0 -0.0873385724 0">
          <inertial pos="0.029812 -0.001045 -0.087934" mass="1.52" fullinertia="0.00237730017 0.00241229823 0.0016595016 -3.80016636e-06 -0.00039079999 1.84000462e-05" />
          <joint name="left_hip_roll_joint" axis="1 0 0" range="-0.5236 2.9671" armature="0.025101925" />
          <geom type="capsule" fromto="0 0 0 0.025001 0 -0.12412" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
          <body name="left_hip_yaw_link" pos="0.025001 0 -0.12412">
            <inertial pos="-0.057709 -0.010981 -0.15078" mass="1.702" fullinertia="0.00577739711 0.0076124014 0.00314900149 -0.000541101155 -0.00239480377 -0.00070720225" />
            <joint name="left_hip_yaw_joint" axis="0 0 1" range="-2.7576 2.7576" armature="0.01017752" />
            <geom type="capsule" fromto="0 0 0 -0.078273 0.0021489 -0.17734" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
            <geom name="left_hip_yaw_link_collision" type="capsule" fromto="0 0 0 -0.078273 0.0021489 -0.17734" size="0.027" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
            <body name="left_knee_link" pos="-0.078273 0.0021489 -0.17734" quat="0.996178686 0 0.0873385724 0">
              <inertial pos="0.00540108801 0.00392338718 -0.12237168" mass="1.952" fullinertia="0.0118333895 0.0117816677 0.00151970135 4.7783949e-05 -6.21053224e-05 -0.00072709749" />
              <joint name="left_knee_joint" axis="0 1 0" range="-0.087267 2.8798" armature="0.025101925" />
              <geom type="capsule" fromto="0 0 0 0 -9.4445e-05 -0.30001" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
              <geom name="left_knee_link_collision" type="capsule" fromto="0 0 0 0 -9.4445e-05 -0.30001" size="0.027" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
              <body name="left_ankle_pitch_link" pos="0 -9.4445e-05 -0.30001">
                <inertial pos="-0.007269 0 0.011137" mass="0.074" fullinertia="8.39999715e-06 1.89e-05 1.26000028e-05 0 -2.89999453e-06 0" />
                <joint name="left_ankle_pitch_joint" axis="0 1 0" range="-0.87267 0.5236" armature="0.00721945" />
                <body name="left_ankle_roll_link" pos="0 0 -0.017558">
                  <inertial pos="0.0269822861 0 -0.0166446345" mass="0.618" fullinertia="0.000232013358 0.00170291368 0.00175779712 1.99999858e-07 9.30400436e-05 -9.99962921e-08" />
                  <joint name="left_ankle_roll_joint" axis="1 0 0" range="-0.2618 0.2618" armature="0.00721945" />
                  <geom type="box" pos="0.035 0 -0.020000000000000004" size="0.1 0.04 0.015" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                  <geom name="left_foot_contact_0" type="sphere" pos="0.12 0.03 -0.025" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                  <geom name="left_foot_contact_1" type="sphere" pos="0.12 -0.03 -0.025" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                  <geom name="left_foot_contact_2" type="sphere" pos="-0.05 0.025 -0.025" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                  <geom name="left_foot_contact_3" type="sphere" pos="-0.05 -0.025 -0.025" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_pitch_link" pos="0 -0.064452 -0.1027">
        <inertial pos="0.002741 -0.047791 -0.02606" mass="1.35" fullinertia="0.00181100487 0.00141930299 0.00128120214 -3.68000839e-05 -3.44002e-05 -0.000171000371" />
        <joint name="right_hip_pitch_joint" axis="0 1 0" range="-2.5307 2.8798" armature="0.01017752" />
        <geom type="capsule" fromto="0 0 0 0 -0.052 -0.030465" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
        <body name="right_hip_roll_link" pos="0 -0.052 -0.030465" quat="0.996178686 0 -0.0873385724 0">
          <inertial pos="0.029812 0.001045 -0.087934" mass="1.52" fullinertia="0.00237730017 0.00241229823 0.0016595016 3.80016636e-06 -0.00039079999 -1.84000462e-05" />
          <joint name="right_hip_roll_joint" axis="1 0 0" range="-2.9671 0.5236" armature="0.025101925" />
          <geom type="capsule" fromto="0 0 0 0.025001 0 -0.12412" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
          <body name="right_hip_yaw_link" pos="0.025001 0 -0.12412">
            <inertial pos="-0.057709 0.010981 -0.15078" mass="1.702" fullinertia="0.00577739711 0.0076124014 0.00314900149 0.000541101155 -0.00239480377 0.00070720225" />
            <joint name="right_hip_yaw_joint" axis="0 0 1" range="-2.7576 2.7576" armature="0.01017752" />
            <geom type="capsule" fromto="0 0 0 -0.078273 -0.0021489 -0.17734" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
            <geom name="right_hip_yaw_link_collision" type="capsule" fromto="0 0 0 -0.078273 -0.0021489 -0.17734" size="0.027" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
            <body name="right_knee_link" pos="-0.078273 -0.0021489 -0.17734" quat="0.996178686 0 0.0873385724 0">
              <inertial pos="0.00540108801 -0.00392338718 -0.12237168" mass="1.952" fullinertia="0.0118333854 0.0117816639 0.00151969928 -4.77499124e-05 2.76988072e-05 0.000727096989" />
              <joint name="right_knee_joint" axis="0 1 0" range="-0.087267 2.8798" armature="0.025101925" />
              <geom type="capsule" fromto="0 0 0 0 9.4445e-05 -0.30001" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
              <geom name="right_knee_link_collision" type="capsule" fromto="0 0 0 0 9.4445e-05 -0.30001" size="0.027" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
              <body name="right_ankle_pitch_link" pos="0 9.4445e-05 -0.30001">
                <inertial pos="-0.007269 0 0.011137" mass="0.074" fullinertia="8.39999715e-06 1.89e-05 1.26000028e-05 0 -2.89999453e-06 0" />
                <joint name="right_ankle_pitch_joint" axis="0 1 0" range="-0.87267 0.5236" armature="0.00721945" />
                <body name="right_ankle_roll_link" pos="0 0 -0.017558">
                  <inertial pos="0.0269822861 0 -0.0166446345" mass="0.618" fullinertia="0.000232013358 0.00170291368 0.00175779712 -2.00000709e-07 9.30400436e-05 9.99927914e-08" />
                  <joint name="right_ankle_roll_joint" axis="1 0 0" range="-0.2618 0.2618" armature="0.00721945" />
                  <geom type="box" pos="0.035 0 -0.020000000000000004" size="0.1 0.04 0.015" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                  <geom name="right_foot_contact_0" type="sphere" pos="0.12 0.03 -0.025" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                  <geom name="right_foot_contact_1" type="sphere" pos="0.12 -0.03 -0.025" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                  <geom name="right_foot_contact_2" type="sphere" pos="-0.05 0.025 -0.025" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                  <geom name="right_foot_contact_3" type="sphere" pos="-0.05 -0.025 -0.025" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="waist_yaw_link" pos="0 0 0">
        <inertial pos="0.003964 0 0.018769" mass="0.244" fullinertia="9.95869926e-05 0.000124110324 0.000155859583 -1.83301564e-06 -1.26168341e-05 -1.18006358e-07" />
        <joint name="waist_yaw_joint" axis="0 0 1" range="-2.618 2.618" armature="0.01017752" />
        <body name="waist_roll_link" pos="-0.0039635 0 0.035">
          <inertial pos="0 -0.000236 0.010111" mass="0.047" fullinertia="7.515e-06 6.39800002e-06 3.98799998e-06 0 0 9.90002069e-08" />
          <joint name="waist_roll_joint" axis="1 0 0" range="-0.52 0.52" armature="0.00721945" />
          <body name="torso_link" pos="0 0 0.019">
            <inertial pos="0.00270101151 0.000679693199 0.179785647" mass="9.601" fullinertia="0.124139031 0.112086249 0.0326313475 -9.18464388e-05 -0.00201239327 -0.000794184797" />
            <joint name="waist_pitch_joint" axis="0 1 0" range="-0.52 0.52" armature="0.00721945" />
            <geom type="box" pos="0 0 0.16" size="0.07 0.1 0.12" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
            <geom type="sphere" pos="0.0 0 0.42" size="0.07" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
            <geom name="torso_collision" type="box" pos="0 0 0.16" size="0.06 0.09 0.11" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
            <geom name="head_collision" type="sphere" pos="0.0 0 0.42" size="0.06" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
            <body name="left_shoulder_pitch_link" pos="0.0039563 0.10022 0.23778" quat="0.99026414 0.13920102 1.38722018e-05 -9.86868139e-05">
              <inertial pos="0 0.035892 -0.011628" mass="0.718" fullinertia="0.000429099685 0.000453000256 0.000423000059 -9.20001783e-06 6.39978351e-06 2.26001111e-05" />
              <joint name="left_shoulder_pitch_joint" axis="0 1 0" range="-3.0892 2.6704" armature="0.003609725" />
              <body name="left_shoulder_roll_link" pos="0 0.038 -0.013831" quat="0.990268219 -0.139172031 0 0">
                <inertial pos="-0.000227 0.00727 -0.063243" mass="0.643" fullinertia="0.000617699615 0.000691199832 0.000389399553 -1.00008224e-06 8.69999998e-06 -5.30032372e-06" />
                <joint name="left_shoulder_roll_joint" axis="1 0 0" range="-1.5882 2.2515" armature="0.003609725" />
                <geom type="capsule" fromto="0 0 0 0 0.00624 -0.1032" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                <body name="left_shoulder_yaw_link" pos="0 0.00624 -0.1032">
                  <inertial pos="0.010773 -0.002949 -0.072009" mass="0.734" fullinertia="0.000998803887 0.00106049671 0.000435400401 7.89971003e-06 0.000141200796 -2.85999284e-05" />
                  <joint name="left_shoulder_yaw_joint" axis="0 0 1" range="-2.618 2.618" armature="0.003609725" />
                  <geom type="capsule" fromto="0 0 0 0.015783 0 -0.080518" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                  <geom name="left_shoulder_yaw_link_collision" type="capsule" fromto="0 0 0 0.015783 0 -0.080518" size="0.0225" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                  <body name="left_elbow_link" pos="0.015783 0 -0.080518">
                    <inertial pos="0.064956 0.004454 -0.010062" mass="0.6" fullinertia="0.000289099621 0.000415199974 0.000419700405 6.53001523e-05 1.7200109e-05 -5.60008769e-06" />
                    <joint name="left_elbow_joint" axis="0 1 0" range="-1.0472 2.0944" armature="0.003609725" />
                    <geom type="capsule" fromto="0 0 0 0.1 0.00188791 -0.01" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                    <geom name="left_elbow_link_collision" type="capsule" fromto="0 0 0 0.1 0.00188791 -0.01" size="0.0225" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                    <body name="left_wrist_roll_link" pos="0.1 0.00188791 -0.01">
                      <inertial pos="0.0962125816 0.00597386809 0.00108341953" mass="0.998071" fullinertia="0.000688191999 0.00389711714 0.00395837932 -0.000313418372 -9.13211259e-05 -3.44682587e-05" />
                      <geom type="sphere" pos="0.08 0 0" size="0.035" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                    </body>
                  </body>
                </body>
              </body>
            </body>
            <body name="right_shoulder_pitch_link" pos="0.0039563 -0.10021 0.23778" quat="0.99026414 -0.13920102 1.38722018e-05 9.86868139e-05">
              <inertial pos="0 -0.035892 -0.011628" mass="0.718" fullinertia="0.000429099685 0.000453000256 0.000423000059 9.20001783e-06 6.39978351e-06 -2.26001111e-05" />
              <joint name="right_shoulder_pitch_joint" axis="0 1 0" range="-3.0892 2.6704" armature="0.003609725" />
              <body name="right_shoulder_roll_link" pos="0 -0.038 -0.013831" quat="0.990268219 0.139172031 0 0">
                <inertial pos="-0.000227 -0.00727 -0.063243" mass="0.643" fullinertia="0.000617699615 0.000691199832 0.000389399553 1.00008224e-06 8.69999998e-06 5.30032372e-06" />
                <joint name="right_shoulder_roll_joint" axis="1 0 0" range="-2.2515 1.5882" armature="0.003609725" />
                <geom type="capsule" fromto="0 0 0 0 -0.00624 -0.1032" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                <body name="right_shoulder_yaw_link" pos="0 -0.00624 -0.1032">
                  <inertial pos="0.010773 0.002949 -0.072009" mass="0.734" fullinertia="0.000998803887 0.00106049671 0.000435400401 -7.89971003e-06 0.000141200796 2.85999284e-05" />
                  <joint name="right_shoulder_yaw_joint" axis="0 0 1" range="-2.618 2.618" armature="0.003609725" />
                  <geom type="capsule" fromto="0 0 0 0.015783 0 -0.080518" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                  <geom name="right_shoulder_yaw_link_collision" type="capsule" fromto="0 0 0 0.015783 0 -0.080518" size="0.0225" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                  <body name="right_elbow_link" pos="0.015783 0 -0.080518">
                    <inertial pos="0.064956 -0.004454 -0.010062" mass="0.6" fullinertia="0.000289099621 0.000415199974 0.000419700405 -6.53001523e-05 1.7200109e-05 5.60008769e-06" />
                    <joint name="right_elbow_joint" axis="0 1 0" range="-1.0472 2.0944" armature="0.003609725" />
                    <geom type="capsule" fromto="0 0 0 0.1 -0.00188791 -0.01" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                    <geom name="right_elbow_link_collision" type="capsule" fromto="0 0 0 0.1 -0.00188791 -0.01" size="0.0225" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                    <body name="right_wrist_roll_link" pos="0.1 -0.00188791 -0.01">
                      <inertial pos="0.0935581087 0.00785127829 -0.000567388192" mass="0.998071" fullinertia="0.000737698495 0.00366446723 0.00378773171 -0.000306993999 -1.66412427e-05 8.33175676e-06" />
                      <geom type="sphere" pos="0.08 0 0" size="0.035" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="left_hip_pitch" joint="left_hip_pitch_joint" kp="200" kv="5" forcelimited="true" forcerange="-88 88" />
    <position name="left_hip_roll" joint="left_hip_roll_joint" kp="200" kv="5" forcelimited="true" forcerange="-88 88" />
    <position name="left_hip_yaw" joint="left_hip_yaw_joint" kp="200" kv="5" forcelimited="true" forcerange="-88 88" />
    <position name="left_knee" joint="left_knee_joint" kp="200" kv="10" forcelimited="true" forcerange="-139 139" />
    <position name="left_ankle_pitch" joint="left_ankle_pitch_joint" kp="40" kv="2" forcelimited="true" forcerange="-50 50" />
    <position name="left_ankle_roll" joint="left_ankle_roll_joint" kp="40" kv="2" forcelimited="true" forcerange="-50 50" />
    <position name="right_hip_pitch" joint="right_hip_pitch_joint" kp="200" kv="5" forcelimited="true" forcerange="-88 88" />
    <position name="right_hip_roll" joint="right_hip_roll_joint" kp="200" kv="5" forcelimited="true" forcerange="-88 88" />
    <position name="right_hip_yaw" joint="right_hip_yaw_joint" kp="200" kv="5" forcelimited="true" forcerange="-88 88" />
    <position name="right_knee" joint="right_knee_joint" kp="200" kv="10" forcelimited="true" forcerange="-139 139" />
    <position name="right_ankle_pitch" joint="right_ankle_pitch_joint" kp="40" kv="2" forcelimited="true" forcerange="-50 50" />
    <position name="right_ankle_roll" joint="right_ankle_roll_joint" kp="40" kv="2" forcelimited="true" forcerange="-50 50" />
    <position name="waist_yaw" joint="waist_yaw_joint" kp="300" kv="6" forcelimited="true" forcerange="-88 88" />
    <position name="waist_roll" joint="waist_roll_joint" kp="300" kv="6" forcelimited="true" forcerange="-50 50" />
    <position name="waist_pitch" joint="waist_pitch_joint" kp="300" kv="6" forcelimited="true" forcerange="-50 50" />
    <position name="left_shoulder_pitch" joint="left_shoulder_pitch_joint" kp="40" kv="2" forcelimited="true" forcerange="-25 25" />
    <position name="left_shoulder_roll" joint="left_shoulder_roll_joint" kp="40" kv="2" forcelimited="true" forcerange="-25 25" />
    <position name="left_shoulder_yaw" joint="left_shoulder_yaw_joint" kp="40" kv="2" forcelimited="true" forcerange="-25 25" />
    <position name="left_elbow" joint="left_elbow_joint" kp="40" kv="2" forcelimited="true" forcerange="-25 25" />
    <position name="right_shoulder_pitch" joint="right_shoulder_pitch_joint" kp="40" kv="2" forcelimited="true" forcerange="-25 25" />
    <position name="right_shoulder_roll" joint="right_shoulder_roll_joint" kp="40" kv="2" forcelimited="true" forcerange="-25 25" />
    <position name="right_shoulder_yaw" joint="right_shoulder_yaw_joint" kp="40" kv="2" forcelimited="true" forcerange="-25 25" />
    <position name="right_elbow" joint="right_elbow_joint" kp="40" kv="2" forcelimited="true" forcerange="-25 25" />
  </actuator>
</mujoco>
