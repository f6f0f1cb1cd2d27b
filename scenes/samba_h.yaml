# ginga job: the built-in samba dancer, analysed at quarter-beat resolution,
# retargeted onto ginga_h with the feet planted. Paths are relative to this file.
dance:
  reference: samba
  seconds: 20
  resolution: 4
  variability: false
  seed: 1
robot: ../models/ginga_h/ginga_h.xml
scene: ginga_h_floor.xml
mode: planted
control_rate_hz: 500
velocity_limit_rad_s: 6
