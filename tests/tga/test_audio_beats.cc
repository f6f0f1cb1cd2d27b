#include <sndfile.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "choreonet.h"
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
std::vector<double> write_pattern(const std::string& path, const std::function<double(double)>& bpm_at, double seconds,
                                  int format = SF_FORMAT_WAV | SF_FORMAT_PCM_16) {
  const int sr = 44100;
  std::vector<float> audio(static_cast<size_t>(seconds * sr), 0.0f);
  Rng rng(7);
  for (float& x : audio) x = static_cast<float>(0.01 * (rng.uniform() * 2 - 1));
  std::vector<double> beats;
  auto hit = [&](double t, double gain, bool kick) {
    const size_t start = static_cast<size_t>(t * sr);
    for (size_t i = 0; i < static_cast<size_t>(0.15 * sr) && start + i < audio.size(); ++i) {
      const double u = static_cast<double>(i) / sr;
      const double s = kick ? std::sin(2 * M_PI * 60 * u) * std::exp(-u / 0.05) +
                                  0.5 * std::exp(-u / 0.003) * (rng.uniform() * 2 - 1)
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
    const auto truth = write_pattern(
        path, [&](double) { return bpm; }, 30);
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
  const auto truth = write_pattern(
      path, [](double t) { return t < 20 ? 120.0 : 105.0; }, 40, SF_FORMAT_FLAC | SF_FORMAT_PCM_16);
  const AudioBeats ab = track_beats_from_audio(path);
  // The tracker needs a few beats to settle after the change.
  CHECK(beat_f_measure(truth, ab.beats.times) > 0.8);
  std::vector<double> late;
  for (double t : ab.beats.times)
    if (t > 26) late.push_back(t);
  REQUIRE(late.size() > 10);
  CHECK(60 * (late.size() - 1) / (late.back() - late.front()) == Approx(105).epsilon(0.03));
}

TEST_CASE("A song readable at two levels gives the level inside the range asked for", "[tga][audio]") {
  // Kicks at 64 BPM with a hi-hat between: a tango read at 64 or at 128.
  const auto dir = test_util::temp_dir("audio_levels");
  const std::string path = (dir / "two_levels.wav").string();
  const auto kicks = write_pattern(
      path, [](double) { return 64.0; }, 40);
  std::vector<double> eighths;
  for (double t : kicks) eighths.push_back(t), eighths.push_back(t + 60.0 / 64 / 2);
  eighths.pop_back();
  const AudioBeats fast = track_beats_from_audio(path, NAN, 4, 100, 160);
  INFO("100-160 BPM: " << fast.bpm);
  CHECK(fast.bpm == Approx(128).epsilon(0.02));
  CHECK(beat_f_measure(eighths, fast.beats.times) > 0.9);
  CHECK_THAT(fast.beats.notes[0], Catch::Contains("searched 100-160 BPM"));
  const AudioBeats slow = track_beats_from_audio(path, NAN, 4, 40, 90);
  INFO("40-90 BPM: " << slow.bpm);
  CHECK(slow.bpm == Approx(64).epsilon(0.02));
  CHECK(beat_f_measure(kicks, slow.beats.times) > 0.9);
  // No level of this song lies in 140-150 BPM: the tracker says so or stays inside.
  try {
    const AudioBeats none = track_beats_from_audio(path, NAN, 4, 140, 150);
    CHECK(none.bpm >= 140);
    CHECK(none.bpm <= 150);
  } catch (const BeatsNotFound& e) {
    CHECK_THAT(e.what(), Catch::Contains("no beat found in 140-150 BPM"));
  }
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
  CHECK_THAT(test_util::error_of([&] { track_beats_from_audio((dir / "noise.wav").string()); }),
             Catch::Contains("noise.wav") && Catch::Contains("cannot read"));
  CHECK_THAT(test_util::error_of([&] { track_beats_from_audio((dir / "missing.wav").string()); }),
             Catch::Contains("no such audio file"));
  SF_INFO info{};
  info.samplerate = 44100, info.channels = 1, info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open((dir / "silent.wav").string().c_str(), SFM_WRITE, &info);
  REQUIRE(f);
  std::vector<float> zeros(44100 * 5, 0.0f);
  sf_write_float(f, zeros.data(), static_cast<sf_count_t>(zeros.size()));
  sf_close(f);
  CHECK_THAT(test_util::error_of([&] { track_beats_from_audio((dir / "silent.wav").string()); }),
             Catch::Contains("silent"));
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
  for (const auto& [dance, bar] :
       {std::pair{"DANCE_C_2", 4}, std::pair{"DANCE_R_2", 4}, std::pair{"DANCE_W_3", 3}, std::pair{"DANCE_R_3", 4}}) {
    const double choreonet_bpm = test_util::choreonet_counts(root + "/choreonet_annotations", dance).bpm;
    REQUIRE(choreonet_bpm > 0);
    const AudioBeats ab = track_beats_from_audio(root + "/" + dance + "/audio.mp3", NAN, bar);
    INFO(dance << ": audio " << ab.bpm << " BPM, ChoreoNet " << choreonet_bpm << "; " << ab.duration_s / ab.wall_s
               << "x real time");
    CHECK(ab.bpm == Approx(choreonet_bpm).epsilon(0.02));
    // The dancer's beats agree in phase with the audio's within 10 s
    // windows, with no clock fit (the mocap clock drifts 1-2.5 % against
    // the song over the whole dance, so the whole-dance phase does not
    // hold). The recording's clock is its song's: frame 0 plays at
    // config.json's start (music frames at 25 fps).
    const auto config = nlohmann::json::parse(read_file(root + "/" + dance + "/config.json"));
    const ImportedMotion m = import_motion(root + "/" + dance, ImportOptions{});
    CHECK(frame_time(m.tga20, 0) == Approx(config["start_position"].get<double>() / 25));
    const BeatEstimate motion = estimate_beats_from_motion(m.tga20, bar);
    const double period = 60 / ab.bpm;
    std::vector<double> resultants;
    for (double w0 = 0; w0 + 10 <= motion.beats.times.back(); w0 += 10) {
      double c = 0, s = 0;
      int n = 0;
      for (double t : motion.beats.times) {
        if (t < w0 || t >= w0 + 10) continue;
        const double song = t;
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

TEST_CASE("A song's beats on a motion's clock", "[tga][audio]") {
  BeatList song = constant_tempo_beats(120, 0.0, 10.0);  // 0, 0.5, ..., 10 s; downbeat 0
  song.clock = BeatClock::song;
  // A music-to-dance recording: its clock is the song's (frame 0 at 2 s).
  BeatList on = beats_on_motion_clock(song, 2.0, 2.0, 5.0, 4);
  CHECK(on.clock == BeatClock::motion);
  REQUIRE(on.times.size() == 7);
  CHECK(on.times.front() == Approx(2.0));
  CHECK(on.times[static_cast<size_t>(on.downbeat)] == Approx(2.0));  // song beat 4: a downbeat
  // A BVH starting at 0, its first frame 3.25 s into the song.
  on = beats_on_motion_clock(song, 3.25, 0.0, 4.0, 4);
  CHECK(on.times.front() == Approx(0.25));                            // song beat at 3.5 s
  CHECK(on.times[static_cast<size_t>(on.downbeat)] == Approx(0.75));  // song 4.0 s, beat 9: a downbeat
}

TEST_CASE("The clock fit finds the drift and offset between a motion's beats and its song's", "[tga][audio]") {
  // Song beats at 100 BPM; the motion's clock runs 1.5 % slow and starts
  // 0.3 s late; its beats jitter by up to 30 ms, one in ten is missing and
  // there are two spurious ones.
  Rng rng(5);
  std::vector<double> song, motion;
  for (int k = 0; k < 150; ++k) song.push_back(1.0 + 0.6 * k);
  for (int k = 0; k < 150; ++k) {
    if (k % 10 == 3) continue;
    motion.push_back((song[static_cast<size_t>(k)] - 0.3) / 1.015 + 0.03 * (2 * rng.uniform() - 1));
    if (k == 40 || k == 90) motion.push_back(motion.back() + 0.25);
  }
  const ClockFit fit = fit_clock(motion, song);
  CHECK(fit.rate == Approx(1.015).margin(0.0005));
  CHECK(fit.offset_s == Approx(0.3).margin(0.02));
  CHECK(fit.drift_percent() == Approx(1.5).margin(0.05));
  CHECK(fit.matched == fit.motion_beats - 2);
  CHECK(fit.residual_s < 0.03);
  CHECK(fit.to_motion(fit.to_song(12.3)) == Approx(12.3));
  // Without a drift, the identity (not a whole beat away).
  const ClockFit same = fit_clock(song, song);
  CHECK(same.rate == Approx(1).margin(1e-9));
  CHECK(same.offset_s == Approx(0).margin(1e-6));
}

TEST_CASE("A song tracked again gives the same beats, and a song rewritten in place is read anew", "[tga][audio]") {
  const auto dir = test_util::temp_dir("audio_kept");
  const std::string path = (dir / "song.wav").string();
  write_pattern(
      path, [](double) { return 120.0; }, 30);
  const int decoded = songs_decoded_for_beats();
  const AudioBeats first = track_beats_from_audio(path);
  CHECK(songs_decoded_for_beats() == decoded + 1);
  const AudioBeats again = track_beats_from_audio(path);  // the onset strength kept from the first
  CHECK(songs_decoded_for_beats() == decoded + 1);        // a hit: not decoded again
  CHECK(again.beats.times == first.beats.times);
  CHECK(again.bpm == first.bpm);
  // Another song under the same name (other length, other tempo): not the one kept.
  write_pattern(
      path, [](double) { return 90.0; }, 20);
  const AudioBeats other = track_beats_from_audio(path);
  CHECK(songs_decoded_for_beats() == decoded + 2);
  CHECK(other.bpm == Approx(90).epsilon(0.02));
  CHECK(other.duration_s == Approx(20).margin(0.01));
}
