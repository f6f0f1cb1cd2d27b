#include "tga/skeleton_map.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "tga/error.h"
#include "tga/yaml_util.h"

namespace tga {

namespace {

// Built-in maps are written in the same YAML a user writes, so one parser
// serves both. MotionBuilder's limb names, shared by CMU's MotionBuilder
// conversions and Mixamo (which differ in spine, head and hand tips):
constexpr const char* kMotionBuilderLimbs = R"(  root: Hips
  left_hip: LeftUpLeg
  left_knee: LeftLeg
  left_ankle: LeftFoot
  left_toe: LeftToeBase
  right_hip: RightUpLeg
  right_knee: RightLeg
  right_ankle: RightFoot
  right_toe: RightToeBase
  left_shoulder: LeftArm
  left_elbow: LeftForeArm
  left_wrist: LeftHand
  right_shoulder: RightArm
  right_elbow: RightForeArm
  right_wrist: RightHand
)";

// A map's own lines, then the lines it shares with others.
struct BuiltinMapText {
  const char* own;
  const char* shared = "";
};

constexpr BuiltinMapText kBuiltinMaps[] = {
    {R"(name: cmu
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
)"},
    {R"(name: cmu-motionbuilder
joints:
  mid_torso: Spine
  neck: Neck1
  head: [Head, Head_End]
  left_finger: LeftHandIndex1_End
  right_finger: RightHandIndex1_End
)",
     kMotionBuilderLimbs},
    {R"(name: mixamo
joints:
  mid_torso: Spine1
  neck: Neck
  head: Head
  left_finger: LeftHandIndex1
  right_finger: RightHandIndex1
)",
     kMotionBuilderLimbs},
    {R"(name: bandai-namco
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
)"},
    {R"(name: music-to-dance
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
)"},
};

std::string scalar(const YAML::Node& n, const std::string& src, const std::string& field) {
  if (!n.IsScalar() || n.Scalar().empty())
    throw InputError(src, yaml_line(n), field + ": expected a source joint name");
  return n.Scalar();
}

std::string closest_tga20_name(const std::string& key) {
  std::string best;
  for (int j = 0; j < kTga20JointCount; ++j) {
    const std::string n(tga20_name(j));
    if (best.empty() || edit_distance(key, n) < edit_distance(key, best)) best = n;
  }
  return best;
}

// A source joint name as YAML: plain when it is safe, else double-quoted.
std::string yaml_name(const std::string& s) {
  const bool plain = !s.empty() &&
                     std::all_of(s.begin(), s.end(),
                                 [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '.' || c == '-'; }) &&
                     s[0] != '-' && s[0] != '.';
  if (plain) return s;
  std::string q = "\"";
  for (char c : s) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return q + "\"";
}

std::string yaml_number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string_view strip_namespace(std::string_view s) {
  const size_t p = s.rfind(':');
  return p == std::string_view::npos ? s : s.substr(p + 1);
}

}  // namespace

