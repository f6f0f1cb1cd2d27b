<!-- ginga_h: a full-size humanoid for ginga (1.77 m, 68.6 kg, 25 hinge joints with a
     waist and 3-axis shoulders), the class of Unitree H1 / G1. Frame: x forward, y left, z up.
     Joint angles in degrees. Torque-controlled (motor actuators, gear 1: ctrl is N m).
     Robot only: include it from a scene (../../scenes). -->
<mujoco model="ginga_h">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002" cone="elliptic" noslip_iterations="10"/>

  <default>
    <joint damping="1.0" armature="0.05" frictionloss="0.3"/>
    <geom contype="1" conaffinity="1" condim="3" friction="0.9 0.01 0.001" rgba="0.78 0.8 0.85 1"/>
    <site size="0.012" rgba="1 0.4 0.1 0.8" group="4"/>
    <motor ctrllimited="true"/>
  </default>

  <worldbody>
    <body name="pelvis" pos="0 0 1.0">
      <freejoint name="root"/>
      <geom name="pelvis" type="box" size="0.1 0.15 0.07" mass="8"/>
      <site name="tga_root" pos="0 0 0"/>

      <body name="torso" pos="0 0 0.08">
        <joint name="waist_yaw" axis="0 0 1" range="-60 60"/>
        <geom name="torso" type="box" size="0.11 0.16 0.2" pos="0 0 0.22" mass="18"/>
        <site name="tga_mid_torso" pos="0 0 0.18"/>
        <site name="tga_neck" pos="0 0 0.44"/>
        <body name="neck" pos="0 0 0.44">
          <joint name="neck_yaw" axis="0 0 1" range="-80 80"/>
          <geom name="neck" type="capsule" fromto="0 0 0.005 0 0 0.04" size="0.035" mass="0.5"/>
          <body name="head" pos="0 0 0.05">
            <joint name="neck_pitch" axis="0 1 0" range="-40 50"/>
            <geom name="head" type="sphere" size="0.095" pos="0 0 0.1" mass="4.5"/>
            <site name="tga_head" pos="0 0 0.1"/>
          </body>
        </body>

        <body name="l_shoulder" pos="0 0.215 0.40">
          <joint name="l_shoulder_pitch" axis="0 1 0" range="-180 60"/>
          <geom name="l_shoulder" type="sphere" size="0.05" mass="0.8"/>
          <site name="tga_l_shoulder" pos="0 0 0"/>
          <body name="l_shoulder_roll_link">
            <inertial pos="0 0 0" mass="0.3" diaginertia="2e-4 2e-4 2e-4"/>
            <joint name="l_shoulder_roll" axis="1 0 0" range="-10 120"/>
            <body name="l_upper_arm">
              <joint name="l_shoulder_yaw" axis="0 0 1" range="-90 90"/>
              <geom name="l_upper_arm" type="capsule" fromto="0 0 -0.1 0 0 -0.24" size="0.045" mass="2.2"/>
              <body name="l_forearm" pos="0 0 -0.28">
                <joint name="l_elbow" axis="0 1 0" range="-140 0"/>
                <geom name="l_forearm" type="capsule" fromto="0 0 -0.03 0 0 -0.2" size="0.04" mass="1.4"/>
                <site name="tga_l_elbow" pos="0 0 0"/>
                <body name="l_hand" pos="0 0 -0.24">
                  <joint name="l_wrist_roll" axis="0 0 1" range="-90 90"/>
                  <geom name="l_hand" type="box" size="0.02 0.045 0.06" pos="0 0 -0.07" mass="0.5"/>
                  <site name="tga_l_wrist" pos="0 0 0"/>
                  <site name="tga_l_finger" pos="0 0 -0.14"/>
                </body>
              </body>
            </body>
          </body>
        </body>

        <body name="r_shoulder" pos="0 -0.215 0.40">
          <joint name="r_shoulder_pitch" axis="0 1 0" range="-180 60"/>
          <geom name="r_shoulder" type="sphere" size="0.05" mass="0.8"/>
          <site name="tga_r_shoulder" pos="0 0 0"/>
          <body name="r_shoulder_roll_link">
            <inertial pos="0 0 0" mass="0.3" diaginertia="2e-4 2e-4 2e-4"/>
            <joint name="r_shoulder_roll" axis="1 0 0" range="-120 10"/>
            <body name="r_upper_arm">
              <joint name="r_shoulder_yaw" axis="0 0 1" range="-90 90"/>
              <geom name="r_upper_arm" type="capsule" fromto="0 0 -0.1 0 0 -0.24" size="0.045" mass="2.2"/>
              <body name="r_forearm" pos="0 0 -0.28">
                <joint name="r_elbow" axis="0 1 0" range="-140 0"/>
                <geom name="r_forearm" type="capsule" fromto="0 0 -0.03 0 0 -0.2" size="0.04" mass="1.4"/>
                <site name="tga_r_elbow" pos="0 0 0"/>
                <body name="r_hand" pos="0 0 -0.24">
                  <joint name="r_wrist_roll" axis="0 0 1" range="-90 90"/>
                  <geom name="r_hand" type="box" size="0.02 0.045 0.06" pos="0 0 -0.07" mass="0.5"/>
                  <site name="tga_r_wrist" pos="0 0 0"/>
                  <site name="tga_r_finger" pos="0 0 -0.14"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="l_hip" pos="0 0.100 -0.08">
        <joint name="l_hip_yaw" axis="0 0 1" range="-45 45"/>
        <geom name="l_hip" type="sphere" size="0.05" mass="1.0"/>
        <site name="tga_l_hip" pos="0 0 0"/>
        <body name="l_hip_roll_link">
          <inertial pos="0 0 0" mass="0.5" diaginertia="5e-4 5e-4 5e-4"/>
          <joint name="l_hip_roll" axis="1 0 0" range="-30 45"/>
          <body name="l_thigh">
            <joint name="l_hip_pitch" axis="0 1 0" range="-120 30"/>
            <geom name="l_thigh" type="capsule" fromto="0 0 -0.12 0 0 -0.37" size="0.06" mass="6"/>
            <body name="l_shin" pos="0 0 -0.42">
              <joint name="l_knee" axis="0 1 0" range="0 150"/>
              <geom name="l_shin" type="capsule" fromto="0 0 -0.05 0 0 -0.36" size="0.05" mass="4.5"/>
              <site name="tga_l_knee" pos="0 0 0"/>
              <body name="l_ankle" pos="0 0 -0.42">
                <inertial pos="0 0 0" mass="0.5" diaginertia="5e-4 5e-4 5e-4"/>
                <joint name="l_ankle_pitch" axis="0 1 0" range="-50 50"/>
                <site name="tga_l_ankle" pos="0 0 0"/>
                <body name="l_foot">
                  <joint name="l_ankle_roll" axis="1 0 0" range="-25 25"/>
                  <geom name="l_foot" type="box" size="0.12 0.05 0.025" pos="0.035 0 -0.055" mass="1.4" rgba="0.25 0.25 0.3 1"/>
                  <site name="tga_l_toe" pos="0.15 0 -0.075"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="r_hip" pos="0 -0.100 -0.08">
        <joint name="r_hip_yaw" axis="0 0 1" range="-45 45"/>
        <geom name="r_hip" type="sphere" size="0.05" mass="1.0"/>
        <site name="tga_r_hip" pos="0 0 0"/>
        <body name="r_hip_roll_link">
          <inertial pos="0 0 0" mass="0.5" diaginertia="5e-4 5e-4 5e-4"/>
          <joint name="r_hip_roll" axis="1 0 0" range="-45 30"/>
          <body name="r_thigh">
            <joint name="r_hip_pitch" axis="0 1 0" range="-120 30"/>
            <geom name="r_thigh" type="capsule" fromto="0 0 -0.12 0 0 -0.37" size="0.06" mass="6"/>
            <body name="r_shin" pos="0 0 -0.42">
              <joint name="r_knee" axis="0 1 0" range="0 150"/>
              <geom name="r_shin" type="capsule" fromto="0 0 -0.05 0 0 -0.36" size="0.05" mass="4.5"/>
              <site name="tga_r_knee" pos="0 0 0"/>
              <body name="r_ankle" pos="0 0 -0.42">
                <inertial pos="0 0 0" mass="0.5" diaginertia="5e-4 5e-4 5e-4"/>
                <joint name="r_ankle_pitch" axis="0 1 0" range="-50 50"/>
                <site name="tga_r_ankle" pos="0 0 0"/>
                <body name="r_foot">
                  <joint name="r_ankle_roll" axis="1 0 0" range="-25 25"/>
                  <geom name="r_foot" type="box" size="0.12 0.05 0.025" pos="0.035 0 -0.055" mass="1.4" rgba="0.25 0.25 0.3 1"/>
                  <site name="tga_r_toe" pos="0.15 0 -0.075"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="l_hip_yaw" joint="l_hip_yaw" ctrlrange="-120 120"/>
    <motor name="l_hip_roll" joint="l_hip_roll" ctrlrange="-160 160"/>
    <motor name="l_hip_pitch" joint="l_hip_pitch" ctrlrange="-220 220"/>
    <motor name="l_knee" joint="l_knee" ctrlrange="-280 280"/>
    <motor name="l_ankle_pitch" joint="l_ankle_pitch" ctrlrange="-120 120"/>
    <motor name="l_ankle_roll" joint="l_ankle_roll" ctrlrange="-60 60"/>
    <motor name="r_hip_yaw" joint="r_hip_yaw" ctrlrange="-120 120"/>
    <motor name="r_hip_roll" joint="r_hip_roll" ctrlrange="-160 160"/>
    <motor name="r_hip_pitch" joint="r_hip_pitch" ctrlrange="-220 220"/>
    <motor name="r_knee" joint="r_knee" ctrlrange="-280 280"/>
    <motor name="r_ankle_pitch" joint="r_ankle_pitch" ctrlrange="-120 120"/>
    <motor name="r_ankle_roll" joint="r_ankle_roll" ctrlrange="-60 60"/>
    <motor name="waist_yaw" joint="waist_yaw" ctrlrange="-150 150"/>
    <motor name="neck_yaw" joint="neck_yaw" ctrlrange="-20 20"/>
    <motor name="neck_pitch" joint="neck_pitch" ctrlrange="-20 20"/>
    <motor name="l_shoulder_pitch" joint="l_shoulder_pitch" ctrlrange="-60 60"/>
    <motor name="l_shoulder_roll" joint="l_shoulder_roll" ctrlrange="-60 60"/>
    <motor name="l_shoulder_yaw" joint="l_shoulder_yaw" ctrlrange="-30 30"/>
    <motor name="l_elbow" joint="l_elbow" ctrlrange="-50 50"/>
    <motor name="l_wrist_roll" joint="l_wrist_roll" ctrlrange="-15 15"/>
    <motor name="r_shoulder_pitch" joint="r_shoulder_pitch" ctrlrange="-60 60"/>
    <motor name="r_shoulder_roll" joint="r_shoulder_roll" ctrlrange="-60 60"/>
    <motor name="r_shoulder_yaw" joint="r_shoulder_yaw" ctrlrange="-30 30"/>
    <motor name="r_elbow" joint="r_elbow" ctrlrange="-50 50"/>
    <motor name="r_wrist_roll" joint="r_wrist_roll" ctrlrange="-15 15"/>
  </actuator>

  <keyframe>
    <key name="stand" qpos="0 0 1.0 1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
