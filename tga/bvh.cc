#include "tga/bvh.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>

#include "tga/error.h"
#include "tga/limits.h"
#include "tga/text_util.h"

namespace tga {

namespace {

constexpr double kDeg = M_PI / 180.0;

using text::is_space;

// Whitespace tokenizer that counts lines for CR, LF and CRLF alike.
class Lexer {
 public:
  Lexer(std::string_view text, const std::string& source) : s_(text), src_(source) {}

  std::string_view next() {
    skip_space();
    if (pos_ >= s_.size()) return {};
    token_line_ = line_;
    size_t start = pos_;
    if (s_[pos_] == '{' || s_[pos_] == '}') return s_.substr(pos_++, 1);
    while (pos_ < s_.size() && !is_space(s_[pos_]) && s_[pos_] != '{' && s_[pos_] != '}') ++pos_;
    return s_.substr(start, pos_ - start);
  }

  // The rest of the current line (joint names may hold spaces), trimmed;
  // a trailing '{' is left for next().
  std::string_view rest_of_line() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t')) ++pos_;
    token_line_ = line_;
    size_t start = pos_;
    while (pos_ < s_.size() && s_[pos_] != '\n' && s_[pos_] != '\r' && s_[pos_] != '{') ++pos_;
    size_t end = pos_;
    while (end > start && is_space(s_[end - 1])) --end;
    return s_.substr(start, end - start);
  }

  // The rest of the current line, raw, moving to the start of the next.
  std::string_view take_line() {
    size_t start = pos_;
    while (pos_ < s_.size() && s_[pos_] != '\n' && s_[pos_] != '\r') ++pos_;
    std::string_view out = s_.substr(start, pos_ - start);
    token_line_ = line_;
    if (pos_ < s_.size()) {
      if (s_[pos_] == '\r' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '\n') ++pos_;
      ++pos_;
      ++line_;
    }
    return out;
  }

  bool at_end() const { return pos_ >= s_.size(); }
  int line() const { return token_line_; }

  [[noreturn]] void fail(const std::string& what) const { throw InputError(src_, token_line_, what); }

  void expect(std::string_view want) {
    std::string_view t = next();
    if (t != want) fail("expected '" + std::string(want) + "', found " + describe(t));
  }

  static std::string describe(std::string_view t) {
    return t.empty() ? std::string("end of file") : "'" + std::string(t.substr(0, 40)) + "'";
  }

  double number(const char* what) {
    std::string_view t = next();
    double v = 0;
    if (!parse_double(t, v)) fail(std::string("expected a number for ") + what + ", found " + describe(t));
    return v;
  }

  static bool parse_double(std::string_view t, double& v) { return text::parse_number(t, v) && std::isfinite(v); }

 private:
  void skip_space() {
    while (pos_ < s_.size() && is_space(s_[pos_])) {
      if (s_[pos_] == '\n' || (s_[pos_] == '\r' && (pos_ + 1 >= s_.size() || s_[pos_ + 1] != '\n'))) ++line_;
      ++pos_;
    }
  }

  std::string_view s_;
  const std::string& src_;
  size_t pos_ = 0;
  int line_ = 1;
  int token_line_ = 1;
};

bool channel_from_name(std::string_view t, BvhChannel& c) {
  static constexpr std::pair<std::string_view, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::Xposition}, {"Yposition", BvhChannel::Yposition}, {"Zposition", BvhChannel::Zposition},
      {"Xrotation", BvhChannel::Xrotation}, {"Yrotation", BvhChannel::Yrotation}, {"Zrotation", BvhChannel::Zrotation},
  };
  for (const auto& [name, ch] : kNames)
    if (name == t) return c = ch, true;
  return false;
}

std::string_view channel_name(BvhChannel c) {
  static constexpr std::string_view kNames[] = {"Xposition", "Yposition", "Zposition",
                                                "Xrotation", "Yrotation", "Zrotation"};
  return kNames[static_cast<int>(c)];
}

