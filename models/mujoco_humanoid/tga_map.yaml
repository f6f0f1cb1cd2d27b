# TGA-20 landmarks on MuJoCo's own humanoid (/usr/share/mujoco/model/humanoid/humanoid.xml,
# from libmujoco-samples): bodies with offsets in their frames (m). It has no wrist joint
# and no fingers: the wrist is the hand's centre and the finger its tip.
robot: humanoid
landmarks:
  root: {body: pelvis}
  left_hip: {body: left_thigh}
  left_knee: {body: left_shin, offset: [0, 0, 0.02]}
  left_ankle: {body: left_foot, offset: [0, 0, 0.06]}
  left_toe: {body: left_foot, offset: [0.14, 0.03, 0]}
  right_hip: {body: right_thigh}
  right_knee: {body: right_shin, offset: [0, 0, 0.02]}
  right_ankle: {body: right_foot, offset: [0, 0, 0.06]}
  right_toe: {body: right_foot, offset: [0.14, -0.03, 0]}
  mid_torso: {body: lower_waist, offset: [0, 0, 0.065]}
  neck: {body: torso, offset: [0, 0, 0.06]}
  head: {body: head}
  left_shoulder: {body: left_upper_arm}
  left_elbow: {body: left_lower_arm}
  left_wrist: {body: left_hand}
  left_finger: {body: left_hand, offset: [0.023, -0.023, 0.023]}
  right_shoulder: {body: right_upper_arm}
  right_elbow: {body: right_lower_arm}
  right_wrist: {body: right_hand}
  right_finger: {body: right_hand, offset: [0.023, 0.023, 0.023]}
