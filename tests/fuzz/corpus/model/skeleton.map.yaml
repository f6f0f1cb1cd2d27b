name: fuzz
joints:
  root: Root
  left_hip: LeftHip
  left_knee: LeftKnee
  left_ankle: LeftAnkle
  left_toe: LeftToe
  right_hip: RightHip
  right_knee: RightKnee
  right_ankle: RightAnkle
  right_toe: RightToe
  mid_torso: [Spine, Spine1]
  neck: Neck
  head: Head
  left_shoulder: LeftShoulder
  left_elbow: LeftElbow
  left_wrist: LeftWrist
  left_finger: {joint: LeftWrist, offset: [0, -8, 0]}
  right_shoulder: RightShoulder
  right_elbow: RightElbow
  right_wrist: RightWrist
  right_finger: {joint: RightWrist, offset: [0, -8, 0]}
