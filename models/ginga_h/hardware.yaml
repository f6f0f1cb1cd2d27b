# Hardware limits of ginga_h (torque-controlled electric actuators, H1 class).
robot: ginga_h
control_rate_hz: 500
joint_velocity_limit_rad_s:
  default: 9.0
  l_knee: 14.0
  r_knee: 14.0
  l_wrist_roll: 12.0
  r_wrist_roll: 12.0
torque_limit_nm: from_actuators      # the motors' ctrlrange (N m, gear 1)
margins:
  position_rad: 0.05
  velocity_share: 0.8
  torque_share: 0.8
