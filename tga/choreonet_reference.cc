#include "tga/choreonet_reference.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "tga/audio_beats.h"
#include "tga/error.h"

namespace tga {

namespace fs = std::filesystem;

double ChoreoNetAnnotation::beat_s() const {
  double total = 0;
  for (double b : beats) total += b;
  return total > 0 ? (end_s - start_s) / total : 0;
}

std::vector<double> ChoreoNetAnnotation::boundaries_s() const {
  std::vector<double> out{start_s};
  double counted = 0;
  for (double b : beats) out.push_back(start_s + (counted += b) * beat_s());
  return out;
}

namespace {

// One dance's entry of an annotation file, read with its fields checked.
ChoreoNetAnnotation read_entry(const nlohmann::json& e, const std::string& file) {
  auto bad = [&](const std::string& what) {
    throw InputError(file, 0, "dance '" + e.value("name", std::string()) + "': " + what);
  };
  if (!e.contains("start_pos") || !e["start_pos"].is_number() || !e.contains("end_pos") || !e["end_pos"].is_number())
    bad("expected numbers 'start_pos' and 'end_pos' (25 fps music frames)");
  if (!e.contains("movements") || !e["movements"].is_array() || !e.contains("durations") ||
      !e["durations"].is_array() || e["movements"].size() != e["durations"].size() || e["durations"].empty())
    bad("expected lists 'movements' and 'durations' of one length");
  ChoreoNetAnnotation a;
  a.dance = e["name"].get<std::string>(), a.file = file;
  a.start_s = e["start_pos"].get<double>() / 25, a.end_s = e["end_pos"].get<double>() / 25;
  for (size_t i = 0; i < e["durations"].size(); ++i) {
    if (!e["movements"][i].is_string() || !e["durations"][i].is_number() || !(e["durations"][i].get<double>() > 0))
      bad("unit " + std::to_string(i) + ": expected a movement name and a positive beat count");
    a.movements.push_back(e["movements"][i].get<std::string>());
    a.beats.push_back(e["durations"][i].get<double>());
  }
  if (!(a.end_s > a.start_s)) bad("'end_pos' is not after 'start_pos'");
  return a;
}

}  // namespace

std::optional<ChoreoNetAnnotation> find_choreonet_annotation(const std::string& recording_path) {
  std::error_code ec;
  // Resolved from the recording's own path: a file given without a folder
  // ("skeletons.json") is in the current folder, and its dance is that
  // folder; "DANCE_X_1/" names the folder DANCE_X_1.
  fs::path full = fs::absolute(recording_path, ec).lexically_normal();
  if (!full.has_filename()) full = full.parent_path();
  const fs::path folder = fs::is_directory(full, ec) ? full : full.parent_path();
  const fs::path annotations = folder.parent_path() / "choreonet_annotations";
  if (!fs::is_directory(annotations, ec)) return std::nullopt;
  const std::string dance = folder.filename().string();
  std::vector<fs::path> files;
  for (const auto& f : fs::directory_iterator(annotations, ec))
    if (f.path().extension() == ".json") files.push_back(f.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    const auto j = nlohmann::json::parse(read_file(f.string()), nullptr, false);
    if (!j.is_array()) throw InputError(f.string(), 0, "not a ChoreoNet annotation file (expected a list of dances)");
    for (const auto& e : j)
      if (e.is_object() && e.contains("name") && e["name"] == dance) return read_entry(e, f.string());
  }
  return std::nullopt;
}

ChoreoNetReport choreonet_report(const ChoreoNetAnnotation& a, const Score& s, const ChoreographyModel& m, int dance) {
  ChoreoNetReport r;
  r.file = a.file;
  r.reference_units = static_cast<int>(a.beats.size());
  const double beat_s = a.beat_s();
  // The placed units' starts (a bar's downbeat, or its middle for a second half).
  std::vector<double> starts, runs;
  std::vector<int> units;
  int beats = 0;
  for (const DanceBar& placed : m.dances.at(static_cast<size_t>(dance)).bars) {
    const ScoreBar& bar = s.bars.at(static_cast<size_t>(beats / s.beats_per_bar));
    starts.push_back(beats % s.beats_per_bar == 0 ? bar.start_s : bar.halves.at(1).start_s);
    if (units.empty() || placed.unit != units.back()) runs.push_back(starts.back());
    units.push_back(placed.unit);
    beats += m.units[static_cast<size_t>(placed.unit)].beats;
  }
  r.placed_units = static_cast<int>(units.size());
  // The dance's end closes the last unit, as end_pos closes ChoreoNet's.
  const double end = s.bars.at(static_cast<size_t>(beats / s.beats_per_bar) - 1).end_s;
  starts.push_back(end), runs.push_back(end);
  const std::vector<double> reference = a.boundaries_s();
  r.boundary_f = beat_f_measure(reference, starts, beat_s);
  r.run_boundary_f = beat_f_measure(reference, runs, beat_s);
  auto unit_at = [&](double t) {
    for (size_t b = 0; b < units.size(); ++b)  // starts[units.size()] is the dance's end: no unit begins there
      if (std::abs(starts[b] - t) <= beat_s) return units[b];
    return -1;
  };
  std::map<std::string, std::vector<double>> occurrences;
  for (size_t i = 0; i < a.movements.size(); ++i) occurrences[a.movements[i]].push_back(reference[i]);
  for (const auto& [name, at] : occurrences)
    for (size_t i = 1; i < at.size(); ++i) {
      const int first = unit_at(at[0]), later = unit_at(at[i]);
      if (first < 0 || later < 0) continue;
      ++r.repeat_pairs, r.repeats_same_unit += first == later;
    }
  return r;
}

std::string ChoreoNetReport::line() const {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "ChoreoNet units (%s): boundary F %.2f within +-1 beat (%d placed units against %d annotated; runs "
                "of one unit: F %.2f); annotated repeats in the same unit: %d of %d",
                fs::path(file).filename().string().c_str(), boundary_f, placed_units, reference_units, run_boundary_f,
                repeats_same_unit, repeat_pairs);
  return buf;
}

}  // namespace tga
