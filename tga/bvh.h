// BVH (Biovision hierarchy) reading, forward kinematics and writing.
#pragma once
#include <Eigen/Geometry>
#include <string>
#include <string_view>
#include <vector>

#include "tga/recording.h"

namespace tga {

enum class BvhChannel : unsigned char { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

struct BvhJoint {
  std::string name;  // End Sites are named "<parent>_End"
  int parent = -1;   // index into BvhSkeleton::joints, parents come first
  Vec3 offset = Vec3::Zero();
  std::vector<BvhChannel> channels;  // in file order; empty for End Sites
  int first_channel = 0;             // index of channels[0] in a frame's values
  bool end_site = false;
};

struct BvhSkeleton {
  std::vector<BvhJoint> joints;
  int channel_count = 0;
  int index(std::string_view name) const;  // -1 if absent
  // Appends a point rigidly attached to `parent` (e.g. a hand tip that the
  // file lacks); it moves with the parent's frame.
  int add_site(int parent, std::string name, const Vec3& offset);
};

// Immutable description + one row of channel values per frame (degrees for
// rotations, file units for positions).
struct BvhClip {
  BvhSkeleton skeleton;
  int frames = 0;
  double frame_time = 0;       // seconds
  std::vector<double> values;  // frames * channel_count
  const double* frame(int f) const { return values.data() + static_cast<size_t>(f) * skeleton.channel_count; }
};

// Full grammar: ROOT (one or more), JOINT, End Site, OFFSET, CHANNELS in any
// order, MOTION, Frames, Frame Time; any whitespace and line endings.
// `source` names the file in errors.
BvhClip parse_bvh(std::string_view text, const std::string& source);
BvhClip read_bvh(const std::string& path);
std::string format_bvh(const BvhClip& clip);

// Local transform of every joint for one frame. Position channels replace
// the OFFSET (on any joint, as Blender reads them); rotations compose in
// channel order.
struct BvhPose {
  std::vector<Eigen::Quaterniond> rotation;
  std::vector<Vec3> translation;
};
void bvh_local_pose(const BvhSkeleton& skel, const double* values, BvhPose& pose);
// World positions of all joints in file units and axes.
void bvh_world_positions(const BvhSkeleton& skel, const BvhPose& pose, std::vector<Vec3>& out);

// Samples the clip at k / rate_hz (rate_hz <= 0: the clip's own frames),
// interpolating local rotations as quaternions (shortest arc) so Euler
// wrap-arounds and bone lengths survive; converts to metres, z up.
Recording bvh_to_recording(const BvhClip& clip, double metres_per_unit, UpAxis up, double rate_hz);

// Encodes a TGA-20 recording as a BVH clip (centimetres, y up). Rotations
// are derived from bone directions (joints with several children, root and
// neck, take the frame their children span); the rest pose has the mean
// bone lengths, and every joint also carries position channels (which
// replace the OFFSET, as Bandai's files do) for what rotations cannot say:
// bones that stretch, a pelvis that is not rigid. Decoding is exact.
struct Tga20BvhEncoding {
  BvhClip clip;
  double max_position_error = 0;  // metres, after decoding again (rounding only)
};
Tga20BvhEncoding encode_tga20_bvh(const Recording& tga20);

// The TGA-20 skeleton as a BVH hierarchy: joints in TGA-20 order, named as
// tga20_name(); root with 6 channels, the others with 3 (ZXY); End Sites on
// toes, head and fingers. Offsets in file units and axes, per joint from its
// TGA-20 parent (offsets[0] unused); end_sites[j] for the three leaf kinds.
// position_channels: the non-root joints get 6 channels instead of 3.
BvhSkeleton tga20_bvh_skeleton(const std::array<Vec3, kTga20JointCount>& offsets,
                               const std::array<Vec3, kTga20JointCount>& end_sites, bool position_channels = false);

// Rotation of the ZXY channel order (R = Rz Rx Ry), degrees; and its inverse.
Eigen::Matrix3d rotation_zxy_deg(const Vec3& zxy_deg);
Vec3 zxy_deg_from_rotation(const Eigen::Matrix3d& r);

}  // namespace tga
