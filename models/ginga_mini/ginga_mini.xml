<!-- ginga_mini: a small humanoid for ginga (0.53 m, 3.8 kg, 20 hinge joints),
     the class of NAO / Robotis OP3 / Darwin-OP. Frame: x forward, y left, z up.
     Joint angles in degrees. Robot only: include it from a scene (../../scenes). -->
<mujoco model="ginga_mini">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002"/>

  <default>
    <joint damping="0.15" armature="0.008" frictionloss="0.02"/>
    <geom contype="1" conaffinity="1" condim="3" friction="0.9 0.01 0.001" rgba="0.82 0.84 0.88 1"/>
    <site size="0.006" rgba="1 0.4 0.1 0.8" group="4"/>
    <!-- Smart-servo class actuators: MuJoCo's own PD (kp, with joint damping), 2.5 N m stall torque. -->
    <position kp="18" forcerange="-2.5 2.5" forcelimited="true" ctrllimited="true"/>
    <default class="foot">
      <geom type="box" size="0.048 0.027 0.008" rgba="0.25 0.25 0.3 1"/>
    </default>
  </default>

  <worldbody>
    <body name="pelvis" pos="0 0 0.275">
      <freejoint name="root"/>
      <geom name="pelvis" type="box" size="0.035 0.055 0.022" mass="0.45"/>
      <site name="tga_root" pos="0 0 0"/>

      <body name="torso" pos="0 0 0.03">
        <geom name="torso" type="box" size="0.04 0.058 0.058" pos="0 0 0.063" mass="1.1"/>
        <site name="tga_mid_torso" pos="0 0 0.05"/>
        <site name="tga_neck" pos="0 0 0.125"/>

        <body name="neck" pos="0 0 0.125">
          <joint name="neck_yaw" axis="0 0 1" range="-90 90"/>
          <geom name="neck" type="capsule" fromto="0 0 0 0 0 0.012" size="0.012" mass="0.04"/>
          <body name="head" pos="0 0 0.014">
            <joint name="neck_pitch" axis="0 1 0" range="-30 45"/>
            <geom name="head" type="sphere" size="0.04" pos="0 0 0.042" mass="0.3"/>
            <site name="tga_head" pos="0 0 0.042"/>
          </body>
        </body>

        <body name="l_shoulder" pos="0 0.082 0.105">
          <joint name="l_shoulder_pitch" axis="0 1 0" range="-180 60"/>
          <geom name="l_shoulder" type="sphere" size="0.016" mass="0.04"/>
          <site name="tga_l_shoulder" pos="0 0 0"/>
          <body name="l_upper_arm" pos="0 0 0">
            <joint name="l_shoulder_roll" axis="1 0 0" range="-5 100"/>
            <geom name="l_upper_arm" type="capsule" fromto="0 0 -0.012 0 0 -0.06" size="0.014" mass="0.12"/>
            <body name="l_forearm" pos="0 0 -0.075">
              <joint name="l_elbow" axis="0 1 0" range="-135 0"/>
              <geom name="l_forearm" type="capsule" fromto="0 0 -0.01 0 0 -0.06" size="0.012" mass="0.09"/>
              <geom name="l_hand" type="sphere" size="0.015" pos="0 0 -0.08" mass="0.03"/>
              <site name="tga_l_elbow" pos="0 0 0"/>
              <site name="tga_l_wrist" pos="0 0 -0.07"/>
              <site name="tga_l_finger" pos="0 0 -0.095"/>
            </body>
          </body>
        </body>

        <body name="r_shoulder" pos="0 -0.082 0.105">
          <joint name="r_shoulder_pitch" axis="0 1 0" range="-180 60"/>
          <geom name="r_shoulder" type="sphere" size="0.016" mass="0.04"/>
          <site name="tga_r_shoulder" pos="0 0 0"/>
          <body name="r_upper_arm" pos="0 0 0">
            <joint name="r_shoulder_roll" axis="1 0 0" range="-100 5"/>
            <geom name="r_upper_arm" type="capsule" fromto="0 0 -0.012 0 0 -0.06" size="0.014" mass="0.12"/>
            <body name="r_forearm" pos="0 0 -0.075">
              <joint name="r_elbow" axis="0 1 0" range="-135 0"/>
              <geom name="r_forearm" type="capsule" fromto="0 0 -0.01 0 0 -0.06" size="0.012" mass="0.09"/>
              <geom name="r_hand" type="sphere" size="0.015" pos="0 0 -0.08" mass="0.03"/>
              <site name="tga_r_elbow" pos="0 0 0"/>
              <site name="tga_r_wrist" pos="0 0 -0.07"/>
              <site name="tga_r_finger" pos="0 0 -0.095"/>
            </body>
          </body>
        </body>
      </body>

      <body name="l_hip" pos="0 0.035 -0.025">
        <joint name="l_hip_yaw" axis="0 0 1" range="-45 45"/>
        <geom name="l_hip" type="sphere" size="0.012" mass="0.05"/>
        <site name="tga_l_hip" pos="0 0 0"/>
        <body name="l_hip_roll_link">
          <inertial pos="0 0 0" mass="0.03" diaginertia="2e-6 2e-6 2e-6"/>
          <joint name="l_hip_roll" axis="1 0 0" range="-25 45"/>
          <body name="l_thigh">
            <joint name="l_hip_pitch" axis="0 1 0" range="-100 30"/>
            <geom name="l_thigh" type="capsule" fromto="0 0 -0.032 0 0 -0.095" size="0.018" mass="0.25"/>
            <body name="l_shin" pos="0 0 -0.11">
              <joint name="l_knee" axis="0 1 0" range="0 130"/>
              <geom name="l_shin" type="capsule" fromto="0 0 -0.015 0 0 -0.095" size="0.016" mass="0.2"/>
              <site name="tga_l_knee" pos="0 0 0"/>
              <body name="l_ankle" pos="0 0 -0.11">
                <inertial pos="0 0 0" mass="0.03" diaginertia="2e-6 2e-6 2e-6"/>
                <joint name="l_ankle_pitch" axis="0 1 0" range="-60 60"/>
                <site name="tga_l_ankle" pos="0 0 0"/>
                <body name="l_foot">
                  <joint name="l_ankle_roll" axis="1 0 0" range="-30 30"/>
                  <geom name="l_foot" class="foot" pos="0.012 0 -0.022" mass="0.12"/>
                  <site name="tga_l_toe" pos="0.058 0 -0.025"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="r_hip" pos="0 -0.035 -0.025">
        <joint name="r_hip_yaw" axis="0 0 1" range="-45 45"/>
        <geom name="r_hip" type="sphere" size="0.012" mass="0.05"/>
        <site name="tga_r_hip" pos="0 0 0"/>
        <body name="r_hip_roll_link">
          <inertial pos="0 0 0" mass="0.03" diaginertia="2e-6 2e-6 2e-6"/>
          <joint name="r_hip_roll" axis="1 0 0" range="-45 25"/>
          <body name="r_thigh">
            <joint name="r_hip_pitch" axis="0 1 0" range="-100 30"/>
            <geom name="r_thigh" type="capsule" fromto="0 0 -0.032 0 0 -0.095" size="0.018" mass="0.25"/>
            <body name="r_shin" pos="0 0 -0.11">
              <joint name="r_knee" axis="0 1 0" range="0 130"/>
              <geom name="r_shin" type="capsule" fromto="0 0 -0.015 0 0 -0.095" size="0.016" mass="0.2"/>
              <site name="tga_r_knee" pos="0 0 0"/>
              <body name="r_ankle" pos="0 0 -0.11">
                <inertial pos="0 0 0" mass="0.03" diaginertia="2e-6 2e-6 2e-6"/>
                <joint name="r_ankle_pitch" axis="0 1 0" range="-60 60"/>
                <site name="tga_r_ankle" pos="0 0 0"/>
                <body name="r_foot">
                  <joint name="r_ankle_roll" axis="1 0 0" range="-30 30"/>
                  <geom name="r_foot" class="foot" pos="0.012 0 -0.022" mass="0.12"/>
                  <site name="tga_r_toe" pos="0.058 0 -0.025"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Position targets are joint angles in radians (ctrlrange is not converted by angle="degree"). -->
  <!-- The hip servo housings join pelvis and thighs: their geoms may meet by design. -->
  <contact>
    <exclude body1="pelvis" body2="l_thigh"/>
    <exclude body1="pelvis" body2="r_thigh"/>
  </contact>

  <actuator>
    <position name="l_hip_yaw" joint="l_hip_yaw" ctrlrange="-0.7854 0.7854"/>
    <position name="l_hip_roll" joint="l_hip_roll" ctrlrange="-0.4363 0.7854"/>
    <position name="l_hip_pitch" joint="l_hip_pitch" ctrlrange="-1.7453 0.5236"/>
    <position name="l_knee" joint="l_knee" ctrlrange="0.0000 2.2689"/>
    <position name="l_ankle_pitch" joint="l_ankle_pitch" ctrlrange="-1.0472 1.0472"/>
    <position name="l_ankle_roll" joint="l_ankle_roll" ctrlrange="-0.5236 0.5236"/>
    <position name="r_hip_yaw" joint="r_hip_yaw" ctrlrange="-0.7854 0.7854"/>
    <position name="r_hip_roll" joint="r_hip_roll" ctrlrange="-0.7854 0.4363"/>
    <position name="r_hip_pitch" joint="r_hip_pitch" ctrlrange="-1.7453 0.5236"/>
    <position name="r_knee" joint="r_knee" ctrlrange="0.0000 2.2689"/>
    <position name="r_ankle_pitch" joint="r_ankle_pitch" ctrlrange="-1.0472 1.0472"/>
    <position name="r_ankle_roll" joint="r_ankle_roll" ctrlrange="-0.5236 0.5236"/>
    <position name="neck_yaw" joint="neck_yaw" ctrlrange="-1.5708 1.5708"/>
    <position name="neck_pitch" joint="neck_pitch" ctrlrange="-0.5236 0.7854"/>
    <position name="l_shoulder_pitch" joint="l_shoulder_pitch" ctrlrange="-3.1416 1.0472"/>
    <position name="l_shoulder_roll" joint="l_shoulder_roll" ctrlrange="-0.0873 1.7453"/>
    <position name="l_elbow" joint="l_elbow" ctrlrange="-2.3562 0.0000"/>
    <position name="r_shoulder_pitch" joint="r_shoulder_pitch" ctrlrange="-3.1416 1.0472"/>
    <position name="r_shoulder_roll" joint="r_shoulder_roll" ctrlrange="-1.7453 0.0873"/>
    <position name="r_elbow" joint="r_elbow" ctrlrange="-2.3562 0.0000"/>
  </actuator>

  <keyframe>
    <key name="stand" qpos="0 0 0.275 1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
