#include "tga/skeleton_map.h"

#include <algorithm>

#include "tga/error.h"
#include "tga/yaml_util.h"

namespace tga {

namespace {

// Built-in maps are written in the same YAML a user writes, so one parser
// serves both and `ginga info --show-map` can print them as examples.
constexpr const char* kBuiltinMaps[] = {
    R"(name: cmu
joints:
  root: Hips
  left_hip: LeftHip
  left_knee: LeftKnee
  left_ankle: LeftAnkle
  left_toe: LeftToe
  right_hip: RightHip
  right_knee: RightKnee
  right_ankle: RightAnkle
  right_toe: RightToe
  mid_torso: Chest
  neck: Neck
  head: [Head, Head_End]
  left_shoulder: LeftShoulder
  left_elbow: LeftElbow
  left_wrist: LeftWrist
  left_finger: LFingers_End
  right_shoulder: RightShoulder
  right_elbow: RightElbow
  right_wrist: RightWrist
  right_finger: RFingers_End
)",
    R"(name: cmu-motionbuilder
joints:
  root: Hips
  left_hip: LeftUpLeg
  left_knee: LeftLeg
  left_ankle: LeftFoot
  left_toe: LeftToeBase
  right_hip: RightUpLeg
  right_knee: RightLeg
  right_ankle: RightFoot
  right_toe: RightToeBase
  mid_torso: Spine
  neck: Neck1
  head: [Head, Head_End]
  left_shoulder: LeftArm
  left_elbow: LeftForeArm
  left_wrist: LeftHand
  left_finger: LeftHandIndex1_End
  right_shoulder: RightArm
  right_elbow: RightForeArm
  right_wrist: RightHand
  right_finger: RightHandIndex1_End
)",
    R"(name: mixamo
joints:
  root: Hips
  left_hip: LeftUpLeg
  left_knee: LeftLeg
  left_ankle: LeftFoot
  left_toe: LeftToeBase
  right_hip: RightUpLeg
  right_knee: RightLeg
  right_ankle: RightFoot
  right_toe: RightToeBase
  mid_torso: Spine1
  neck: Neck
  head: Head
  left_shoulder: LeftArm
  left_elbow: LeftForeArm
  left_wrist: LeftHand
  left_finger: LeftHandIndex1
  right_shoulder: RightArm
  right_elbow: RightForeArm
  right_wrist: RightHand
  right_finger: RightHandIndex1
)",
    R"(name: bandai-namco
joints:
  root: Hips
  left_hip: UpperLeg_L
  left_knee: LowerLeg_L
  left_ankle: Foot_L
  left_toe: Toes_L
  right_hip: UpperLeg_R
  right_knee: LowerLeg_R
  right_ankle: Foot_R
  right_toe: Toes_R
  mid_torso: Spine
  neck: Neck
  head: {joint: Head, offset: [10, 0, 0]}
  left_shoulder: UpperArm_L
  left_elbow: LowerArm_L
  left_wrist: Hand_L
  left_finger: {joint: Hand_L, offset: [9, 0, 0]}
  right_shoulder: UpperArm_R
  right_elbow: LowerArm_R
  right_wrist: Hand_R
  right_finger: {joint: Hand_R, offset: [-9, 0, 0]}
)",
    R"(name: music-to-dance
joints:
  root: [left_hip, right_hip]
  left_hip: left_hip
  left_knee: left_knee
  left_ankle: left_ankle
  left_toe: left_toe
  right_hip: right_hip
  right_knee: right_knee
  right_ankle: right_ankle
  right_toe: right_toe
  mid_torso: spine_base
  neck: [left_shoulder, right_shoulder]
  head: [head_0, head_1]
  left_shoulder: left_shoulder
  left_elbow: left_elbow
  left_wrist: left_wrist
  left_finger: left_hand
  right_shoulder: right_shoulder
  right_elbow: right_elbow
  right_wrist: right_wrist
  right_finger: right_hand
)",
    R"(name: tga20
joints:
  root: root
  left_hip: left_hip
  left_knee: left_knee
  left_ankle: left_ankle
  left_toe: left_toe
  right_hip: right_hip
  right_knee: right_knee
  right_ankle: right_ankle
  right_toe: right_toe
  mid_torso: mid_torso
  neck: neck
  head: head
  left_shoulder: left_shoulder
  left_elbow: left_elbow
  left_wrist: left_wrist
  left_finger: left_finger
  right_shoulder: right_shoulder
  right_elbow: right_elbow
  right_wrist: right_wrist
  right_finger: right_finger
)",
};

std::string scalar(const YAML::Node& n, const std::string& src, const std::string& field) {
  if (!n.IsScalar() || n.Scalar().empty())
    throw InputError(src, yaml_line(n), field + ": expected a source joint name");
  return n.Scalar();
}

std::string_view strip_namespace(std::string_view s) {
  const size_t p = s.rfind(':');
  return p == std::string_view::npos ? s : s.substr(p + 1);
}

}  // namespace

