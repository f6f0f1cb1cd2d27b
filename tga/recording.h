// A motion recording: named points per frame, metres, z up, uniform rate.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tga/tga20.h"

namespace tga {

enum class LengthUnit { m, cm, mm, in, cmu };
// "m", "cm", "mm", "in", "cmu" (CMU BVH units, 0.056444 m).
std::optional<LengthUnit> parse_length_unit(std::string_view name);
std::string_view length_unit_name(LengthUnit unit);
double metres_per_unit(LengthUnit unit);
// The unit that makes a human of this height (in source units) closest to
// 1.7 m in log ratio.
LengthUnit guess_length_unit(double standing_height_source_units);

// Up axis of a source file; ginga itself is z up.
enum class UpAxis { y, z };
// A y-up file is rotated +90 degrees about x: (x, y, z) -> (x, -z, y).
inline Vec3 to_z_up(const Vec3& v, UpAxis up) { return up == UpAxis::y ? Vec3(v.x(), -v.z(), v.y()) : v; }

// Where a recording came from; kept through conversion and resampling.
struct SourceInfo {
  std::string path;
  std::string format;  // "bvh", "csv", "json"
  double frame_rate_hz = 0;
  int frames = 0;
  std::string units;
  double metres_per_unit = 1.0;
  bool units_guessed = false;
  std::string mapping;             // skeleton map used for the TGA-20 view
  double start_time_s = 0;         // time of frame 0 on the source's own clock (e.g. its music)
  std::vector<std::string> notes;  // what the importer decided, for the user
};

struct Recording {
  std::vector<std::string> joint_names;
  double frame_rate_hz = 100.0;
  std::vector<Vec3> positions;  // [frame * joints() + joint]
  SourceInfo source;

  int joints() const { return static_cast<int>(joint_names.size()); }
  int frames() const { return joints() == 0 ? 0 : static_cast<int>(positions.size()) / joints(); }
  double duration() const { return frames() / frame_rate_hz; }
  const Vec3& at(int frame, int joint) const { return positions[static_cast<size_t>(frame * joints() + joint)]; }
  Vec3& at(int frame, int joint) { return positions[static_cast<size_t>(frame * joints() + joint)]; }
  int joint_index(std::string_view name) const;  // -1 if absent
};

// Linear resampling onto k / rate_hz for every instant inside the recording.
Recording resample(const Recording& rec, double rate_hz);

// Joint positions relative to the body centroid (mean of all joints), frame
// by frame, with the centroid's own path kept (docs/method.md s.2).
struct CentroidNormalized {
  Recording relative;
  std::vector<Vec3> centroid_path;
};
CentroidNormalized normalize_to_centroid(const Recording& rec);

// Vertical extent of the body: 90th percentile over frames of max z - min z
// over the points not masked out (all points when `exclude` is empty).
double standing_height(const Recording& rec, const std::vector<bool>& exclude = {});

// Per TGA-20 bone (indexed by child joint, 1..19), length statistics over
// all frames of a TGA-20 recording.
struct SegmentLength {
  double mean = 0, min = 0, max = 0;
};
std::vector<SegmentLength> tga20_segment_lengths(const Recording& tga20);

// Throws InputError naming the first non-finite value.
void check_finite(const Recording& rec, const std::string& file);

}  // namespace tga
