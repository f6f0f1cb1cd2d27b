# TGA-20 landmarks on ginga_mini: each a site (or a body with an offset in its frame, m).
robot: ginga_mini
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
