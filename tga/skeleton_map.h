// Source skeleton -> TGA-20: which source joint(s) each TGA joint is.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "tga/error.h"
#include "tga/recording.h"

namespace tga {

struct SkeletonMapEntry {
  std::vector<std::string> sources;  // the TGA joint is the mean of these
  // Optional point fixed in the (single) source joint's frame, in source
  // units: for skeletons that stop short (a hand without a tip). BVH only.
  bool has_offset = false;
  Vec3 offset = Vec3::Zero();
};

struct SkeletonMap {
  std::string name;
  std::string origin;  // "built-in" or the file it was read from
  std::array<SkeletonMapEntry, kTga20JointCount> joints;
};

// YAML: `name: N` and `joints:` with one key per TGA-20 joint name, each a
// source joint name, a list of names (mean), or {joint: NAME, offset: [x, y, z]}.
SkeletonMap parse_skeleton_map(const std::string& yaml_text, const std::string& source);
SkeletonMap load_skeleton_map(const std::string& path);
// The YAML that parse_skeleton_map reads back to the same map (offsets to
// the last digit).
std::string format_skeleton_map(const SkeletonMap& map);

// CMU (3dsMax and MotionBuilder namings), Mixamo (with or without the
// "mixamorig:" prefix), Bandai Namco, the music-to-dance JSON points and
// ginga's own TGA-20 names.
const std::vector<SkeletonMap>& builtin_skeleton_maps();
// A built-in map by name ("tga20", "cmu", ...); std::out_of_range if none.
const SkeletonMap& builtin_skeleton_map(std::string_view name);

// The first built-in map whose every source joint is present, or nullptr.
const SkeletonMap* fitting_builtin_skeleton_map(const std::vector<std::string>& joint_names);
// The error when none fits: every missing joint of the closest map, `also`
// (e.g. why no map could be proposed) and every joint found.
InputError no_fitting_map_error(const std::vector<std::string>& joint_names, const std::string& file,
                                const std::string& also);
// fitting_builtin_skeleton_map, else throws no_fitting_map_error.
const SkeletonMap& detect_skeleton_map(const std::vector<std::string>& joint_names, const std::string& file);

// Index of a source joint by name, ignoring namespace prefixes
// ("mixamorig:Hips" matches "Hips"); -1 if absent.
int find_source_joint(const std::vector<std::string>& joint_names, const std::string& name);

// The TGA-20 recording (joints in TGA-20 order, tga20_name()); throws
// InputError if a source joint is missing.
Recording apply_skeleton_map(const Recording& source, const SkeletonMap& map, const std::string& file);

}  // namespace tga
