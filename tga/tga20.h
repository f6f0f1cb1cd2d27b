// The TGA-20 body model (paper Fig. 5a; docs/method.md s.1).
// Index = paper joint number - 1.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products and rotations on Vec3 everywhere
#include <array>
#include <string_view>
#include <vector>

namespace tga {

using Vec3 = Eigen::Vector3d;

enum Tga20Joint : int {
  kRoot,
  kLeftHip,
  kLeftKnee,
  kLeftAnkle,
  kLeftToe,
  kRightHip,
  kRightKnee,
  kRightAnkle,
  kRightToe,
  kMidTorso,
  kNeck,
  kHead,
  kLeftShoulder,
  kLeftElbow,
  kLeftWrist,
  kLeftFinger,
  kRightShoulder,
  kRightElbow,
  kRightWrist,
  kRightFinger,
};
inline constexpr int kTga20JointCount = 20;
inline constexpr int kTga20BoneCount = 19;

std::string_view tga20_name(int joint);
// -1 when the name is not a TGA-20 joint name.
int tga20_index(std::string_view name);
// Parent along the chains from the anchors (1 -> 10 -> 11); -1 for the root.
int tga20_parent(int joint);

// The kinematic chains grown from the anchors (docs/method.md s.1): the
// spine from the root to the neck, the legs from the root, head and arms
// from the neck. joints[0] is the chain's anchor.
struct Tga20Chain {
  std::string_view name;
  std::vector<int> joints;
};
const std::vector<Tga20Chain>& tga20_chains();

}  // namespace tga
