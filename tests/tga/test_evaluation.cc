#include <catch2/catch.hpp>
#include <cmath>
#include <functional>

#include "tga/analysis.h"
#include "tga/evaluation.h"
#include "tga/tga20.h"

using namespace tga;

namespace {
Recording body(int frames, double rate, const std::function<Vec3(int f, int j)>& at) {
  Recording r;
  for (int j = 0; j < kTga20JointCount; ++j) r.joint_names.emplace_back(tga20_name(j));
  r.frame_rate_hz = rate;
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < kTga20JointCount; ++j) r.positions.push_back(at(f, j));
  return r;
}
Vec3 wiggle(int f, int j) { return Vec3(std::sin(0.1 * f + j), std::cos(0.07 * f * (j + 1)), 0.01 * j * f); }
}  // namespace

TEST_CASE("Similarity r is 1 for identical and -1 for negated sequences", "[evaluation]") {
  const Recording a = body(300, 100, wiggle);
  const Recording neg = body(300, 100, [](int f, int j) { return Vec3(-wiggle(f, j)); });
  const Recording shifted = body(300, 100, [](int f, int j) { return Vec3(wiggle(f, j) + Vec3(5, -2, 1)); });
  CHECK(similarity_r(a, a, 300) == Approx(1.0).margin(1e-12));
  CHECK(similarity_r(a, neg, 300) == Approx(-1.0).margin(1e-12));
  CHECK(similarity_r(a, shifted, 300) == Approx(1.0).margin(1e-12));  // means are removed per joint and axis
}

TEST_CASE("Variance across cycles is zero for identical cycles and d^2/6 for an x offset", "[evaluation]") {
  // Period 1 s at 100 Hz; the second cycle is moved by d along x.
  auto cycle = [](int f, int j) {
    return Vec3(0.1 * std::sin(2 * M_PI * f / 100.0 + j), 0.05 * std::cos(2 * M_PI * f / 100.0), 0.2 * j);
  };
  const Recording same = body(301, 100, cycle);
  CHECK(cycle_variance_mm2(same, {0.0, 1.0, 2.0, 3.0}) < 1e-9);
  const double d = 0.010;
  const Recording moved =
      body(201, 100, [&](int f, int j) { return Vec3(cycle(f, j) + (f >= 100 ? Vec3(d, 0, 0) : Vec3::Zero())); });
  // Two cycles, C - 1 = 1: var = d^2 / 2 on x, 0 on y and z.
  CHECK(cycle_variance_mm2(moved, {0.0, 1.0, 2.0}, 50) == Approx(1e6 * d * d / 2 / 3).epsilon(0.02));
}

TEST_CASE("Body size error of a body scaled by s is (1 - s) * 100", "[evaluation]") {
  const Recording a = body(50, 100, wiggle);
  std::array<double, kTga20JointCount> lengths{};
  const auto seg = tga20_segment_lengths(a);
  for (int j = 1; j < kTga20JointCount; ++j) lengths[static_cast<size_t>(j)] = seg[static_cast<size_t>(j)].mean;
  for (double s : {0.9, 1.0, 1.25}) {
    const Recording scaled = body(50, 100, [&](int f, int j) { return Vec3(s * wiggle(f, j)); });
    CHECK(interpolation_error_percent(scaled, lengths) == Approx((1 - s) * 100).margin(1e-9));
  }
}

