#include "tga/import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "tga/error.h"
#include "tga/rig_proposal.h"

namespace tga {

namespace {

std::string extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

// Map entries with an offset become sites on the skeleton, so forward
// kinematics carries them in their joint's frame.
void attach_offset_sites(BvhSkeleton& skel, SkeletonMap& map, const std::string& file) {
  std::vector<std::string> names;
  for (const auto& j : skel.joints) names.push_back(j.name);
  for (int j = 0; j < kTga20JointCount; ++j) {
    SkeletonMapEntry& e = map.joints[static_cast<size_t>(j)];
    if (!e.has_offset) continue;
    const int parent = find_source_joint(names, e.sources.at(0));
    if (parent < 0)
      throw InputError(file, 0,
                       "skeleton map '" + map.name + "': joint '" + e.sources[0] + "' for '" +
                           std::string(tga20_name(j)) + "' is not in the file");
    const std::string site = "ginga_site/" + std::string(tga20_name(j));
    skel.add_site(parent, site, e.offset);
    e.sources = {site};
    e.has_offset = false;
  }
}

// Frame 0 of some exports is an added rest pose (e.g. CMU 05_20): it jumps
// far further to frame 1 than any frame moves to the next.
bool first_frame_is_added_pose(const BvhClip& clip, double scale) {
  const int n = std::min(clip.frames, 400);
  if (n < 10) return false;
  BvhPose pose;
  std::vector<Vec3> a, b;
  std::vector<double> step;
  for (int f = 0; f < n; ++f) {
    bvh_local_pose(clip.skeleton, clip.frame(f), pose);
    bvh_world_positions(clip.skeleton, pose, b);
    if (f > 0) {
      double d = 0;
      for (size_t j = 0; j < b.size(); ++j) d = std::max(d, (b[j] - a[j]).norm() * scale);
      step.push_back(d);
    }
    std::swap(a, b);
  }
  const double first = step[0];
  std::vector<double> rest(step.begin() + 1, step.end());
  std::nth_element(rest.begin(), rest.begin() + static_cast<long>(rest.size() / 2), rest.end());
  const double median = rest[rest.size() / 2];
  return first > 0.05 && first > 20 * median;
}

// The --map file, else the first built-in map that fits, else the map
// proposed from the hierarchy, with notes saying so.
SkeletonMap bvh_skeleton_map(const BvhClip& clip, const ImportOptions& opt, UpAxis up, const std::string& path,
                             std::vector<std::string>& notes) {
  if (!opt.map_path.empty()) return load_skeleton_map(opt.map_path);
  std::vector<std::string> names;
  for (const auto& j : clip.skeleton.joints) names.push_back(j.name);
  if (const SkeletonMap* m = fitting_builtin_skeleton_map(names)) return *m;
  try {
    RigProposal p = propose_skeleton_map(clip, up, path);
    notes.push_back("no built-in skeleton map fits: using a map proposed from the hierarchy (review it: ginga info " +
                    path + " --propose-map)");
    for (const auto& n : p.notes) notes.push_back("proposed map: " + n);
    return p.map;
  } catch (const InputError& e) {
    const std::string what = e.what(), prefix = path + ": ";
    throw no_fitting_map_error(names, path, what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
  }
}

ImportedMotion import_bvh(const std::string& path, const ImportOptions& opt) {
  BvhClip clip = read_bvh(path);
  if (clip.frames < 2) throw InputError(path, 0, "need at least two frames, found " + std::to_string(clip.frames));
  ImportedMotion out;
  SourceInfo info;
  info.path = path;
  info.format = "bvh";
  info.frame_rate_hz = 1.0 / clip.frame_time;
  info.frames = clip.frames;
  const UpAxis up = opt.up.value_or(UpAxis::y);
  out.map = bvh_skeleton_map(clip, opt, up, path, info.notes);
  SkeletonMap resolved = out.map;
  attach_offset_sites(clip.skeleton, resolved, path);

  LengthUnit unit;
  if (opt.units) {
    unit = *opt.units;
  } else {
    // Height from a subsample of frames is enough to tell cm from inches.
    BvhClip probe = clip;
    const int stride = std::max(1, clip.frames / 200);
    probe.frames = 0;
    probe.values.clear();
    for (int f = 0; f < clip.frames; f += stride, ++probe.frames)
      probe.values.insert(probe.values.end(), clip.frame(f), clip.frame(f) + clip.skeleton.channel_count);
    const double h = standing_height(bvh_to_recording(probe, 1.0, up, 0));
    unit = guess_length_unit(h);
    info.units_guessed = true;
    char buf[160];
    std::snprintf(buf, sizeof buf, "units guessed from body extent %.4g file units: %s (%.2f m)", h,
                  std::string(length_unit_name(unit)).c_str(), h * metres_per_unit(unit));
    info.notes.emplace_back(buf);
  }
  info.units = std::string(length_unit_name(unit));
  info.metres_per_unit = metres_per_unit(unit);

  if (!opt.keep_first_frame && first_frame_is_added_pose(clip, info.metres_per_unit)) {
    clip.values.erase(clip.values.begin(), clip.values.begin() + clip.skeleton.channel_count);
    --clip.frames;
    info.start_time_s = clip.frame_time;
    info.notes.emplace_back("dropped frame 0: an added rest pose, not motion (--keep-first-frame keeps it)");
  }
  out.source = bvh_to_recording(clip, info.metres_per_unit, up, opt.rate_hz);
  out.source.source = info;
  check_finite(out.source, path);
  out.tga20 = apply_skeleton_map(out.source, resolved, path);
  return out;
}

bool is_arm(int tga_joint) { return tga_joint >= kLeftShoulder; }

double height_without_arms(const Recording& source, const Recording& tga20) {
  std::vector<bool> arm(static_cast<size_t>(source.joints()), false);
  if (tga20.frames() == 0) return 0;
  for (int i = 0; i < source.joints(); ++i) {
    int best = 0;
    double best_d = INFINITY;
    for (int j = 0; j < kTga20JointCount; ++j) {
      const double d = (source.at(0, i) - tga20.at(0, j)).norm();
      if (d < best_d) best_d = d, best = j;
    }
    arm[static_cast<size_t>(i)] = is_arm(best);
  }
  return standing_height(source, arm);
}

ImportedMotion finish(ImportedMotion m) {
  m.standing_height_m = height_without_arms(m.source, m.tga20);
  return m;
}

}  // namespace

ImportedMotion import_motion(const std::string& path, const ImportOptions& opt) {
  const std::string ext = extension(path);
  if (ext == ".bvh") return finish(import_bvh(path, opt));
  Recording rec;
  if (ext == ".csv" || ext == ".txt")
    rec = read_position_csv(path, opt.units, opt.up);
  else if (ext == ".json" || std::filesystem::is_directory(path))
    rec = read_music_to_dance_json(path, opt.units);
  else
    throw InputError(path, 0,
                     "unknown motion format '" + ext + "' (expected .bvh, .csv, .json or a music-to-dance folder)");
  if (opt.rate_hz > 0 && std::abs(opt.rate_hz - rec.frame_rate_hz) > 1e-9 * opt.rate_hz)
    rec = resample(rec, opt.rate_hz);
  ImportedMotion out;
  out.map = opt.map_path.empty() ? detect_skeleton_map(rec.joint_names, path) : load_skeleton_map(opt.map_path);
  for (const auto& e : out.map.joints)
    if (e.has_offset)
      throw InputError(opt.map_path, 0,
                       "offsets in a skeleton map need a BVH skeleton; " + path + " has positions only");
  out.source = std::move(rec);
  out.tga20 = apply_skeleton_map(out.source, out.map, path);
  return finish(std::move(out));
}

}  // namespace tga
