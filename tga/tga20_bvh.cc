// TGA-20 <-> BVH: the skeleton layout and the encoder of positions into
// joint rotations.
#include <cmath>

#include "tga/bvh.h"

namespace tga {

namespace {

bool is_leaf(int j) {
  return j == kLeftToe || j == kRightToe || j == kHead || j == kLeftFinger || j == kRightFinger;
}

// Internal (z up) <- BVH (y up): v_internal = kC * v_bvh.
const Eigen::Matrix3d& axes_c() {
  static const Eigen::Matrix3d c = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();
  return c;
}

// Body frame of a joint with several children: columns (left, -forward, up)
// in internal axes, so that it is the identity for a body standing upright
// and facing -y (BVH: facing +z).
Eigen::Matrix3d body_frame(const Vec3& left_point, const Vec3& right_point, const Vec3& origin, const Vec3& up_point) {
  Vec3 left = (left_point - right_point).normalized();
  Vec3 up = up_point - origin;
  up = (up - up.dot(left) * left).normalized();
  Eigen::Matrix3d w;
  w.col(0) = left;
  w.col(1) = up.cross(left);
  w.col(2) = up;
  return w;
}

Eigen::Matrix3d frame_of(const Recording& r, int f, int j) {
  if (j == kRoot) return body_frame(r.at(f, kLeftHip), r.at(f, kRightHip), r.at(f, kRoot), r.at(f, kMidTorso));
  return body_frame(r.at(f, kLeftShoulder), r.at(f, kRightShoulder), r.at(f, kNeck), r.at(f, kHead));
}

// Smallest rotation taking direction a to direction b.
Eigen::Matrix3d min_rotation(const Vec3& a, const Vec3& b) {
  return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

}  // namespace

BvhSkeleton tga20_bvh_skeleton(const std::array<Vec3, kTga20JointCount>& offsets,
                               const std::array<Vec3, kTga20JointCount>& end_sites, bool position_channels) {
  using C = BvhChannel;
  BvhSkeleton skel;
  std::array<int, kTga20JointCount> at{};
  for (int j = 0; j < kTga20JointCount; ++j) {
    BvhJoint jt;
    jt.name = std::string(tga20_name(j));
    jt.parent = j == kRoot ? -1 : at[static_cast<size_t>(tga20_parent(j))];
    jt.offset = j == kRoot ? Vec3::Zero() : offsets[static_cast<size_t>(j)];
    jt.channels = j == kRoot || position_channels
                      ? std::vector<C>{C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation}
                      : std::vector<C>{C::Zrotation, C::Xrotation, C::Yrotation};
    jt.first_channel = skel.channel_count;
    skel.channel_count += static_cast<int>(jt.channels.size());
    at[static_cast<size_t>(j)] = static_cast<int>(skel.joints.size());
    skel.joints.push_back(jt);
    if (is_leaf(j)) skel.add_site(at[static_cast<size_t>(j)], jt.name + "_End", end_sites[static_cast<size_t>(j)]);
  }
  return skel;
}

Tga20BvhEncoding encode_tga20_bvh(const Recording& r) {
  const int n = r.frames();
  const Eigen::Matrix3d& c = axes_c();
  constexpr double kCm = 100.0;
  const auto lengths = tga20_segment_lengths(r);

  // Rest offsets (internal axes): children of the root and the neck keep the
  // mean shape they have in their parent's body frame; chains hang straight
  // down (legs, arms), go up (spine) or forward (feet).
  std::array<Vec3, kTga20JointCount> rest;
  rest.fill(Vec3::Zero());
  for (int j = 1; j < kTga20JointCount; ++j) {
    const int p = tga20_parent(j);
    Vec3 dir;
    if (p == kRoot || p == kNeck) {
      Vec3 sum = Vec3::Zero();
      for (int f = 0; f < n; ++f) sum += frame_of(r, f, p).transpose() * (r.at(f, j) - r.at(f, p));
      dir = sum.norm() > 0 ? sum.normalized() : Vec3::UnitZ();
    } else if (j == kLeftToe || j == kRightToe) {
      dir = -Vec3::UnitY();
    } else if (j == kNeck) {
      dir = Vec3::UnitZ();
    } else {
      dir = -Vec3::UnitZ();
    }
    rest[static_cast<size_t>(j)] = lengths[static_cast<size_t>(j)].mean * dir;
  }
  std::array<Vec3, kTga20JointCount> offsets, sites;
  sites.fill(Vec3::Zero());
  for (int j = 0; j < kTga20JointCount; ++j) offsets[static_cast<size_t>(j)] = kCm * c.transpose() * rest[static_cast<size_t>(j)];

  Tga20BvhEncoding enc;
  BvhClip& clip = enc.clip;
  clip.skeleton = tga20_bvh_skeleton(offsets, sites, true);
  clip.frames = n;
  clip.frame_time = 1.0 / r.frame_rate_hz;
  clip.values.assign(static_cast<size_t>(n) * static_cast<size_t>(clip.skeleton.channel_count), 0.0);

  // The single child that orients each chain joint (leaves: none).
  auto child_of = [](int j) {
    for (int k = j + 1; k < kTga20JointCount; ++k)
      if (tga20_parent(k) == j) return k;
    return -1;
  };
  std::array<Eigen::Matrix3d, kTga20JointCount> world;
  for (int f = 0; f < n; ++f) {
    double* v = clip.values.data() + static_cast<size_t>(f) * static_cast<size_t>(clip.skeleton.channel_count);
    for (int j = 0; j < kTga20JointCount; ++j) {
      const int p = tga20_parent(j);
      const Eigen::Matrix3d parent = p < 0 ? Eigen::Matrix3d::Identity() : world[static_cast<size_t>(p)];
      Eigen::Matrix3d w;
      if (j == kRoot || j == kNeck) {
        w = frame_of(r, f, j);
      } else if (is_leaf(j)) {
        w = parent;
      } else {
        const int k = child_of(j);
        const Vec3 want = r.at(f, k) - r.at(f, j);
        w = want.norm() > 0 ? min_rotation(parent * rest[static_cast<size_t>(k)], want) * parent : parent;
      }
      world[static_cast<size_t>(j)] = w;
      const Eigen::Matrix3d local_bvh = c.transpose() * (parent.transpose() * w) * c;
      const int ch = clip.skeleton.joints[static_cast<size_t>(clip.skeleton.index(tga20_name(j)))].first_channel;
      // Position channels: the root's place, else the bone as the parent's frame sees it.
      const Vec3 local = j == kRoot ? r.at(f, kRoot) : Vec3(parent.transpose() * (r.at(f, j) - r.at(f, p)));
      const Vec3 pos = kCm * c.transpose() * local, e = zxy_deg_from_rotation(local_bvh);
      v[ch] = pos.x(), v[ch + 1] = pos.y(), v[ch + 2] = pos.z();
      v[ch + 3] = e[0], v[ch + 4] = e[1], v[ch + 5] = e[2];
    }
  }

  // Decode once to tell the user how far the fixed bone lengths moved points.
  const Recording back = bvh_to_recording(clip, 1.0 / kCm, UpAxis::y, 0);
  for (int f = 0; f < n; ++f)
    for (int j = 0; j < kTga20JointCount; ++j) {
      const int bj = back.joint_index(tga20_name(j));
      enc.max_position_error = std::max(enc.max_position_error, (back.at(f, bj) - r.at(f, j)).norm());
    }
  return enc;
}

}  // namespace tga
