// One entry point from a motion file to the TGA-20 recording at the
// analysis rate.
#pragma once
#include <optional>
#include <string>

#include "tga/position_io.h"
#include "tga/skeleton_map.h"

namespace tga {

inline constexpr double kAnalysisRateHz = 100.0;

struct ImportOptions {
  std::optional<LengthUnit> units;   // unset: from the file, else guessed from standing height
  std::optional<UpAxis> up;          // unset: y for BVH and JSON, the file's own for CSV
  std::string map_path;              // unset: a built-in map, auto-detected
  double rate_hz = kAnalysisRateHz;  // <= 0 keeps the source rate
  bool keep_first_frame = false;     // else an added rest pose at frame 0 is dropped
};

struct ImportedMotion {
  Recording source;  // every source joint (and End Site), metres, z up
  Recording tga20;   // the TGA-20 view, joints in TGA-20 order
  SkeletonMap map;
  // Standing height without the arms (raised hands would count otherwise):
  // source points nearest to a TGA-20 arm joint are left out.
  double standing_height_m = 0;
};

// .bvh, .csv, .json or a music-to-dance folder.
ImportedMotion import_motion(const std::string& path, const ImportOptions& options);

}  // namespace tga
