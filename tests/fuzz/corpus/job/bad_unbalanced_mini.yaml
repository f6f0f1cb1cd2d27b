# A documented bad case: the samba job of samba_mini.yaml with the ZMP filter
# off. Its COM stays over the feet (kinematic balance) but the dance's ZMP
# leaves them: ginga check must fail it on balance (a foot tips) or a fall.
dance:
  reference: samba
  seconds: 20
  resolution: 4
  variability: false
  seed: 1
robot: ../models/ginga_mini/ginga_mini.xml
scene: ginga_mini_floor.xml
mode: planted
balance: off
control_rate_hz: 500
velocity_limit_rad_s: 6
