#include "tga/tga20.h"

namespace tga {

namespace {
constexpr std::array<std::string_view, kTga20JointCount> kNames = {
    "root",        "left_hip",    "left_knee",      "left_ankle",  "left_toe",    "right_hip",     "right_knee",
    "right_ankle", "right_toe",   "mid_torso",      "neck",        "head",        "left_shoulder", "left_elbow",
    "left_wrist",  "left_finger", "right_shoulder", "right_elbow", "right_wrist", "right_finger",
};
// Legs and the spine grow from the root, head and arms from the neck.
constexpr std::array<int, kTga20JointCount> kParents = {
    -1,         kRoot,       kLeftHip, kLeftKnee,      kLeftAnkle,  kRoot,       kRightHip,
    kRightKnee, kRightAnkle, kRoot,    kMidTorso,      kNeck,       kNeck,       kLeftShoulder,
    kLeftElbow, kLeftWrist,  kNeck,    kRightShoulder, kRightElbow, kRightWrist,
};
}  // namespace

std::string_view tga20_name(int joint) { return kNames.at(static_cast<size_t>(joint)); }

int tga20_index(std::string_view name) {
  for (int j = 0; j < kTga20JointCount; ++j)
    if (kNames[static_cast<size_t>(j)] == name) return j;
  return -1;
}

int tga20_parent(int joint) { return kParents.at(static_cast<size_t>(joint)); }

const std::vector<Tga20Chain>& tga20_chains() {
  static const std::vector<Tga20Chain> c = {
      {"spine", {kRoot, kMidTorso, kNeck}},
      {"left leg", {kRoot, kLeftHip, kLeftKnee, kLeftAnkle, kLeftToe}},
      {"right leg", {kRoot, kRightHip, kRightKnee, kRightAnkle, kRightToe}},
      {"head", {kNeck, kHead}},
      {"left arm", {kNeck, kLeftShoulder, kLeftElbow, kLeftWrist, kLeftFinger}},
      {"right arm", {kNeck, kRightShoulder, kRightElbow, kRightWrist, kRightFinger}},
  };
  return c;
}

}  // namespace tga