TEST_CASE("Dim and Reduction match the paper's Table 2", "[evaluation]") {
  auto rounded = [](double x) { return std::floor(x * 100 + 0.5) / 100; };
  // samba (B = 2) and Charleston (B = 4): Fixed (S = 3) and Variability (S = 4) at r = 1, 2, 4, 8.
  const double samba_fixed[] = {0.50, 0.25, 0.13, 0.06}, samba_var[] = {0.38, 0.19, 0.09, 0.05};
  const int samba_dim_fixed[] = {120, 240, 480, 960}, samba_dim_var[] = {160, 320, 640, 1280};
  const double charl_fixed[] = {0.25, 0.13, 0.06, 0.03}, charl_var[] = {0.19, 0.09, 0.05};
  const int charl_dim_fixed[] = {240, 480, 960, 1920}, charl_dim_var[] = {320, 640, 1280, 2560};
  const int res[] = {1, 2, 4, 8};
  for (int i = 0; i < 4; ++i) {
    CHECK(model_dimensionality(20, 3, 2 * res[i]) == samba_dim_fixed[i]);
    CHECK(model_dimensionality(20, 4, 2 * res[i]) == samba_dim_var[i]);
    CHECK(model_dimensionality(20, 3, 4 * res[i]) == charl_dim_fixed[i]);
    CHECK(model_dimensionality(20, 4, 4 * res[i]) == charl_dim_var[i]);
    CHECK(rounded(reduction_factor(3, 2 * res[i])) == Approx(samba_fixed[i]));
    CHECK(rounded(reduction_factor(4, 2 * res[i])) == Approx(samba_var[i]));
    CHECK(rounded(reduction_factor(3, 4 * res[i])) == Approx(charl_fixed[i]));
    if (i < 3) CHECK(rounded(reduction_factor(4, 4 * res[i])) == Approx(charl_var[i]));
  }
  // The paper prints 0.03N for Charleston Variability-8; Eq. 10 gives
  // 60N / 2560 = 0.023N (its Dim, 2560, is right).
  CHECK(reduction_factor(4, 32) == Approx(60.0 / 2560));
}

TEST_CASE("Beat alignment: speed minima on the beats score 1", "[evaluation]") {
  // x(t) = t - T/(2 pi) sin(2 pi t / T): speed 1 - cos(2 pi t / T), zero
  // only at t = phase + k T. The phase sits between two frames, where ginga
  // (like FACT) places the velocity of a frame pair.
  const double T = 0.5, phase = 0.005;
  auto x = [&](double t) { return (t - phase) - T / (2 * M_PI) * std::sin(2 * M_PI * (t - phase) / T); };
  const Recording r = body(1000, 100, [&](int f, int j) { return Vec3(x(f / 100.0), 0, 0.1 * j); });
  const std::vector<double> mb = motion_beats(r);
  std::vector<double> music;
  for (int k = 1; phase + k * T < 9.99; ++k)
    music.push_back(phase + k * T);  // k = 0 sits on the first frame pair: no minimum there
  REQUIRE(mb.size() == music.size());
  const BeatAlignment on = beat_alignment(mb, music);
  CHECK(on.fact == Approx(1.0).margin(1e-3));
  CHECK(on.bailando == Approx(1.0).margin(1e-3));
  // Music beats 50 ms (one sigma) late: exp(-1/2).
  std::vector<double> late;
  for (double b : music) late.push_back(b + 0.05);
  CHECK(beat_alignment(music, late).fact == Approx(std::exp(-0.5)).margin(1e-9));
  // Twice as many music beats: FACT (over motion beats) stays 1, Bailando
  // (over music beats) halves.
  std::vector<double> dense;
  for (double b : music) dense.push_back(b), dense.push_back(b + T / 2);
  const BeatAlignment d = beat_alignment(music, dense);
  CHECK(d.fact == Approx(1.0));
  CHECK(d.bailando == Approx(0.5).margin(1e-3));
}

TEST_CASE("Physical foot contact is zero with planted feet and v_l * v_r * 10^4 when both slide", "[evaluation]") {
  // Root accelerating uniformly (normalised acceleration 1 at every frame).
  auto root = [](int f) { return Vec3(0.5 * 0.001 * f * f, 0, 1); };
  const Recording planted = body(90, 30, [&](int f, int j) { return j == kRoot ? root(f) : Vec3(0.1 * j, 0, 0); });
  CHECK(physical_foot_contact(planted) == Approx(0.0).margin(1e-12));
  const double v = 0.01;  // m per frame at 30 fps, both feet
  const Recording sliding = body(90, 30, [&](int f, int j) {
    if (j == kRoot) return root(f);
    if (j == kLeftAnkle || j == kLeftToe || j == kRightAnkle || j == kRightToe) return Vec3(v * f, 0.1 * j, 0);
    return Vec3(0.1 * j, 0, 0.5);
  });
  CHECK(physical_foot_contact(sliding) == Approx(1e4 * v * v).epsilon(1e-6));
}
