#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "choreonet.h"
#include "test_util.h"
#include "tga/audio_beats.h"
#include "tga/error.h"
#include "tga/import.h"
#include "tga/meter.h"
#include "tga/random.h"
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
      const Recording rec =
          apply_skeleton_map(bvh_to_recording(d.clip, 0.01, UpAxis::y, 100), builtin_skeleton_map("tga20"), "ref");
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

namespace {

// The song's beats inside the span of the motion beats mapped onto its clock.
std::vector<double> song_beats_in(const std::vector<double>& song, const std::vector<double>& mapped) {
  std::vector<double> out;
  for (double t : song)
    if (t >= mapped.front() - 0.07 && t <= mapped.back() + 0.07) out.push_back(t);
  return out;
}

}  // namespace

// The done-when of issue 16 on the four music-to-dance recordings.
TEST_CASE("Beats estimated from real dances: ChoreoNet tempo, the song's beats, the waltz's bar", "[beats][data]") {
  const std::string root = test_util::shared_data("mocap/music_to_dance");
  for (auto [dance, bar] :
       {std::pair{"DANCE_W_3", 3}, std::pair{"DANCE_R_3", 4}, std::pair{"DANCE_C_2", 4}, std::pair{"DANCE_R_2", 4}}) {
    const std::string path = root + "/" + dance;
    if (!std::filesystem::exists(path + "/audio.mp3") || !std::filesystem::exists(root + "/choreonet_annotations")) {
      WARN("skipped: " << path << " or its annotations are absent (the shared mocap data is not on this machine)");
      continue;
    }
    const auto counts = test_util::choreonet_counts(root + "/choreonet_annotations", dance);
    REQUIRE(counts.bpm > 0);
    const auto m = import_motion(path, ImportOptions{});
    const BeatEstimate est = estimate_beats_from_motion(m.tga20, bar);
    // The song's beats (aubio), on the motion's clock through the linear
    // clock fit (the mocap clock drifts 1-2.5 % against the song).
    const AudioBeats song = track_beats_from_audio(path + "/audio.mp3", NAN, bar);
    const ClockFit fit = fit_clock(est.beats.times, song.beats.times);
    std::vector<double> mapped;
    for (double t : est.beats.times) mapped.push_back(fit.to_song(t));
    const double f = beat_f_measure(song_beats_in(song.beats.times, mapped), mapped);
    INFO(dance << ": motion " << est.bpm << " BPM, ChoreoNet " << counts.bpm << ", confidence " << est.confidence
               << "; clock drift " << fit.drift_percent() << " %, F " << f << "; " << est.beats.notes[1]);
    CHECK(std::abs(est.bpm / counts.bpm - 1) < 0.03);
    CHECK(f >= 0.8);
    CHECK(est.reliable());
    CHECK_THAT(est.beats.notes[1], Catch::Contains("metrical level"));
    if (bar != 3) continue;
    // The waltz's bars: ChoreoNet's units are whole bars from its first
    // counted beat, so a beat labelled 1 is a whole number of bars after
    // the estimated beat nearest that start.
    size_t first = 0;
    for (size_t i = 0; i < est.beats.times.size(); ++i)
      if (std::abs(est.beats.times[i] - counts.start_s) < std::abs(est.beats.times[first] - counts.start_s)) first = i;
    REQUIRE(std::abs(est.beats.times[first] - counts.start_s) < 0.25 * 60 / counts.bpm);
    int on_one = 0, labelled = 0;
    for (size_t i = static_cast<size_t>(est.beats.downbeat); i < est.beats.times.size(); i += 3, ++labelled)
      on_one += (static_cast<long>(i) - static_cast<long>(first)) % 3 == 0;
    INFO("downbeats on the bar's first beat: " << on_one << " of " << labelled);
    CHECK(on_one >= 0.8 * labelled);
  }
}

