# ginga job: the built-in samba dancer, analysed at quarter-beat resolution,
# retargeted onto ginga_mini with the feet planted. Paths are relative to this file.
dance:
  reference: samba
  seconds: 20
  resolution: 4
  variability: false
  seed: 1
  # At 0.6 of the dancer's amplitude the dance passes the robust check (16
  # perturbed rollouts); at full amplitude mass and COM errors topple it.
  amplitude: 0.6
robot: ../models/ginga_mini/ginga_mini.xml
scene: ginga_mini_floor.xml
mode: planted
control_rate_hz: 500
velocity_limit_rad_s: 6