SkeletonMap parse_skeleton_map(const std::string& text, const std::string& src) {
  const YAML::Node root = load_yaml(text, src);
  if (!root.IsMap()) throw InputError(src, 0, "expected a map with 'name' and 'joints'");
  require_known_keys(root, {"name", "joints"}, src);
  SkeletonMap map;
  map.origin = src;
  map.name = root["name"] && root["name"].IsScalar() ? root["name"].Scalar() : src;
  const YAML::Node joints = root["joints"];
  if (!joints || !joints.IsMap())
    throw InputError(src, yaml_line(root), "'joints': expected a map of TGA-20 joint names");
  std::array<bool, kTga20JointCount> seen{};
  for (const auto& kv : joints) {
    const std::string key = kv.first.as<std::string>();
    const int j = tga20_index(key);
    if (j < 0)
      throw InputError(src, yaml_line(kv.first),
                       "'" + key + "' is not a TGA-20 joint name (did you mean '" + closest_tga20_name(key) + "'?)");
    const std::string field = "joints." + key;
    SkeletonMapEntry& e = map.joints[static_cast<size_t>(j)];
    const YAML::Node& v = kv.second;
    if (v.IsScalar()) {
      e.sources.push_back(scalar(v, src, field));
    } else if (v.IsSequence()) {
      if (v.size() == 0) throw InputError(src, yaml_line(v), field + ": empty list");
      for (const auto& s : v) e.sources.push_back(scalar(s, src, field));
    } else if (v.IsMap()) {
      require_known_keys(v, {"joint", "offset"}, src, field + ".");
      if (!v["joint"]) throw InputError(src, yaml_line(v), field + ": expected 'joint' (and optional 'offset')");
      e.sources.push_back(scalar(v["joint"], src, field + ".joint"));
      if (const YAML::Node o = v["offset"]) {
        if (!o.IsSequence() || o.size() != 3)
          throw InputError(src, yaml_line(o), field + ".offset: expected [x, y, z]");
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

std::string format_skeleton_map(const SkeletonMap& map) {
  std::string out = "name: " + yaml_name(map.name) + "\njoints:\n";
  for (int j = 0; j < kTga20JointCount; ++j) {
    const SkeletonMapEntry& e = map.joints[static_cast<size_t>(j)];
    out += "  " + std::string(tga20_name(j)) + ": ";
    if (e.has_offset) {
      out += "{joint: " + yaml_name(e.sources.at(0)) + ", offset: [" + yaml_number(e.offset.x()) + ", " +
             yaml_number(e.offset.y()) + ", " + yaml_number(e.offset.z()) + "]}";
    } else if (e.sources.size() == 1) {
      out += yaml_name(e.sources[0]);
    } else {
      out += "[";
      for (size_t i = 0; i < e.sources.size(); ++i) out += (i ? ", " : "") + yaml_name(e.sources[i]);
      out += "]";
    }
    out += "\n";
  }
  return out;
}

SkeletonMap load_skeleton_map(const std::string& path) { return parse_skeleton_map(read_file(path), path); }

const std::vector<SkeletonMap>& builtin_skeleton_maps() {
  static const std::vector<SkeletonMap> maps = [] {
    std::vector<SkeletonMap> out;
    for (const BuiltinMapText& text : kBuiltinMaps) {
      out.push_back(parse_skeleton_map(std::string(text.own) + text.shared, "built-in"));
      out.back().origin = "built-in";
    }
    // ginga's own files: every TGA-20 joint under its own name.
    SkeletonMap own;
    own.name = "tga20";
    own.origin = "built-in";
    for (int j = 0; j < kTga20JointCount; ++j)
      own.joints[static_cast<size_t>(j)].sources = {std::string(tga20_name(j))};
    out.push_back(own);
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

// Every name: an error that cuts the list off hides what is missing.
std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i];
  return out;
}
}  // namespace

const SkeletonMap* fitting_builtin_skeleton_map(const std::vector<std::string>& names) {
  for (const auto& map : builtin_skeleton_maps())
    if (missing_sources(names, map).empty()) return &map;
  return nullptr;
}

InputError no_fitting_map_error(const std::vector<std::string>& names, const std::string& file,
                                const std::string& also) {
  const SkeletonMap* best = nullptr;
  std::vector<std::string> best_missing;
  for (const auto& map : builtin_skeleton_maps()) {
    auto missing = missing_sources(names, map);
    if (!best || missing.size() < best_missing.size()) best = &map, best_missing = missing;
  }
  return InputError(file, 0,
                    "no built-in skeleton map fits (closest: '" + best->name + "', missing " + join(best_missing) +
                        ")" + (also.empty() ? "" : "; " + also) + "; joints found: " + join(names) +
                        "; write a map and pass --map FILE");
}

const SkeletonMap& detect_skeleton_map(const std::vector<std::string>& names, const std::string& file) {
  if (const SkeletonMap* m = fitting_builtin_skeleton_map(names)) return *m;
  throw no_fitting_map_error(names, file, "");
}

Recording apply_skeleton_map(const Recording& source, const SkeletonMap& map, const std::string& file) {
  std::array<std::vector<int>, kTga20JointCount> idx;
  for (int j = 0; j < kTga20JointCount; ++j)
    for (const auto& s : map.joints[static_cast<size_t>(j)].sources) {
      const int i = find_source_joint(source.joint_names, s);
      if (i < 0)
        throw InputError(file, 0,
                         "skeleton map '" + map.name + "': TGA joint '" + std::string(tga20_name(j)) +
                             "' needs source joint '" + s +
                             "', which the recording lacks; joints found: " + join(source.joint_names));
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
