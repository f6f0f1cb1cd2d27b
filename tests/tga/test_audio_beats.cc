#include <catch2/catch.hpp>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_util.h"
#include "tga/audio_beats.h"
#include "tga/import.h"
#include "tga/random.h"

using namespace tga;

namespace {

// A percussion pattern ginga writes itself: a kick (decaying 60 Hz + click)
// on every beat, louder on downbeats, a quieter hi-hat (decaying noise) on
// the off-beats, over a quiet noise floor (-40 dB: recordings have no
// digital silence, and aubio's tracker goes quiet in it), at 44.1 kHz.
// Returns the beat times.
std::vector<double> write_pattern(const std::string& path, const std::function<double(double)>& bpm_at, double seconds, int format = SF_FORMAT_WAV | SF_FORMAT_PCM_16) {
  const int sr = 44100;
  std::vector<float> audio(static_cast<size_t>(seconds * sr), 0.0f);
  Rng rng(7);
  for (float& x : audio) x = static_cast<float>(0.01 * (rng.uniform() * 2 - 1));
  std::vector<double> beats;
  auto hit = [&](double t, double gain, bool kick) {
    const size_t start = static_cast<size_t>(t * sr);
    for (size_t i = 0; i < static_cast<size_t>(0.15 * sr) && start + i < audio.size(); ++i) {
      const double u = static_cast<double>(i) / sr;
      const double s = kick ? std::sin(2 * M_PI * 60 * u) * std::exp(-u / 0.05) + 0.5 * std::exp(-u / 0.003) * (rng.uniform() * 2 - 1)
                            : (rng.uniform() * 2 - 1) * std::exp(-u / 0.01);
      audio[start + i] += static_cast<float>(gain * s);
    }
  };
  int n = 0;
  for (double t = 0.5; t < seconds - 0.5; ++n) {
    beats.push_back(t);
    const double period = 60.0 / bpm_at(t);
    hit(t, n % 4 == 0 ? 0.8 : 0.6, true);
    hit(t + period / 2, 0.2, false);
    t += period;
  }
  SF_INFO info{};
  info.samplerate = sr, info.channels = 1, info.format = format;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  REQUIRE(f);
  sf_write_float(f, audio.data(), static_cast<sf_count_t>(audio.size()));
  sf_close(f);
  return beats;
}

}  // namespace

TEST_CASE("Steady percussion: tempo within 2 % and beats within 70 ms", "[tga][audio]") {
  const auto dir = test_util::temp_dir("audio");
  for (double bpm : {90.0, 120.0, 140.0}) {
    const std::string path = (dir / ("steady" + std::to_string(static_cast<int>(bpm)) + ".wav")).string();
    const auto truth = write_pattern(path, [&](double) { return bpm; }, 30);
    const AudioBeats ab = track_beats_from_audio(path);
    INFO(bpm << " BPM: tracked " << ab.bpm);
    CHECK(ab.bpm == Approx(bpm).epsilon(0.02));
    CHECK(beat_f_measure(truth, ab.beats.times) > 0.9);
    CHECK(ab.duration_s == Approx(30).margin(0.01));
  }
}

TEST_CASE("A tempo change is followed", "[tga][audio]") {
  const auto dir = test_util::temp_dir("audio_change");
  const std::string path = (dir / "change.flac").string();
  const auto truth = write_pattern(path, [](double t) { return t < 20 ? 120.0 : 105.0; }, 40, SF_FORMAT_FLAC | SF_FORMAT_PCM_16);
  const AudioBeats ab = track_beats_from_audio(path);
  // The tracker needs a few beats to settle after the change.
  CHECK(beat_f_measure(truth, ab.beats.times) > 0.8);
  std::vector<double> late;
  for (double t : ab.beats.times)
    if (t > 26) late.push_back(t);
  REQUIRE(late.size() > 10);
  CHECK(60 * (late.size() - 1) / (late.back() - late.front()) == Approx(105).epsilon(0.03));
}

TEST_CASE("The beat F-measure of hand-made lists", "[tga][audio]") {
  CHECK(beat_f_measure({1, 2, 3, 4}, {1, 2, 3, 4}) == 1.0);
  CHECK(beat_f_measure({1, 2, 3, 4}, {1.06, 2.05, 2.96, 4.0}) == 1.0);
  CHECK(beat_f_measure({1, 2, 3, 4}, {1.08, 2.1, 3.2, 4.5}) == 0.0);
  // Twice the tempo: every reference beat found (recall 1), half the detections right (precision 0.5).
  CHECK(beat_f_measure({1, 2, 3, 4}, {1, 1.5, 2, 2.5, 3, 3.5, 4, 4.5}) == Approx(2 * 0.5 * 1 / 1.5));
  CHECK(beat_f_measure({}, {1}) == 0.0);
}

