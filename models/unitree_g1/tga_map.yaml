# TGA-20 landmarks on MuJoCo Menagerie's Unitree G1 (../shared/robots/unitree_g1/g1.xml; see README.md).
# It has four sites only, so every landmark is a body with an offset in that body's frame (m).
# Joint centres: the hip's pitch, roll and yaw axes do not meet (up to 25 mm apart); its landmark is
# the point nearest all three, as the shoulder's and the wrist's. The G1 has no neck joint: neck and
# head are fixed points of the torso (the head chain has no DOF).
robot: g1_29dof_rev_1_0
landmarks:
  root: {body: pelvis, offset: [0.012, 0, -0.116]}                   # midway between the hip centres
  left_hip: {body: left_hip_pitch_link, offset: [0.012, 0.052, -0.013]}
  left_knee: {body: left_knee_link}                                 # on the knee axis
  left_ankle: {body: left_ankle_pitch_link, offset: [0, 0, -0.009]}  # between the pitch and roll axes (17.6 mm apart)
  left_toe: {body: left_ankle_roll_link, offset: [0.12, 0, -0.03]}   # between the front sole spheres, at their centres
  right_hip: {body: right_hip_pitch_link, offset: [0.012, -0.052, -0.013]}
  right_knee: {body: right_knee_link}
  right_ankle: {body: right_ankle_pitch_link, offset: [0, 0, -0.009]}
  right_toe: {body: right_ankle_roll_link, offset: [0.12, 0, -0.03]}
  mid_torso: {body: torso_link, offset: [0.005, 0, 0.05]}             # halfway from the root to the neck (moves with the waist)
  neck: {body: torso_link, offset: [0, 0, 0.25]}                     # between the shoulder centres
  head: {body: torso_link, offset: [0.008, 0, 0.384]}                # centre of the head mesh
  left_shoulder: {body: left_shoulder_pitch_link, offset: [0, 0.041, -0.007]}
  left_elbow: {body: left_elbow_link}                               # on the elbow axis
  left_wrist: {body: left_wrist_yaw_link, offset: [-0.023, 0, 0]}    # between the wrist pitch and yaw axes
  left_finger: {body: left_wrist_yaw_link, offset: [0.17, 0, 0]}     # tip of the rubber hand
  right_shoulder: {body: right_shoulder_pitch_link, offset: [0, -0.041, -0.007]}
  right_elbow: {body: right_elbow_link}
  right_wrist: {body: right_wrist_yaw_link, offset: [-0.023, 0, 0]}
  right_finger: {body: right_wrist_yaw_link, offset: [0.17, 0, 0]}
