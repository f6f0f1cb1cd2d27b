#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_util.h"
#include "tga/error.h"
#include "tga/import.h"
#include "tga/meter.h"
#include "tga/reference_dancer.h"

using namespace tga;

TEST_CASE("Beats estimated from the reference dancers: tempo within 1% and phase within 20 ms", "[beats]") {
  for (DanceStyle style : {DanceStyle::samba, DanceStyle::charleston})
    for (double bpm : {70.0, 90.0, 111.0, 140.0}) {
      ReferenceDanceSpec spec;
      spec.style = style;
      spec.bpm = bpm;
      spec.seconds = 30;
      spec.seed = 11;
      const auto d = make_reference_dance(spec);
      const Recording rec = apply_skeleton_map(bvh_to_recording(d.clip, 0.01, UpAxis::y, 100), builtin_skeleton_map("tga20"), "ref");
      const BeatEstimate est = estimate_beats_from_motion(rec, d.beats_per_bar);
      INFO(dance_style_name(style) << " at " << bpm << " BPM: estimated " << est.bpm);
      CHECK(std::abs(est.bpm / bpm - 1) < 0.01);
      // Phase: the mean offset of the estimated beats from the true ones.
      double offset = 0;
      int matched = 0;
      for (double t : est.beats.times) {
        double best = 1e9;
        for (double u : d.beats.times) best = std::abs(t - u) < std::abs(best) ? t - u : best;
        if (std::abs(best) < 0.25 * 60 / bpm) offset += best, ++matched;
      }
      CHECK(matched >= static_cast<int>(d.beats.times.size()) - 2);
      CHECK(std::abs(offset / matched) < 0.020);
      CHECK(est.confidence > 0.5);
    }
}

TEST_CASE("A body that does not move has no beats", "[beats]") {
  Recording r;
  for (int j = 0; j < kTga20JointCount; ++j) r.joint_names.emplace_back(tga20_name(j));
  r.positions.assign(1000 * kTga20JointCount, Vec3(0, 0, 1));
  r.source.path = "still.csv";
  CHECK_THROWS_WITH(estimate_beats_from_motion(r, 4), Catch::Contains("still.csv") && Catch::Contains("does not move"));
  r.positions.resize(100 * kTga20JointCount);
  CHECK_THROWS_WITH(estimate_beats_from_motion(r, 4), Catch::Contains("too short"));
}

TEST_CASE("Beats estimated from real dances: tempo within 3% of the ChoreoNet counts", "[beats][data]") {
  const std::string notes = test_util::shared_data("mocap/music_to_dance/choreonet_annotations");
  for (auto [dance, file] : {std::pair{"DANCE_C_2", "C.json"}, std::pair{"DANCE_R_2", "R.json"}}) {
    const std::string path = test_util::shared_data(std::string("mocap/music_to_dance/") + dance);
    if (!std::filesystem::exists(path) || !std::filesystem::exists(notes)) {
      WARN("skipped: " << path << " or its annotations are absent");
      continue;
    }
    // Tempo = 60 * beats counted / duration of the counted span (25 fps).
    double truth = 0;
    for (const auto& d : nlohmann::json::parse(std::ifstream(notes + "/" + file)))
      if (d["name"] == dance) {
        double beats = 0;
        for (double b : d["durations"]) beats += b;
        truth = 60 * beats / ((d["end_pos"].get<double>() - d["start_pos"].get<double>()) / 25);
      }
    REQUIRE(truth > 0);
    const auto m = import_motion(path, ImportOptions{});
    const BeatEstimate est = estimate_beats_from_motion(m.tga20, 4);
    INFO(dance << ": estimated " << est.bpm << " BPM, ChoreoNet " << truth);
    CHECK(std::abs(est.bpm / truth - 1) < 0.03);
  }
}
