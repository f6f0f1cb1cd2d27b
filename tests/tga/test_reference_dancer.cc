#include <catch2/catch.hpp>
#include <sstream>

#include "tga/reference_dancer.h"
#include "tga/skeleton_map.h"

using namespace tga;

namespace {
Recording tga20_of(const ReferenceDance& d) {
  return apply_skeleton_map(bvh_to_recording(d.clip, 0.01, UpAxis::y, 0), builtin_skeleton_map("tga20"), "ref");
}

// Mean over (phase, joint, axis) of the variance across cycles of the
// centroid-relative positions, mm^2 (as the paper's v, Eq. 8).
double cycle_variance_mm2(const Recording& r, double first_downbeat, double bar_s) {
  const int cycles = static_cast<int>((r.duration() - first_downbeat) / bar_s) - 1;
  double total = 0;
  int count = 0;
  for (int s = 0; s < 40; ++s)
    for (int j = 0; j < r.joints(); ++j)
      for (int ax = 0; ax < 3; ++ax) {
        std::vector<double> v;
        for (int c = 0; c < cycles; ++c) {
          // Positions at the exact phase, linear between frames.
          const double x = (first_downbeat + (c + s / 40.0) * bar_s) * r.frame_rate_hz;
          const int f = static_cast<int>(x);
          const double a = x - f;
          auto at = [&](int k) { return (1 - a) * r.at(f, k)[ax] + a * r.at(f + 1, k)[ax]; };
          double centroid = 0;
          for (int k = 0; k < r.joints(); ++k) centroid += at(k) / r.joints();
          v.push_back(1000 * (at(j) - centroid));
        }
        double mean = 0, var = 0;
        for (double x : v) mean += x / cycles;
        for (double x : v) var += (x - mean) * (x - mean) / (cycles - 1);
        total += var;
        ++count;
      }
  return total / count;
}
}  // namespace

TEST_CASE("Reference dancers without variation repeat exactly every bar", "[reference]") {
  for (auto [style, bpm, bar_frames] :
       {std::tuple{DanceStyle::samba, 80.0, 150}, std::tuple{DanceStyle::charleston, 120.0, 200}}) {
    ReferenceDanceSpec spec;
    spec.style = style;
    spec.bpm = bpm;
    spec.seconds = 8;
    spec.variation = 0;
    const Recording r = tga20_of(make_reference_dance(spec));
    double worst = 0, moved = 0;
    for (int f = 0; f + bar_frames < r.frames(); ++f)
      for (int j = 0; j < kTga20JointCount; ++j) {
        worst = std::max(worst, (r.at(f + bar_frames, j) - r.at(f, j)).norm());
        moved = std::max(moved, (r.at(f + bar_frames / 4, j) - r.at(f, j)).norm());
      }
    INFO(dance_style_name(style));
    CHECK(worst < 1e-9);
    CHECK(moved > 0.05);  // and it does dance within the bar
  }
}

TEST_CASE("Reference dancers keep bone lengths and feet on the floor", "[reference]") {
  for (DanceStyle style : {DanceStyle::samba, DanceStyle::charleston}) {
    ReferenceDanceSpec spec;
    spec.style = style;
    spec.seconds = 10;
    const Recording r = tga20_of(make_reference_dance(spec));
    for (const auto& l : tga20_segment_lengths(r)) CHECK(l.max - l.min <= 1e-9 * std::max(1.0, l.mean));
    double lowest = 1e9;
    for (int f = 0; f < r.frames(); ++f)
      for (int j = 0; j < kTga20JointCount; ++j) lowest = std::min(lowest, r.at(f, j).z());
    CHECK(lowest > -1e-6);
    CHECK(lowest < 1e-3);  // a toe touches the floor
    const double height = r.at(0, kHead).z() - std::min(r.at(0, kLeftToe).z(), r.at(0, kRightToe).z());
    CHECK(height > 1.3);
    CHECK(height < 1.6);  // head centre of a 1.66 m dancer, knees bent
  }
}

TEST_CASE("Reference dancers vary from cycle to cycle like captured dancers", "[reference]") {
  for (auto [style, lo, hi] :
       {std::tuple{DanceStyle::samba, 200.0, 2000.0}, std::tuple{DanceStyle::charleston, 1000.0, 8000.0}}) {
    ReferenceDanceSpec spec;
    spec.style = style;
    spec.seconds = 30;
    const auto d = make_reference_dance(spec);
    const double v = cycle_variance_mm2(tga20_of(d), spec.first_downbeat_s, d.beats_per_bar * 60.0 / d.bpm);
    INFO(dance_style_name(style) << " v = " << v << " mm^2");
    CHECK(v > lo);
    CHECK(v < hi);
    spec.variation = 0;
    const auto d0 = make_reference_dance(spec);
    CHECK(cycle_variance_mm2(tga20_of(d0), spec.first_downbeat_s, d.beats_per_bar * 60.0 / d.bpm) <
          0.01);  // interpolation noise only
  }
}

TEST_CASE("Reference dancers are deterministic in their seed", "[reference]") {
  ReferenceDanceSpec spec;
  spec.seconds = 3;
  spec.seed = 42;
  const auto a = make_reference_dance(spec), b = make_reference_dance(spec);
  CHECK(a.clip.values == b.clip.values);
  spec.seed = 43;
  CHECK(make_reference_dance(spec).clip.values != a.clip.values);
}

TEST_CASE("The beat file matches the tempo and bar", "[reference]") {
  ReferenceDanceSpec spec;
  spec.style = DanceStyle::charleston;
  spec.seconds = 10;
  const auto d = make_reference_dance(spec);
  CHECK(d.bpm == 111);
  CHECK(d.beats_per_bar == 4);
  REQUIRE(d.beats.times.size() == 19);  // 0.25 s + k * 60/111 s up to 10 s
  std::istringstream in(format_beat_file(d.beats, d.beats_per_bar));
  std::string line;
  REQUIRE(std::getline(in, line));
  CHECK(line == "# clock: motion");  // the dance's own clock
  int k = 0;
  while (std::getline(in, line)) {
    double t = 0;
    char label[16] = {};
    REQUIRE(std::sscanf(line.c_str(), "%lf\t%15s", &t, label) == 2);
    CHECK(t == Approx(0.25 + k * 60.0 / 111).margin(1e-6));
    CHECK(std::string(label) == std::to_string(k / 4 + 1) + "." + std::to_string(k % 4 + 1));
    ++k;
  }
  CHECK(k == 19);
}