SkeletonMap parse_skeleton_map(const std::string& text, const std::string& src) {
  const YAML::Node root = load_yaml(text, src);
  if (!root.IsMap()) throw InputError(src, 0, "expected a map with 'name' and 'joints'");
  SkeletonMap map;
  map.origin = src;
  map.name = root["name"] && root["name"].IsScalar() ? root["name"].Scalar() : src;
  const YAML::Node joints = root["joints"];
  if (!joints || !joints.IsMap()) throw InputError(src, yaml_line(root), "'joints': expected a map of TGA-20 joint names");
  std::array<bool, kTga20JointCount> seen{};
  for (const auto& kv : joints) {
    const std::string key = kv.first.as<std::string>();
    const int j = tga20_index(key);
    if (j < 0) throw InputError(src, yaml_line(kv.first), "'" + key + "' is not a TGA-20 joint name (e.g. root, left_hip, right_finger)");
    const std::string field = "joints." + key;
    SkeletonMapEntry& e = map.joints[static_cast<size_t>(j)];
    const YAML::Node& v = kv.second;
    if (v.IsScalar()) {
      e.sources.push_back(scalar(v, src, field));
    } else if (v.IsSequence()) {
      if (v.size() == 0) throw InputError(src, yaml_line(v), field + ": empty list");
      for (const auto& s : v) e.sources.push_back(scalar(s, src, field));
    } else if (v.IsMap()) {
      if (!v["joint"]) throw InputError(src, yaml_line(v), field + ": expected 'joint' (and optional 'offset')");
      e.sources.push_back(scalar(v["joint"], src, field + ".joint"));
      if (const YAML::Node o = v["offset"]) {
        if (!o.IsSequence() || o.size() != 3) throw InputError(src, yaml_line(o), field + ".offset: expected [x, y, z]");
        for (int k = 0; k < 3; ++k) {
          try {
            e.offset[k] = o[static_cast<size_t>(k)].as<double>();
          } catch (const YAML::Exception&) {
            throw InputError(src, yaml_line(o), field + ".offset: expected three numbers");
          }
          if (!std::isfinite(e.offset[k])) throw InputError(src, yaml_line(o), field + ".offset: not a finite number");
        }
        e.has_offset = true;
      }
    } else {
      throw InputError(src, yaml_line(v), field + ": expected a joint name, a list or {joint, offset}");
    }
    seen[static_cast<size_t>(j)] = true;
  }
  for (int j = 0; j < kTga20JointCount; ++j)
    if (!seen[static_cast<size_t>(j)])
      throw InputError(src, yaml_line(joints), "'joints' lacks TGA-20 joint '" + std::string(tga20_name(j)) + "'");
  return map;
}

SkeletonMap load_skeleton_map(const std::string& path) { return parse_skeleton_map(read_file(path), path); }

const std::vector<SkeletonMap>& builtin_skeleton_maps() {
  static const std::vector<SkeletonMap> maps = [] {
    std::vector<SkeletonMap> out;
    for (const char* text : kBuiltinMaps) {
      out.push_back(parse_skeleton_map(text, "built-in"));
      out.back().origin = "built-in";
    }
    return out;
  }();
  return maps;
}

const SkeletonMap& builtin_skeleton_map(std::string_view name) {
  for (const auto& m : builtin_skeleton_maps())
    if (m.name == name) return m;
  throw std::out_of_range("no built-in skeleton map '" + std::string(name) + "'");
}

int find_source_joint(const std::vector<std::string>& names, const std::string& want) {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == want) return static_cast<int>(i);
  for (size_t i = 0; i < names.size(); ++i)
    if (strip_namespace(names[i]) == want) return static_cast<int>(i);
  return -1;
}

namespace {
std::vector<std::string> missing_sources(const std::vector<std::string>& names, const SkeletonMap& map) {
  std::vector<std::string> missing;
  for (const auto& e : map.joints)
    for (const auto& s : e.sources)
      if (find_source_joint(names, s) < 0) missing.push_back(s);
  return missing;
}

std::string join(const std::vector<std::string>& v, size_t limit) {
  std::string out;
  for (size_t i = 0; i < v.size() && i < limit; ++i) out += (i ? ", " : "") + v[i];
  if (v.size() > limit) out += ", ... (" + std::to_string(v.size()) + " in all)";
  return out;
}
}  // namespace

const SkeletonMap& detect_skeleton_map(const std::vector<std::string>& names, const std::string& file) {
  const SkeletonMap* best = nullptr;
  std::vector<std::string> best_missing;
  for (const auto& map : builtin_skeleton_maps()) {
    auto missing = missing_sources(names, map);
    if (missing.empty()) return map;
    if (!best || missing.size() < best_missing.size()) best = &map, best_missing = missing;
  }
  throw InputError(file, 0,
                   "no built-in skeleton map fits (closest: '" + best->name + "', missing " + join(best_missing, 8) +
                       "); joints found: " + join(names, 40) + "; write a map and pass --map FILE");
}

Recording apply_skeleton_map(const Recording& source, const SkeletonMap& map, const std::string& file) {
  std::array<std::vector<int>, kTga20JointCount> idx;
  for (int j = 0; j < kTga20JointCount; ++j)
    for (const auto& s : map.joints[static_cast<size_t>(j)].sources) {
      const int i = find_source_joint(source.joint_names, s);
      if (i < 0)
        throw InputError(file, 0, "skeleton map '" + map.name + "': TGA joint '" + std::string(tga20_name(j)) +
                                      "' needs source joint '" + s + "', which the recording lacks; joints found: " +
                                      join(source.joint_names, 40));
      idx[static_cast<size_t>(j)].push_back(i);
    }
  Recording out;
  out.frame_rate_hz = source.frame_rate_hz;
  out.source = source.source;
  out.source.mapping = map.name;
  for (int j = 0; j < kTga20JointCount; ++j) out.joint_names.emplace_back(tga20_name(j));
  const int n = source.frames();
  out.positions.resize(static_cast<size_t>(n) * kTga20JointCount);
  for (int f = 0; f < n; ++f)
    for (int j = 0; j < kTga20JointCount; ++j) {
      Vec3 p = Vec3::Zero();
      for (int i : idx[static_cast<size_t>(j)]) p += source.at(f, i);
      out.at(f, j) = p / static_cast<double>(idx[static_cast<size_t>(j)].size());
    }
  return out;
}

}  // namespace tga
