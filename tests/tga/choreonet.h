// The ChoreoNet beat counts of the shared music-to-dance recordings.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "tga/error.h"

namespace test_util {

// Beats counted over a dance's choreographic units, between start_pos and
// end_pos (25 fps frames); tempo = 60 * beats / span.
struct ChoreoNetCounts {
  double bpm = 0, start_s = 0;
  int beats = 0;
};

// annotations: the choreonet_annotations folder; style: "C", "R", "W".
inline ChoreoNetCounts choreonet_counts(const std::string& annotations, const std::string& dance) {
  ChoreoNetCounts out;
  const std::string style = dance.substr(6, 1);  // DANCE_W_3 -> W
  for (const auto& e : nlohmann::json::parse(tga::read_file(annotations + "/" + style + ".json")))
    if (e["name"] == dance) {
      for (double d : e["durations"]) out.beats += static_cast<int>(d);
      out.start_s = e["start_pos"].get<double>() / 25;
      out.bpm = 60 * out.beats / ((e["end_pos"].get<double>() - e["start_pos"].get<double>()) / 25);
    }
  return out;
}

}  // namespace test_util
