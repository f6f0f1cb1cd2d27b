# TGA-20 landmarks on ginga_h: each a site (or a body with an offset in its frame, m).
robot: ginga_h
landmarks:
  root: {site: tga_root}
  left_hip: {site: tga_l_hip}
  left_knee: {site: tga_l_knee}
  left_ankle: {site: tga_l_ankle}
  left_toe: {site: tga_l_toe}
  right_hip: {site: tga_r_hip}
  right_knee: {site: tga_r_knee}
  right_ankle: {site: tga_r_ankle}
  right_toe: {site: tga_r_toe}
  mid_torso: {site: tga_mid_torso}
  neck: {site: tga_neck}
  head: {site: tga_head}
  left_shoulder: {site: tga_l_shoulder}
  left_elbow: {site: tga_l_elbow}
  left_wrist: {site: tga_l_wrist}
  left_finger: {site: tga_l_finger}
  right_shoulder: {site: tga_r_shoulder}
  right_elbow: {site: tga_r_elbow}
  right_wrist: {site: tga_r_wrist}
  right_finger: {site: tga_r_finger}
