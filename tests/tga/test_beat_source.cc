// Where the beats come from (tga/beat_source.h): one decision for every command.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "test_util.h"
#include "tga/beat_source.h"
#include "tga/tga.h"

namespace {

struct Dance {
  tga::Recording rec;
  tga::BeatList beats;
  double bpm;
  int beats_per_bar;
};

Dance reference_samba() {
  tga::ReferenceDanceSpec spec;
  spec.style = tga::DanceStyle::samba;
  spec.seconds = 20;
  const auto d = tga::make_reference_dance(spec);
  return {tga::apply_skeleton_map(tga::bvh_to_recording(d.clip, 0.01, tga::UpAxis::y, 100),
                                  tga::builtin_skeleton_map("tga20"), "samba"),
          d.beats, d.bpm, d.beats_per_bar};
}

// Distance of t to the nearest downbeat of the true beats, in bars' phase (s).
double downbeat_error(const Dance& d, double t) {
  const double bar = d.beats_per_bar * 60 / d.bpm, first = d.beats.times[static_cast<size_t>(d.beats.downbeat)];
  const double phase = std::fmod(std::fmod(t - first, bar) + bar, bar);
  return std::min(phase, bar - phase);
}

}  // namespace

TEST_CASE("A tempo without a downbeat takes the motion's own phase", "[beats]") {
  const Dance d = reference_samba();
  tga::BeatSource s;
  s.origin = tga::BeatOrigin::tempo;
  s.bpm = d.bpm;
  const tga::BeatList b = tga::beats_of_recording(d.rec, s, d.beats_per_bar, "samba");
  REQUIRE(b.times.size() > 20);
  CHECK(downbeat_error(d, b.times[static_cast<size_t>(b.downbeat)]) < 0.08);
  CHECK(b.times[static_cast<size_t>(b.downbeat)] - tga::frame_time(d.rec, 0) <
        d.beats_per_bar * 60 / d.bpm + 1e-9);  // the first whole bar
  CHECK(std::abs(tga::beat_list_bpm(b.times) - d.bpm) < 1e-6);
  s.downbeat_s = 1.0;  // given: kept
  CHECK(tga::beats_of_recording(d.rec, s, d.beats_per_bar, "samba").times.front() == Approx(1.0));
}

TEST_CASE("Beat files, bad sources and the motion's own beats", "[beats]") {
  const Dance d = reference_samba();
  const auto dir = test_util::temp_dir("beat_source");
  const std::string file = (dir / "b.txt").string();
  std::ofstream(file) << tga::format_beat_file(d.beats, d.beats_per_bar);
  const tga::BeatSource from_file = tga::beat_source_of_path(file);
  CHECK(from_file.origin == tga::BeatOrigin::file);
  CHECK(tga::beat_source_of_path("song.MP3").origin == tga::BeatOrigin::song);  // by extension, any case
  CHECK(tga::beat_source_of_path("song.mp3").origin == tga::BeatOrigin::song);
  const tga::BeatList b = tga::beats_of_recording(d.rec, from_file, d.beats_per_bar, "samba");
  CHECK(b.times.size() == d.beats.times.size());
  tga::BeatSource motion;
  const tga::BeatList est = tga::beats_of_recording(d.rec, motion, d.beats_per_bar, "samba");
  CHECK(std::abs(tga::beat_list_bpm(est.times) - d.bpm) < 0.02 * d.bpm);
  tga::BeatSource bad = motion;
  bad.min_bpm = 170, bad.max_bpm = 150;
  CHECK_THAT(test_util::error_of([&] { tga::beats_of_recording(d.rec, bad, d.beats_per_bar, "samba"); }),
             Catch::Contains("slowest tempo"));
  tga::BeatSource tempo;
  tempo.origin = tga::BeatOrigin::tempo;
  tempo.bpm = 1e9;
  CHECK_THAT(test_util::error_of([&] { tga::beats_of_recording(d.rec, tempo, d.beats_per_bar, "samba"); }),
             Catch::Contains("[10, 400] BPM"));
}
