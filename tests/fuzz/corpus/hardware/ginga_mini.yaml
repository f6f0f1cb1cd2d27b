# Hardware limits of ginga_mini (smart servos of the Dynamixel MX-28 class).
# Checks and exports use these with the safety margins below.
robot: ginga_mini
control_rate_hz: 500
joint_velocity_limit_rad_s: 5.5      # every joint, no load speed ~55 rpm
torque_limit_nm: 2.5                 # stall torque, as the actuators' forcerange
margins:
  position_rad: 0.05                 # keep this far from the joint range ends
  velocity_share: 0.8                # use at most 80 % of the velocity limit
  torque_share: 0.8