TEST_CASE("Unreadable and silent audio are clear errors", "[tga][audio]") {
  const auto dir = test_util::temp_dir("audio_bad");
  std::ofstream(dir / "noise.wav") << "this is not a wave file";
  CHECK_THAT(test_util::error_of([&] { track_beats_from_audio((dir / "noise.wav").string()); }), Catch::Contains("noise.wav") && Catch::Contains("cannot read"));
  CHECK_THAT(test_util::error_of([&] { track_beats_from_audio((dir / "missing.wav").string()); }), Catch::Contains("no such audio file"));
  SF_INFO info{};
  info.samplerate = 44100, info.channels = 1, info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open((dir / "silent.wav").string().c_str(), SFM_WRITE, &info);
  REQUIRE(f);
  std::vector<float> zeros(44100 * 5, 0.0f);
  sf_write_float(f, zeros.data(), static_cast<sf_count_t>(zeros.size()));
  sf_close(f);
  CHECK_THAT(test_util::error_of([&] { track_beats_from_audio((dir / "silent.wav").string()); }), Catch::Contains("silent"));
  CHECK(is_audio_file("a/b/Song.MP3"));
  CHECK_FALSE(is_audio_file("dance.bvh"));
}

// The real songs of the music-to-dance recordings (skipped without ../shared).
TEST_CASE("Real songs: tempo of the ChoreoNet beat counts, phase of the dancer's motion", "[tga][audio][shared]") {
  const std::string root = test_util::shared_data("mocap/music_to_dance");
  if (!std::filesystem::exists(root + "/DANCE_C_2/audio.mp3")) {
    WARN("skipped: " << root << " is absent (the shared recordings are not on this machine)");
    return;
  }
  for (const auto& [dance, style] : {std::pair{"DANCE_C_2", "C"}, std::pair{"DANCE_R_2", "R"}}) {
    // ChoreoNet: beats per CAU between start_pos and end_pos (music frames at 25 fps).
    const auto notes = nlohmann::json::parse(read_file(root + "/choreonet_annotations/" + style + ".json"));
    double choreonet_bpm = 0;
    for (const auto& e : notes)
      if (e["name"] == dance) {
        double beats = 0;
        for (double d : e["durations"]) beats += d;
        choreonet_bpm = 60 * beats / ((e["end_pos"].get<double>() - e["start_pos"].get<double>()) / 25);
      }
    REQUIRE(choreonet_bpm > 0);
    const AudioBeats ab = track_beats_from_audio(root + "/" + dance + "/audio.mp3");
    INFO(dance << ": audio " << ab.bpm << " BPM, ChoreoNet " << choreonet_bpm << "; " << ab.duration_s / ab.wall_s << "x real time");
    CHECK(ab.bpm == Approx(choreonet_bpm).epsilon(0.02));
    // The dancer's beats (speed dips), on the song's clock through
    // config.json's start (music frames at 25 fps), agree in phase with
    // the audio's within 10 s windows (the mocap clock drifts ~1.5 %
    // against the song over the whole dance, so the whole-dance phase does not hold).
    const auto config = nlohmann::json::parse(read_file(root + "/" + dance + "/config.json"));
    const double offset = config["start_position"].get<double>() / 25;
    const ImportedMotion m = import_motion(root + "/" + dance, ImportOptions{});
    const BeatEstimate motion = estimate_beats_from_motion(m.tga20, 4);
    const double period = 60 / ab.bpm;
    std::vector<double> resultants;
    for (double w0 = 0; w0 + 10 <= motion.beats.times.back(); w0 += 10) {
      double c = 0, s = 0;
      int n = 0;
      for (double t : motion.beats.times) {
        if (t < w0 || t >= w0 + 10) continue;
        const double song = t + offset;
        double nearest = ab.beats.times.front();
        for (double u : ab.beats.times)
          if (std::abs(u - song) < std::abs(nearest - song)) nearest = u;
        c += std::cos(2 * M_PI * (song - nearest) / period), s += std::sin(2 * M_PI * (song - nearest) / period), ++n;
      }
      if (n >= 5) resultants.push_back(std::hypot(c, s) / n);
    }
    REQUIRE(resultants.size() >= 5);
    std::sort(resultants.begin(), resultants.end());
    CHECK(resultants[resultants.size() / 2] > 0.7);  // random phases: about 0.3 for 20 beats
  }
}
