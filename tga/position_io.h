// Joint-position recordings with no skeleton: ginga's CSV and the
// music-to-dance JSON (Tang et al. 2018).
#pragma once
#include <optional>
#include <string>

#include "tga/bvh.h"

namespace tga {

// CSV: '#' comment lines may give "units: m|cm|mm|in|cmu", "up: y|z",
// "source: ..."; then a header "time,<joint>.x,<joint>.y,<joint>.z,..."
// ('_x' also accepted) and one row per frame at a uniform rate.
// Units/up not in the file fall back to the arguments, then to a guess
// from standing height (units) and z (up).
Recording parse_position_csv(const std::string& text, const std::string& source, std::optional<LengthUnit> units,
                             std::optional<UpAxis> up);
Recording read_position_csv(const std::string& path, std::optional<LengthUnit> units, std::optional<UpAxis> up);
std::string format_position_csv(const Recording& rec);

// `skeletons.json` (or its folder): {"length": N, "center": [[x,y,z]]*N,
// "skeletons": [[[x,y,z]]*23]*N}, 25 fps, cm, y up. Left and right are
// decided from the facing direction (toes ahead of heels). A config.json
// beside it sets SourceInfo::start_time_s from "start_position".
Recording read_music_to_dance_json(const std::string& path, std::optional<LengthUnit> units);
// The skeletons.json text alone (no config.json); `source` names it in errors.
Recording parse_music_to_dance_json(const std::string& text, const std::string& source,
                                    std::optional<LengthUnit> units);
// Where a music-to-dance recording starts in its song (s): config.json's
// start_position (music frames at 25 fps) beside the skeletons or in the
// folder; 0 when there is none.
double music_to_dance_song_offset(const std::string& motion_path);

}  // namespace tga
