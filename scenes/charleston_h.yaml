# ginga job: the built-in charleston dancer, analysed at quarter-beat resolution,
# retargeted onto ginga_h with the feet planted. Paths are relative to this file.
dance:
  reference: charleston
  seconds: 20
  resolution: 4
  variability: false
  seed: 1
  # The largest of ginga dance's amplitude ladder (1, 0.8, 0.65, 0.5, 0.4, 0.3)
  # that passes the robust check (16 rollouts): 0.5 since the feed-forward puts each sole's
  # load on the foot body, below the ankle roll joint (docs/method.md s.8a): CoP on the edge
  # 0.094 s of 0.1 (rollout 15, latency +2); 0.65 fails (foot slip 12.2 mm of 10, rollouts 9,
  # 13, 15). With the whole amplitude the
  # lesser-loaded foot carries under 5 % of the weight once a bar and the robot rocks off the
  # reference (docs/method.md s.9).
  amplitude: 0.5
robot: ../models/ginga_h/ginga_h.xml
scene: ginga_h_floor.xml
mode: planted
control_rate_hz: 500
velocity_limit_rad_s: 6
