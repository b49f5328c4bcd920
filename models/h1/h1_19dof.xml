<mujoco model="h1_19dof">
  <!-- Written by tools/make_robot_model.py from the Unitree H1 19-DoF description (Apache-2.0, holosoma-retargeting 0.1.0); primitive geometry. Do not edit by hand. -->
  <compiler angle="radian" autolimits="true" />
  <worldbody>
    <body name="pelvis" pos="0 0 1.03423">
      <inertial pos="-0.0002 4e-05 -0.04522" mass="5.39" fullinertia="0.044582 0.0082464 0.049021 8.7034e-05 -1.9893e-05 4.021e-06" />
      <freejoint name="floating_base" />
      <geom type="box" pos="0 0 -0.06" size="0.08 0.13 0.07" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
      <geom name="pelvis_collision" type="box" pos="0 0 -0.06" size="0.07 0.12 0.06" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
      <body name="left_hip_yaw_link" pos="0 0.0875 -0.1742">
        <inertial pos="-0.04923 0.0001 0.0072" mass="2.244" fullinertia="0.0025731 0.0030444 0.0022883 9.159e-06 -0.00051948 1.949e-06" />
        <joint name="left_hip_yaw_joint" axis="0 0 1" range="-0.43 0.43" armature="0.1" />
        <body name="left_hip_roll_link" pos="0.039468 0 0">
          <inertial pos="-0.0058 -0.00319 -9e-05" mass="2.232" fullinertia="0.0020603 0.0022482 0.0024323 3.2115e-05 2.878e-06 -7.813e-06" />
          <joint name="left_hip_roll_joint" axis="1 0 0" range="-0.43 0.43" armature="0.1" />
          <geom type="capsule" fromto="0 0 0 0 0.11536 0" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
          <body name="left_hip_pitch_link" pos="0 0.11536 0">
            <inertial pos="0.00746 -0.02346 -0.08193" mass="4.152" fullinertia="0.082618 0.081579 0.0060081 -0.00066654 0.0040725 0.0072024" />
            <joint name="left_hip_pitch_joint" axis="0 1 0" range="-3.14 2.53" armature="0.1" />
            <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
            <geom name="left_hip_pitch_link_collision" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.027" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
            <body name="left_knee_link" pos="0 0 -0.4">
              <inertial pos="-0.00136 -0.00512 -0.1384" mass="1.721" fullinertia="0.012205 0.012509 0.0020629 -6.8431e-05 0.0010862 0.00022549" />
              <joint name="left_knee_joint" axis="0 1 0" range="-0.26 2.05" armature="0.1" />
              <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
              <geom name="left_knee_link_collision" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.027" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
              <body name="left_ankle_link" pos="0 0 -0.4">
                <inertial pos="0.0428761458 -9.875e-07 -0.0447906833" mass="0.48" fullinertia="0.000165222964 0.00302171322 0.00292371025 -5.14274313e-09 0.000146751632 1.40562559e-08" />
                <joint name="left_ankle_joint" axis="0 1 0" range="-0.87 0.52" armature="0.1" />
                <geom type="box" pos="0.05 0 -0.05499999999999999" size="0.16 0.035 0.015" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                <geom name="left_foot_contact_0" type="sphere" pos="0.2 0.015 -0.06" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                <geom name="left_foot_contact_1" type="sphere" pos="0.2 -0.015 -0.06" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                <geom name="left_foot_contact_2" type="sphere" pos="-0.1 0.015 -0.06" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                <geom name="left_foot_contact_3" type="sphere" pos="-0.1 -0.015 -0.06" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_yaw_link" pos="0 -0.0875 -0.1742">
        <inertial pos="-0.04923 -0.0001 0.0072" mass="2.244" fullinertia="0.0025731 0.0030444 0.0022883 -9.159e-06 -0.00051948 -1.949e-06" />
        <joint name="right_hip_yaw_joint" axis="0 0 1" range="-0.43 0.43" armature="0.1" />
        <body name="right_hip_roll_link" pos="0.039468 0 0">
          <inertial pos="-0.0058 0.00319 -9e-05" mass="2.232" fullinertia="0.0020603 0.0022482 0.0024323 -3.2115e-05 2.878e-06 7.813e-06" />
          <joint name="right_hip_roll_joint" axis="1 0 0" range="-0.43 0.43" armature="0.1" />
          <geom type="capsule" fromto="0 0 0 0 -0.11536 0" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
          <body name="right_hip_pitch_link" pos="0 -0.11536 0">
            <inertial pos="0.00746 0.02346 -0.08193" mass="4.152" fullinertia="0.082618 0.081579 0.0060081 0.00066654 0.0040725 -0.0072024" />
            <joint name="right_hip_pitch_joint" axis="0 1 0" range="-3.14 2.53" armature="0.1" />
            <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
            <geom name="right_hip_pitch_link_collision" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.027" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
            <body name="right_knee_link" pos="0 0 -0.4">
              <inertial pos="-0.00136 0.00512 -0.1384" mass="1.721" fullinertia="0.012205 0.012509 0.0020629 6.8431e-05 0.0010862 -0.00022549" />
              <joint name="right_knee_joint" axis="0 1 0" range="-0.26 2.05" armature="0.1" />
              <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.03" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
              <geom name="right_knee_link_collision" type="capsule" fromto="0 0 0 0 0 -0.4" size="0.027" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
              <body name="right_ankle_link" pos="0 0 -0.4">
                <inertial pos="0.0428761458 9.875e-07 -0.0447906833" mass="0.48" fullinertia="0.000165222964 0.00302171322 0.00292371025 5.14274313e-09 0.000146751632 -1.40562559e-08" />
                <joint name="right_ankle_joint" axis="0 1 0" range="-0.87 0.52" armature="0.1" />
                <geom type="box" pos="0.05 0 -0.05499999999999999" size="0.16 0.035 0.015" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                <geom name="right_foot_contact_0" type="sphere" pos="0.2 0.015 -0.06" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                <geom name="right_foot_contact_1" type="sphere" pos="0.2 -0.015 -0.06" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                <geom name="right_foot_contact_2" type="sphere" pos="-0.1 0.015 -0.06" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                <geom name="right_foot_contact_3" type="sphere" pos="-0.1 -0.015 -0.06" size="0.01" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="torso_link" pos="0 0 0">
        <inertial pos="0.000489 0.002797 0.20484" mass="17.789" fullinertia="0.4873 0.40963 0.12785 -0.00053763 0.0020276 -0.00074582" />
        <joint name="torso_joint" axis="0 0 1" range="-2.35 2.35" armature="0.1" />
        <geom type="box" pos="0 0 0.25" size="0.08 0.12 0.2" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
        <geom type="sphere" pos="0.045 0 0.64" size="0.08" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
        <geom name="torso_collision" type="box" pos="0 0 0.25" size="0.07 0.1 0.19" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
        <geom name="head_collision" type="sphere" pos="0.045 0 0.64" size="0.07" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
        <body name="left_shoulder_pitch_link" pos="0.0055 0.15535 0.42999" quat="0.976296257 0.216438485 0 0">
          <inertial pos="0.005045 0.053657 -0.015715" mass="1.033" fullinertia="0.0012985 0.00087279 0.00097338 -1.7333e-05 8.683e-06 3.9656e-05" />
          <joint name="left_shoulder_pitch_joint" axis="0 1 0" range="-2.87 2.87" armature="0.1" />
          <geom type="capsule" fromto="0 0 0 -0.0055 0.0565 -0.0165" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
          <body name="left_shoulder_roll_link" pos="-0.0055 0.0565 -0.0165" quat="0.976296257 -0.216438485 0 0">
            <inertial pos="0.000679 0.00115 -0.094076" mass="0.793" fullinertia="0.0015742 0.0016973 0.0010183 2.298e-06 -7.2265e-05 -6.3691e-05" />
            <joint name="left_shoulder_roll_joint" axis="1 0 0" range="-0.34 3.11" armature="0.1" />
            <geom type="capsule" fromto="0 0 0 0 0 -0.1343" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
            <body name="left_shoulder_yaw_link" pos="0 0 -0.1343">
              <inertial pos="0.01365 0.002767 -0.16266" mass="0.839" fullinertia="0.003664 0.0040789 0.00066383 -1.0671e-05 0.00034733 7.0213e-05" />
              <joint name="left_shoulder_yaw_joint" axis="0 0 1" range="-1.3 4.45" armature="0.1" />
              <geom type="capsule" fromto="0 0 0 0.0185 0 -0.198" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
              <geom name="left_shoulder_yaw_link_collision" type="capsule" fromto="0 0 0 0.0185 0 -0.198" size="0.0225" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
              <body name="left_elbow_link" pos="0.0185 0 -0.198">
                <inertial pos="0.164862 0.000118 -0.015734" mass="0.723" fullinertia="0.00042388 0.0060062 0.0060023 -3.6086e-05 0.00029293 4.664e-06" />
                <joint name="left_elbow_joint" axis="0 1 0" range="-1.25 2.61" armature="0.1" />
                <geom type="capsule" fromto="0 0 0 0.25 0 -0.02" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                <geom name="left_elbow_link_collision" type="capsule" fromto="0 0 0 0.25 0 -0.02" size="0.0225" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                <body name="left_hand_sphere_link" pos="0.25 0 -0.02">
                  <inertial pos="0 0 0" mass="0.001" fullinertia="1e-07 1e-07 1e-07 0 0 0" />
                  <geom type="sphere" pos="0 0 0" size="0.035" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                </body>
              </body>
            </body>
          </body>
        </body>
        <body name="right_shoulder_pitch_link" pos="0.0055 -0.15535 0.42999" quat="0.976296257 -0.216438485 0 0">
          <inertial pos="0.005045 -0.053657 -0.015715" mass="1.033" fullinertia="0.0012985 0.00087279 0.00097338 1.7333e-05 8.683e-06 -3.9656e-05" />
          <joint name="right_shoulder_pitch_joint" axis="0 1 0" range="-2.87 2.87" armature="0.1" />
          <geom type="capsule" fromto="0 0 0 -0.0055 -0.0565 -0.0165" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
          <body name="right_shoulder_roll_link" pos="-0.0055 -0.0565 -0.0165" quat="0.976296257 0.216438485 0 0">
            <inertial pos="0.000679 -0.00115 -0.094076" mass="0.793" fullinertia="0.0015742 0.0016973 0.0010183 -2.298e-06 -7.2265e-05 6.3691e-05" />
            <joint name="right_shoulder_roll_joint" axis="1 0 0" range="-3.11 0.34" armature="0.1" />
            <geom type="capsule" fromto="0 0 0 0 0 -0.1343" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
            <body name="right_shoulder_yaw_link" pos="0 0 -0.1343">
              <inertial pos="0.01365 -0.002767 -0.16266" mass="0.839" fullinertia="0.003664 0.0040789 0.00066383 1.0671e-05 0.00034733 -7.0213e-05" />
              <joint name="right_shoulder_yaw_joint" axis="0 0 1" range="-4.45 1.3" armature="0.1" />
              <geom type="capsule" fromto="0 0 0 0.0185 0 -0.198" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
              <geom name="right_shoulder_yaw_link_collision" type="capsule" fromto="0 0 0 0.0185 0 -0.198" size="0.0225" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
              <body name="right_elbow_link" pos="0.0185 0 -0.198">
                <inertial pos="0.164862 -0.000118 -0.015734" mass="0.723" fullinertia="0.00042388 0.0060062 0.0060023 3.6086e-05 0.00029293 -4.664e-06" />
                <joint name="right_elbow_joint" axis="0 1 0" range="-1.25 2.61" armature="0.1" />
                <geom type="capsule" fromto="0 0 0 0.25 0 -0.02" size="0.025" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                <geom name="right_elbow_link_collision" type="capsule" fromto="0 0 0 0.25 0 -0.02" size="0.0225" contype="1" conaffinity="0" group="3" rgba="0.9 0.3 0.3 0.4" />
                <body name="right_hand_sphere_link" pos="0.25 0 -0.02">
                  <inertial pos="0 0 0" mass="0.001" fullinertia="1e-07 1e-07 1e-07 0 0 0" />
                  <geom type="sphere" pos="0 0 0" size="0.035" contype="0" conaffinity="0" group="1" density="0" rgba="0.75 0.75 0.78 1" />
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="left_hip_yaw" joint="left_hip_yaw_joint" kp="150" kv="2" forcelimited="true" forcerange="-200 200" />
    <position name="left_hip_roll" joint="left_hip_roll_joint" kp="150" kv="2" forcelimited="true" forcerange="-200 200" />
    <position name="left_hip_pitch" joint="left_hip_pitch_joint" kp="150" kv="2" forcelimited="true" forcerange="-200 200" />
    <position name="left_knee" joint="left_knee_joint" kp="200" kv="4" forcelimited="true" forcerange="-300 300" />
    <position name="left_ankle" joint="left_ankle_joint" kp="40" kv="2" forcelimited="true" forcerange="-40 40" />
    <position name="right_hip_yaw" joint="right_hip_yaw_joint" kp="150" kv="2" forcelimited="true" forcerange="-200 200" />
    <position name="right_hip_roll" joint="right_hip_roll_joint" kp="150" kv="2" forcelimited="true" forcerange="-200 200" />
    <position name="right_hip_pitch" joint="right_hip_pitch_joint" kp="150" kv="2" forcelimited="true" forcerange="-200 200" />
    <position name="right_knee" joint="right_knee_joint" kp="200" kv="4" forcelimited="true" forcerange="-300 300" />
    <position name="right_ankle" joint="right_ankle_joint" kp="40" kv="2" forcelimited="true" forcerange="-40 40" />
    <position name="torso" joint="torso_joint" kp="300" kv="6" forcelimited="true" forcerange="-200 200" />
    <position name="left_shoulder_pitch" joint="left_shoulder_pitch_joint" kp="150" kv="2" forcelimited="true" forcerange="-40 40" />
    <position name="left_shoulder_roll" joint="left_shoulder_roll_joint" kp="150" kv="2" forcelimited="true" forcerange="-40 40" />
    <position name="left_shoulder_yaw" joint="left_shoulder_yaw_joint" kp="150" kv="2" forcelimited="true" forcerange="-18 18" />
    <position name="left_elbow" joint="left_elbow_joint" kp="100" kv="2" forcelimited="true" forcerange="-18 18" />
    <position name="right_shoulder_pitch" joint="right_shoulder_pitch_joint" kp="150" kv="2" forcelimited="true" forcerange="-40 40" />
    <position name="right_shoulder_roll" joint="right_shoulder_roll_joint" kp="150" kv="2" forcelimited="true" forcerange="-40 40" />
    <position name="right_shoulder_yaw" joint="right_shoulder_yaw_joint" kp="150" kv="2" forcelimited="true" forcerange="-18 18" />
    <position name="right_elbow" joint="right_elbow_joint" kp="100" kv="2" forcelimited="true" forcerange="-18 18" />
  </actuator>
</mujoco>