void parse_joint(Lexer& lx, BvhSkeleton& skel, int parent, int depth) {
  if (depth > 1000) lx.fail("joints nested more than 1000 deep");
  BvhJoint joint;
  joint.name = std::string(lx.rest_of_line());
  if (joint.name.empty()) lx.fail("joint without a name");
  if (skel.index(joint.name) >= 0) lx.fail("joint name '" + joint.name + "' used twice");
  // Bounded first: name lookups are linear, so joints x joints stays small.
  if (skel.joints.size() >= static_cast<size_t>(limits::kMaxJoints))
    lx.fail("more than " + std::to_string(limits::kMaxJoints) +
            " joints and end sites (joint limit, docs/formats.md Limits)");
  joint.parent = parent;
  lx.expect("{");
  const int self = static_cast<int>(skel.joints.size());
  skel.joints.push_back(joint);
  bool have_offset = false, have_channels = false;
  for (;;) {
    std::string_view t = lx.next();
    if (t == "OFFSET") {
      Vec3 o;
      for (int k = 0; k < 3; ++k) o[k] = lx.number("OFFSET");
      skel.joints[static_cast<size_t>(self)].offset = o;
      have_offset = true;
    } else if (t == "CHANNELS") {
      if (have_channels) lx.fail("second CHANNELS line for joint '" + joint.name + "'");
      std::string_view nt = lx.next();
      int n = -1;
      auto r = std::from_chars(nt.data(), nt.data() + nt.size(), n);
      if (r.ec != std::errc() || r.ptr != nt.data() + nt.size() || n < 0 || n > 6)
        lx.fail("expected a channel count from 0 to 6, found " + Lexer::describe(nt));
      auto& j = skel.joints[static_cast<size_t>(self)];
      j.first_channel = skel.channel_count;
      for (int k = 0; k < n; ++k) {
        std::string_view cn = lx.next();
        BvhChannel c;
        if (!channel_from_name(cn, c))
          lx.fail("expected a channel name (Xposition ... Zrotation), found " + Lexer::describe(cn) + " (CHANNELS " +
                  std::to_string(n) + " of joint '" + joint.name + "')");
        if (std::find(j.channels.begin(), j.channels.end(), c) != j.channels.end())
          lx.fail("channel " + std::string(cn) + " repeated in joint '" + joint.name + "'");
        j.channels.push_back(c);
      }
      skel.channel_count += n;
      have_channels = true;
    } else if (t == "JOINT") {
      parse_joint(lx, skel, self, depth + 1);
    } else if (t == "End") {
      lx.expect("Site");
      BvhJoint site;
      site.name = skel.joints[static_cast<size_t>(self)].name + "_End";
      site.parent = self;
      site.end_site = true;
      site.first_channel = skel.channel_count;
      lx.expect("{");
      lx.expect("OFFSET");
      for (int k = 0; k < 3; ++k) site.offset[k] = lx.number("End Site OFFSET");
      lx.expect("}");
      if (skel.index(site.name) >= 0) lx.fail("End Site name '" + site.name + "' collides with a joint");
      if (skel.joints.size() >= static_cast<size_t>(limits::kMaxJoints))
        lx.fail("more than " + std::to_string(limits::kMaxJoints) +
                " joints and end sites (joint limit, docs/formats.md Limits)");
      skel.joints.push_back(site);
    } else if (t == "}") {
      break;
    } else {
      lx.fail("expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint '" + joint.name + "', found " +
              Lexer::describe(t));
    }
  }
  if (!have_offset) lx.fail("joint '" + joint.name + "' has no OFFSET");
}

Eigen::Quaterniond axis_rotation(BvhChannel c, double deg) {
  const double a = deg * kDeg;
  switch (c) {
    case BvhChannel::Xrotation: return Eigen::Quaterniond(Eigen::AngleAxisd(a, Vec3::UnitX()));
    case BvhChannel::Yrotation: return Eigen::Quaterniond(Eigen::AngleAxisd(a, Vec3::UnitY()));
    default: return Eigen::Quaterniond(Eigen::AngleAxisd(a, Vec3::UnitZ()));
  }
}

}  // namespace