TEST_CASE("Random jitter has no reliable tempo", "[beats]") {
  // A body standing still with 1 cm of tracking noise: whatever period
  // comes out, its confidence or its halves say it is not a beat.
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    Recording r;
    for (int j = 0; j < kTga20JointCount; ++j) r.joint_names.emplace_back(tga20_name(j));
    Rng rng(seed);
    r.positions.resize(6000 * kTga20JointCount);
    for (auto& p : r.positions)
      p = Vec3(0, 0, 1) + 0.01 * Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    r.source.path = "jitter.csv";
    try {
      const BeatEstimate est = estimate_beats_from_motion(r, 4);
      INFO("seed " << seed << ": " << est.bpm << " BPM, confidence " << est.confidence);
      CHECK_FALSE(est.reliable());
    } catch (const BeatsNotFound&) {
      SUCCEED("nothing repeats");
    }
  }
}

TEST_CASE("The tempo from motion stays inside the range asked for", "[beats]") {
  ReferenceDanceSpec spec;
  spec.style = DanceStyle::samba, spec.bpm = 96, spec.seconds = 30, spec.seed = 11;
  const auto d = make_reference_dance(spec);
  const Recording rec =
      apply_skeleton_map(bvh_to_recording(d.clip, 0.01, UpAxis::y, 100), builtin_skeleton_map("tga20"), "ref");
  // 96 BPM is outside 80-95: the result is inside it (or nothing is found).
  for (auto [lo, hi] :
       {std::pair{80.0, 95.0}, std::pair{100.0, 120.0}, std::pair{40.0, 60.0}, std::pair{60.0, 180.0}}) {
    try {
      const BeatEstimate est = estimate_beats_from_motion(rec, 2, lo, hi);
      INFO(lo << "-" << hi << ": " << est.bpm);
      CHECK(est.bpm >= lo);
      CHECK(est.bpm <= hi);
      CHECK_THAT(est.beats.notes[0], Catch::Contains("searched " + std::to_string(static_cast<int>(lo)) + "-" +
                                                     std::to_string(static_cast<int>(hi))));
    } catch (const BeatsNotFound& e) {
      CHECK_THAT(e.what(), Catch::Contains("no beat found"));
    }
  }
  // Inside the range, the true level: 48 BPM at half tempo.
  CHECK(estimate_beats_from_motion(rec, 2, 40, 60).bpm == Approx(48).epsilon(0.01));
  CHECK(estimate_beats_from_motion(rec, 2).bpm == Approx(96).epsilon(0.01));
}

TEST_CASE("The waltz reference dancer: 3/4 from its motion, the downbeat on 1", "[beats]") {
  for (double bpm : {78.0, 87.0, 96.0}) {
    ReferenceDanceSpec spec;
    spec.style = DanceStyle::waltz, spec.bpm = bpm, spec.seconds = 30, spec.seed = 4;
    const auto d = make_reference_dance(spec);
    REQUIRE(d.beats_per_bar == 3);
    const Recording rec =
        apply_skeleton_map(bvh_to_recording(d.clip, 0.01, UpAxis::y, 100), builtin_skeleton_map("tga20"), "ref");
    const BeatEstimate est = estimate_beats_from_motion(rec, 3);
    INFO("waltz at " << bpm << " BPM: estimated " << est.bpm << ", confidence " << est.confidence << "; "
                     << est.beats.notes[0]);
    CHECK(std::abs(est.bpm / bpm - 1) < 0.01);
    CHECK(est.reliable());
    CHECK_THAT(est.beats.notes[0], Catch::Contains("rises and falls"));
    // Every estimated beat labelled 1 is a true downbeat (true beat k with k % 3 == 0).
    const double period = 60 / bpm;
    int on_one = 0, labelled = 0, phase_matched = 0;
    double offset = 0;
    for (size_t i = 0; i < est.beats.times.size(); ++i) {
      const long k = std::lround((est.beats.times[i] - d.beats.times[0]) / period);
      if (std::abs(est.beats.times[i] - d.beats.times[0] - k * period) < 0.25 * period)
        offset += est.beats.times[i] - d.beats.times[0] - k * period, ++phase_matched;
      if ((static_cast<long>(i) - est.beats.downbeat) % 3 == 0 && static_cast<long>(i) >= est.beats.downbeat)
        on_one += k % 3 == 0, ++labelled;
    }
    CHECK(on_one == labelled);
    CHECK(phase_matched >= static_cast<int>(est.beats.times.size()) - 2);
    CHECK(std::abs(offset / phase_matched) < 0.020);
  }
}
