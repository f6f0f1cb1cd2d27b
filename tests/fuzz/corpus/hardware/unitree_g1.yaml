# Hardware limits of the Unitree G1 (29 DOF, no hands; MJCF: ../shared/robots/unitree_g1/g1.xml).
# Sources, per number:
#  - torques: the actuators' forcerange in g1.xml (Menagerie, from Unitree's joint actuatorfrcrange):
#    hip pitch/yaw and waist yaw 88 N m, hip roll and knee 139 N m, ankles 50 N m, waist roll/pitch 50 N m,
#    shoulders, elbows and wrist roll 25 N m, wrist pitch/yaw 5 N m. Unitree's URDF
#    (unitree_ros g1_description/g1_29dof_rev_1_0.urdf, <limit effort>) agrees except the ankles and
#    waist roll/pitch, which it gives 35 N m: the MJCF's 50 is what the check simulates.
#  - velocities: Unitree's URDF g1_29dof_rev_1_0.urdf, <limit velocity> (rad/s, the motors' no-load speed):
#    hip pitch/yaw and waist yaw 32, hip roll and knee 20, ankles and waist roll/pitch 30,
#    shoulders, elbows and wrist roll 37, wrist pitch/yaw 22.
#  - control rate: Unitree's SDK2 G1 low-level examples send LowCmd every 2 ms (control_dt_ = 0.002).
# ginga finds this file beside the robot's MJCF only: for this robot give it where a command takes
# limits (ginga export --limits models/unitree_g1/hardware.yaml).
robot: g1_29dof_rev_1_0
control_rate_hz: 500
joint_velocity_limit_rad_s:
  default: 20.0                      # the slowest leg joints (hip roll, knee)
  left_hip_pitch_joint: 32.0
  right_hip_pitch_joint: 32.0
  left_hip_yaw_joint: 32.0
  right_hip_yaw_joint: 32.0
  waist_yaw_joint: 32.0
  left_ankle_pitch_joint: 30.0
  right_ankle_pitch_joint: 30.0
  left_ankle_roll_joint: 30.0
  right_ankle_roll_joint: 30.0
  waist_roll_joint: 30.0
  waist_pitch_joint: 30.0
  left_shoulder_pitch_joint: 37.0
  right_shoulder_pitch_joint: 37.0
  left_shoulder_roll_joint: 37.0
  right_shoulder_roll_joint: 37.0
  left_shoulder_yaw_joint: 37.0
  right_shoulder_yaw_joint: 37.0
  left_elbow_joint: 37.0
  right_elbow_joint: 37.0
  left_wrist_roll_joint: 37.0
  right_wrist_roll_joint: 37.0
  left_wrist_pitch_joint: 22.0
  right_wrist_pitch_joint: 22.0
  left_wrist_yaw_joint: 22.0
  right_wrist_yaw_joint: 22.0
torque_limit_nm: from_actuators      # the forcerange of each actuator (gear 1), listed above
margins:
  position_rad: 0.05                 # as the shipped robots: keep this far from the range ends
  velocity_share: 0.8
  torque_share: 0.8
# The ZMP filter's margin (docs/method.md s.8, s.9): the planned ZMP kept 0.6 of the support's inner
# radius inside (51 mm of the 85 mm from the centre to the toe and heel sphere lines), not the default
# 0.5 (42.5 mm). The G1 stands on four 5 mm spheres per foot: where the CoP reaches the line of two of
# them the other two lift, and the check sees a foot on its edge. The robust check's push (0.1 m/s of
# the whole robot) needs the CoP moved by its capture-point offset, v sqrt(z_com / g) = 0.1 m/s x
# sqrt(0.69 m / 9.81 m/s^2) = 26 mm (the COM 0.69 m high standing), on top of the 15 mm the kp-500
# servos' tracking error moves it nominally: 41 mm, plus the check's 2 mm, is more than 42.5 mm.
# Measured (reference samba, amplitude 0.3, rollout 6: push at 9.00 s while the plan held the ZMP on
# its 42.5 mm line): the CoP reached the toe spheres of both feet 44 mm beyond the planned ZMP (without
# the push it stays 28 mm inside).
balance:
  zmp_margin_share: 0.6