int BvhSkeleton::index(std::string_view name) const {
  for (size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return static_cast<int>(j);
  return -1;
}

int BvhSkeleton::add_site(int parent, std::string name, const Vec3& offset) {
  BvhJoint site;
  site.name = std::move(name);
  site.parent = parent;
  site.offset = offset;
  site.end_site = true;
  site.first_channel = channel_count;
  joints.push_back(site);
  return static_cast<int>(joints.size()) - 1;
}

BvhClip parse_bvh(std::string_view text, const std::string& source) {
  Lexer lx(text, source);
  BvhClip clip;
  lx.expect("HIERARCHY");
  std::string_view t = lx.next();
  if (t != "ROOT") lx.fail("expected 'ROOT', found " + Lexer::describe(t));
  while (t == "ROOT") {
    parse_joint(lx, clip.skeleton, -1, 0);
    t = lx.next();
  }
  if (t != "MOTION") lx.fail("expected 'MOTION' or another 'ROOT', found " + Lexer::describe(t));
  t = lx.next();
  if (t == "Frames")
    lx.expect(":");
  else if (t != "Frames:")
    lx.fail("expected 'Frames:', found " + Lexer::describe(t));
  std::string_view nt = lx.next();
  auto r = std::from_chars(nt.data(), nt.data() + nt.size(), clip.frames);
  if (r.ec != std::errc() || r.ptr != nt.data() + nt.size() || clip.frames < 0)
    lx.fail("expected a frame count, found " + Lexer::describe(nt));
  limits::require_count(clip.frames, limits::kMaxFrames, source, lx.line(), "Frames", "frames");
  lx.expect("Frame");
  t = lx.next();
  if (t == "Time")
    lx.expect(":");
  else if (t != "Time:")
    lx.fail("expected 'Time:', found " + Lexer::describe(t));
  clip.frame_time = lx.number("Frame Time");
  if (clip.frame_time <= 0) lx.fail("Frame Time must be positive");
  // The rate and the clip's length bound all later work (resampling).
  limits::require_range(clip.frame_time, 1 / limits::kMaxRateHz, 1 / limits::kMinRateHz, source, lx.line(),
                        "Frame Time", "s", "frame rate limit 1 .. 10000 Hz");
  limits::require_range(clip.frames * clip.frame_time, 0, limits::kMaxDurationS, source, lx.line(),
                        "Frames x Frame Time", "s", "duration limit");
  const int header_line = lx.line();
  lx.take_line();  // rest of the Frame Time line

  const int nch = clip.skeleton.channel_count;
  // A header may claim any frame count: reserve no more than the text can hold.
  clip.values.reserve(std::min(static_cast<size_t>(clip.frames) * static_cast<size_t>(nch), text.size() / 2));
  int frame = 0;
  while (!lx.at_end()) {
    std::string_view line = lx.take_line();
    const int line_no = lx.line();
    size_t p = 0;
    int count = 0;
    while (true) {
      while (p < line.size() && is_space(line[p])) ++p;
      if (p >= line.size()) break;
      size_t q = p;
      while (q < line.size() && !is_space(line[q])) ++q;
      std::string_view tok = line.substr(p, q - p);
      if (frame >= clip.frames)
        throw InputError(source, line_no, "more motion data than 'Frames: " + std::to_string(clip.frames) + "'");
      double v;
      if (!Lexer::parse_double(tok, v))
        throw InputError(source, line_no,
                         "frame " + std::to_string(frame) + ", channel " + std::to_string(count) +
                             ": expected a finite number, found " + Lexer::describe(tok));
      if (count < nch) clip.values.push_back(v);
      ++count;
      p = q;
    }
    if (count == 0) continue;
    if (count != nch)
      throw InputError(source, line_no,
                       "frame " + std::to_string(frame) + " has " + std::to_string(count) + " values, expected " +
                           std::to_string(nch) + " (channels in HIERARCHY)");
    ++frame;
  }
  if (frame != clip.frames)
    throw InputError(
        source, header_line,
        "'Frames: " + std::to_string(clip.frames) + "' but the file holds " + std::to_string(frame) + " frames");
  return clip;
}

BvhClip read_bvh(const std::string& path) { return parse_bvh(read_file(path), path); }

std::string format_bvh(const BvhClip& clip) {
  const auto& joints = clip.skeleton.joints;
  std::vector<std::vector<int>> children(joints.size());
  for (size_t j = 0; j < joints.size(); ++j)
    if (joints[j].parent >= 0) children[static_cast<size_t>(joints[j].parent)].push_back(static_cast<int>(j));
  std::string out = "HIERARCHY\n";
  std::vector<int> channel_order;  // source channel index, in the order written
  char buf[160];
  std::function<void(int, int)> emit = [&](int j, int depth) {
    const auto& jt = joints[static_cast<size_t>(j)];
    std::string ind(static_cast<size_t>(depth), '\t');
    const Vec3& o = jt.offset;
    if (jt.end_site) {
      std::snprintf(buf, sizeof buf, "%sEnd Site\n%s{\n%s\tOFFSET %.6f %.6f %.6f\n%s}\n", ind.c_str(), ind.c_str(),
                    ind.c_str(), o.x(), o.y(), o.z(), ind.c_str());
      out += buf;
      return;
    }
    out += ind + (jt.parent < 0 ? "ROOT " : "JOINT ") + jt.name + "\n" + ind + "{\n";
    std::snprintf(buf, sizeof buf, "%s\tOFFSET %.6f %.6f %.6f\n", ind.c_str(), o.x(), o.y(), o.z());
    out += buf;
    out += ind + "\tCHANNELS " + std::to_string(jt.channels.size());
    for (size_t k = 0; k < jt.channels.size(); ++k) {
      out += " " + std::string(channel_name(jt.channels[k]));
      channel_order.push_back(jt.first_channel + static_cast<int>(k));
    }
    out += "\n";
    for (int c : children[static_cast<size_t>(j)]) emit(c, depth + 1);
    out += ind + "}\n";
  };
  for (size_t j = 0; j < joints.size(); ++j)
    if (joints[j].parent < 0) emit(static_cast<int>(j), 0);
  std::snprintf(buf, sizeof buf, "MOTION\nFrames: %d\nFrame Time: %.8f\n", clip.frames, clip.frame_time);
  out += buf;
  out.reserve(out.size() + static_cast<size_t>(clip.frames) * channel_order.size() * 11);
  for (int f = 0; f < clip.frames; ++f) {
    const double* v = clip.frame(f);
    for (size_t k = 0; k < channel_order.size(); ++k) {
      int n = std::snprintf(buf, sizeof buf, k ? " %.6f" : "%.6f", v[channel_order[k]]);
      out.append(buf, static_cast<size_t>(n));
    }
    out += "\n";
  }
  return out;
}

void bvh_local_pose(const BvhSkeleton& skel, const double* values, BvhPose& pose) {
  const size_t n = skel.joints.size();
  pose.rotation.resize(n);
  pose.translation.resize(n);
  for (size_t j = 0; j < n; ++j) {
    const BvhJoint& jt = skel.joints[j];
    Vec3 t = jt.offset;
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    for (size_t k = 0; k < jt.channels.size(); ++k) {
      const double v = values[jt.first_channel + static_cast<int>(k)];
      const BvhChannel c = jt.channels[k];
      if (c <= BvhChannel::Zposition)
        t[static_cast<int>(c)] = v;
      else
        q = q * axis_rotation(c, v);
    }
    pose.rotation[j] = q;
    pose.translation[j] = t;
  }
}

void bvh_world_positions(const BvhSkeleton& skel, const BvhPose& pose, std::vector<Vec3>& out) {
  const size_t n = skel.joints.size();
  std::vector<Eigen::Quaterniond> world(n);
  out.resize(n);
  for (size_t j = 0; j < n; ++j) {
    const int p = skel.joints[j].parent;
    if (p < 0) {
      world[j] = pose.rotation[j];
      out[j] = pose.translation[j];
    } else {
      const auto pp = static_cast<size_t>(p);
      world[j] = world[pp] * pose.rotation[j];
      out[j] = out[pp] + world[pp] * pose.translation[j];
    }
  }
}

Recording bvh_to_recording(const BvhClip& clip, double scale, UpAxis up, double rate_hz) {
  const BvhSkeleton& skel = clip.skeleton;
  const int J = static_cast<int>(skel.joints.size());
  const double src_rate = 1.0 / clip.frame_time;
  Recording rec;
  rec.frame_rate_hz = rate_hz > 0 ? rate_hz : src_rate;
  for (const auto& j : skel.joints) rec.joint_names.push_back(j.name);
  if (clip.frames == 0) return rec;

  const bool same_rate = rate_hz <= 0 || std::abs(rate_hz - src_rate) < 1e-9 * src_rate;
  const double span = (clip.frames - 1) * clip.frame_time;
  // A clip built in code skips parse_bvh's bounds: the work is checked here.
  limits::require_motion_work(span, same_rate ? src_rate : rate_hz, J, "BVH",
                              same_rate ? "Frame Time" : "resampling rate");
  if (!same_rate) limits::require_rate_hz(rate_hz, "BVH", 0, "resampling rate");
  const int n_out = same_rate ? clip.frames : static_cast<int>(std::floor(span * rate_hz + 1e-9)) + 1;
  rec.positions.resize(static_cast<size_t>(n_out) * static_cast<size_t>(J));

  BvhPose a, b, mix;
  int loaded = -1;
  std::vector<Vec3> world;
  auto emit = [&](int k, const BvhPose& pose) {
    bvh_world_positions(skel, pose, world);
    for (int j = 0; j < J; ++j) rec.at(k, j) = scale * to_z_up(world[static_cast<size_t>(j)], up);
  };
  for (int k = 0; k < n_out; ++k) {
    if (same_rate) {
      bvh_local_pose(skel, clip.frame(k), a);
      emit(k, a);
      continue;
    }
    const double x = k / rate_hz * src_rate;
    const int i = std::min(static_cast<int>(std::floor(x)), clip.frames - 1);
    const int i1 = std::min(i + 1, clip.frames - 1);
    const double w = x - i;
    if (loaded != i) {
      bvh_local_pose(skel, clip.frame(i), a);
      bvh_local_pose(skel, clip.frame(i1), b);
      loaded = i;
    }
    mix.rotation.resize(static_cast<size_t>(J));
    mix.translation.resize(static_cast<size_t>(J));
    for (size_t j = 0; j < static_cast<size_t>(J); ++j) {
      mix.rotation[j] = a.rotation[j].slerp(w, b.rotation[j]);  // Eigen's slerp takes the shorter arc
      mix.translation[j] = (1 - w) * a.translation[j] + w * b.translation[j];
    }
    emit(k, mix);
  }
  return rec;
}

Eigen::Matrix3d rotation_zxy_deg(const Vec3& zxy) {
  return (Eigen::AngleAxisd(zxy[0] * kDeg, Vec3::UnitZ()) * Eigen::AngleAxisd(zxy[1] * kDeg, Vec3::UnitX()) *
          Eigen::AngleAxisd(zxy[2] * kDeg, Vec3::UnitY()))
      .toRotationMatrix();
}

Vec3 zxy_deg_from_rotation(const Eigen::Matrix3d& r) {
  // R = Rz(a) Rx(b) Ry(c): R(2,1) = sin b, R(2,0) = -cos b sin c, R(2,2) = cos b cos c,
  // R(0,1) = -sin a cos b, R(1,1) = cos a cos b.
  const double sb = std::clamp(r(2, 1), -1.0, 1.0);
  const double b = std::asin(sb);
  double a, c;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = std::atan2(-r(0, 1), r(1, 1));
    c = std::atan2(-r(2, 0), r(2, 2));
  } else {  // gimbal lock: put the whole yaw on z
    a = std::atan2(r(1, 0), r(0, 0));
    c = 0;
  }
  return Vec3(a, b, c) / kDeg;
}

// TGA-20 <-> BVH: the skeleton layout and the encoder of positions into
// joint rotations.

namespace {

bool is_leaf(int j) { return j == kLeftToe || j == kRightToe || j == kHead || j == kLeftFinger || j == kRightFinger; }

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
    jt.channels = j == kRoot || position_channels ? std::vector<C>{C::Xposition, C::Yposition, C::Zposition,
                                                                   C::Zrotation, C::Xrotation, C::Yrotation}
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
  for (int j = 0; j < kTga20JointCount; ++j)
    offsets[static_cast<size_t>(j)] = kCm * c.transpose() * rest[static_cast<size_t>(j)];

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
