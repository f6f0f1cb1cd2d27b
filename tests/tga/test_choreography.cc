// Choreography models (issue 17): hand-built dances with known units, the
// model file, synthesis, the decision, and the shared real dances.
#include <catch2/catch.hpp>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "choreonet.h"
#include "reference_tga20.h"
#include "test_util.h"
#include "tga/audio_beats.h"
#include "tga/choreography.h"
#include "tga/choreonet_reference.h"
#include "tga/dance_fit.h"
#include "tga/evaluation.h"
#include "tga/experiment.h"
#include "tga/import.h"
#include "tga/reference_dancer.h"
#include "tga/skeleton_map.h"
#include "tga/unit_index.h"

using namespace tga;

namespace {

// A standing TGA-20 body (m), root at 1 m.
Pose standing_body() {
  Pose p;
  const double z[kTga20JointCount] = {1.0, 0.98, 0.55, 0.1, 0.05, 0.98, 0.55, 0.1, 0.05, 1.25,
                                      1.5, 1.7,  1.45, 1.2, 0.95, 0.85, 1.45, 1.2, 0.95, 0.85};
  const double y[kTga20JointCount] = {0, 0.1, 0.1,  0.1, 0.1, -0.1, -0.1,  -0.1, -0.1, 0,
                                      0, 0,   0.18, 0.2, 0.2, 0.2,  -0.18, -0.2, -0.2, -0.2};
  for (int j = 0; j < kTga20JointCount; ++j)
    p[static_cast<size_t>(j)] = Vec3(j == kLeftToe || j == kRightToe ? 0.12 : 0, y[j], z[j]);
  return p;
}

// Unit u at bar phase s in [0, 1]: the arms turned about the shoulders and
// the left leg about its hip (bones kept), zero turn at both ends, so bars
// join smoothly whatever the order.
Pose unit_pose(const Pose& body, int u, double s) {
  const double bump = std::sin(M_PI * s) * std::sin(M_PI * s);
  const double angle = u == 2 ? 0.7 * std::sin(2 * M_PI * s) : (u == 0 ? 0.8 : 0.9) * bump;
  Pose p = body;
  auto turn = [&](int pivot, std::initializer_list<int> joints, const Vec3& axis, double a) {
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(a, axis.normalized()).toRotationMatrix();
    for (int j : joints)
      p[static_cast<size_t>(j)] =
          body[static_cast<size_t>(pivot)] + rot * (body[static_cast<size_t>(j)] - body[static_cast<size_t>(pivot)]);
  };
  const Vec3 axis = u == 1 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  turn(kLeftShoulder, {kLeftElbow, kLeftWrist, kLeftFinger}, axis, -angle);
  turn(kRightShoulder, {kRightElbow, kRightWrist, kRightFinger}, axis, u == 1 ? angle : -angle);
  turn(kLeftHip, {kLeftKnee, kLeftAnkle, kLeftToe}, Vec3(0, 1, 0), -0.15 * (u + 1) * std::sin(M_PI * s));
  return p;
}

// A dance of `bars` bars, bar b at phase s in [0, 1] posed by pose_at: 2 s
// bars of 4 beats at 120 BPM, 100 Hz, from t = 0; 1 mm of seeded noise so
// no two bars are equal.
Recording dance_of_bars(size_t bars, const std::function<Pose(size_t, double)>& pose_at, uint64_t seed) {
  Recording r;
  for (int j = 0; j < kTga20JointCount; ++j) r.joint_names.emplace_back(tga20_name(j));
  r.source.path = "units.csv";
  Rng rng(seed);
  const int per_bar = 200;
  for (size_t b = 0; b < bars; ++b)
    for (int f = 0; f < per_bar + (b + 1 == bars ? 1 : 0); ++f) {
      const Pose p = pose_at(b, static_cast<double>(f) / per_bar);
      for (const Vec3& x : p) r.positions.push_back(x + 0.001 * Vec3(rng.uniform(), rng.uniform(), rng.uniform()));
    }
  return r;
}

// A dance of known units in a known order.
Recording dance_of_units(const std::vector<int>& order, uint64_t seed = 3) {
  const Pose body = standing_body();
  return dance_of_bars(
      order.size(), [&](size_t b, double s) { return unit_pose(body, order[b], s); }, seed);
}

// A dance of bars each made of two half-bar motions (unit_pose's motions
// danced over half a bar each).
Recording dance_of_halves(const std::vector<std::array<int, 2>>& bars, uint64_t seed = 3) {
  const Pose body = standing_body();
  return dance_of_bars(
      bars.size(),
      [&](size_t b, double s) {
        return s < 0.5 ? unit_pose(body, bars[b][0], 2 * s) : unit_pose(body, bars[b][1], 2 * s - 1);
      },
      seed);
}

BeatList beats_every(double period_s, int beats) {
  BeatList b;
  for (int i = 0; i <= beats; ++i) b.times.push_back(i * period_s);
  return b;
}

std::vector<int> unit_sequence(const ChoreographyModel& m, int dance = 0) {
  std::vector<int> s;
  for (const DanceBar& b : m.dances[static_cast<size_t>(dance)].bars) s.push_back(b.unit);
  return s;
}

// Largest relative bone-length error over the key-poses.
double worst_bone_error(const KeyPoses& k, const std::array<double, kTga20JointCount>& lengths) {
  double worst = 0;
  for (const Pose& p : k.poses)
    for (int j = 1; j < kTga20JointCount; ++j) {
      const double l = (p[static_cast<size_t>(j)] - p[static_cast<size_t>(tga20_parent(j))]).norm();
      worst = std::max(worst, std::abs(l / lengths[static_cast<size_t>(j)] - 1));
    }
  return worst;
}

// r (Eq. 7) of a synthesis against the capture over the synthesis's span.
double r_against(const Recording& syn, const Recording& cap) {
  const double t0 = frame_time(syn, 0);
  INFO("synthesis " << t0 << " + " << syn.frames() << " frames; capture to " << frame_time(cap, cap.frames() - 1));
  const int n = std::min(syn.frames(), static_cast<int>(std::floor((frame_time(cap, cap.frames() - 1) - t0) * 100)));
  return similarity_r(excerpt(syn, t0, n, true), excerpt(cap, t0, n, true), n);
}

}  // namespace

TEST_CASE("A dance of 3 known units in a known order gives back 3 units and that order", "[choreography]") {
  const std::vector<int> order = {0, 1, 0, 2, 1, 0, 2, 2};
  const Recording rec = dance_of_units(order);
  const MetricGrid grid = make_metric_grid(beats_every(0.5, 4 * 8), 4, 2);
  REQUIRE(grid.cycles == 8);
  const Score score = make_score(rec, grid);
  const ChoreographyModel m = analyse_choreography({score}, "units");
  REQUIRE(m.units.size() == 3);
  CHECK(unit_sequence(m) == order);  // first appearances number the units 0, 1, 2 as the order does
  CHECK(m.units[0].occurrences == 3);
  CHECK(m.units[2].occurrences == 3);
  CHECK(m.units[1].occurrences == 2);
  // The transition graph: unit 0 was followed by 1, 2 and 2.
  CHECK(m.units[0].successors == std::vector<int>{1, 2, 2});
  // Spheres over 3 occurrences of a unit with 1 mm noise: millimetres.
  for (const auto& c : m.units[0].joints[kLeftWrist].classes) CHECK(c.radius < 0.003);
}

TEST_CASE("The active vocabulary: a unit not danced while as many others were is closed", "[choreography]") {
  // Two active units: the least recently danced one is closed when a third
  // begins, and a later bar like it begins a new unit; dancing a unit keeps
  // it active. Bars only (the halves cleared), both searches alike.
  auto units_of = [](const std::vector<int>& order, int active, UnitSearch search) {
    Score s =
        make_score(dance_of_units(order), make_metric_grid(beats_every(0.5, 4 * static_cast<int>(order.size())), 4, 2));
    for (ScoreBar& b : s.bars) b.halves.clear();
    return unit_sequence(analyse_choreography({s}, "units", 0, search, active));
  };
  for (UnitSearch search : {UnitSearch::indexed, UnitSearch::exhaustive}) {
    CHECK(units_of({0, 1, 2, 0}, 3, search) == std::vector<int>{0, 1, 2, 0});
    CHECK(units_of({0, 1, 2, 0}, 2, search) == std::vector<int>{0, 1, 2, 3});        // 0 closed when 2 began
    CHECK(units_of({0, 1, 0, 2, 0}, 2, search) == std::vector<int>{0, 1, 0, 2, 0});  // 1 closed, not 0
    CHECK(units_of({0, 1, 2, 1, 0}, 2, search) == std::vector<int>{0, 1, 2, 1, 3});
    CHECK(units_of({0, 1, 2, 0}, 1, search) == std::vector<int>{0, 1, 2, 3});
    CHECK(units_of({0, 0, 1, 1, 0}, 1, search) == std::vector<int>{0, 0, 1, 1, 2});
  }
}

TEST_CASE("The active vocabulary: the bars that begin a unit next to a closed one are counted", "[choreography]") {
  // Motions 0, 1, 2 danced twice with two active units, bars only. Hand
  // count: 2 begins unit 2 and closes unit 0; 0 again begins unit 3 next to
  // closed unit 0 (1), closing unit 1; 1 begins unit 4 next to it (2),
  // closing 2; 2 begins unit 5 next to it (3). Closing alone counts
  // nothing: in 0 1 2 1 2, unit 0 closes and no bar like it comes back.
  auto analysed = [](const std::vector<int>& order, int active, UnitSearch search) {
    Score s =
        make_score(dance_of_units(order), make_metric_grid(beats_every(0.5, 4 * static_cast<int>(order.size())), 4, 2));
    for (ScoreBar& b : s.bars) b.halves.clear();
    return analyse_choreography({s}, "units", 0, search, active);
  };
  for (UnitSearch search : {UnitSearch::indexed, UnitSearch::exhaustive}) {
    const ChoreographyModel twice = analysed({0, 1, 2, 0, 1, 2}, 2, search);
    CHECK(unit_sequence(twice) == std::vector<int>{0, 1, 2, 3, 4, 5});
    CHECK(twice.active_units == 2);
    CHECK(twice.reopened_bars == 3);
    CHECK(twice.reopened_halves == 0);
    char mm[16];
    std::snprintf(mm, sizeof mm, "%.0f", 1000 * twice.join_distance_m);
    CHECK(closed_units_note(twice) == "3 bars and 0 half-bars began a new unit within " + std::string(mm) +
                                          " mm of one of the 2 units closed last (a unit closes once 2 others were "
                                          "danced after it): the vocabulary holds duplicates");
    const ChoreographyModel back = analysed({0, 1, 2, 1, 2}, 2, search);
    CHECK(unit_sequence(back) == std::vector<int>{0, 1, 2, 1, 2});
    CHECK(back.reopened_bars == 0);
    CHECK(closed_units_note(back).empty());
    // Only the active_units units closed most recently are searched: with
    // one active unit, unit 0 is pushed out of them (by unit 1) before the
    // last bar begins unit 3 next to it, so that bar is not counted.
    const ChoreographyModel one = analysed({0, 1, 2, 0}, 1, search);
    CHECK(unit_sequence(one) == std::vector<int>{0, 1, 2, 3});
    CHECK(one.reopened_bars == 0);
    // All units active: nothing closes, nothing is counted.
    CHECK(analysed({0, 1, 2, 0, 1, 2}, 3, search).reopened_bars == 0);
  }
  // The half-bars keep their own count: three bars of two motions each,
  // [0|1] [2|0] [1|2], no two bars alike. With three active units each
  // half recurs, so every bar is danced as two half-bar units; with two,
  // the halves go as the bars did above (3 counted), none recurs, and the
  // bars stay whole.
  const Score halves =
      make_score(dance_of_halves({{0, 1}, {2, 0}, {1, 2}}), make_metric_grid(beats_every(0.5, 12), 4, 2));
  for (UnitSearch search : {UnitSearch::indexed, UnitSearch::exhaustive}) {
    const ChoreographyModel all = analyse_choreography({halves}, "halves", 0, search, 3);
    CHECK(unit_sequence(all) == std::vector<int>{0, 1, 2, 0, 1, 2});
    CHECK(all.reopened_halves == 0);
    const ChoreographyModel two = analyse_choreography({halves}, "halves", 0, search, 2);
    CHECK(unit_sequence(two) == std::vector<int>{0, 1, 2});
    CHECK(two.reopened_bars == 0);
    CHECK(two.reopened_halves == 3);
    CHECK_THAT(closed_units_note(two), Catch::StartsWith("0 bars and 3 half-bars began a new unit"));
  }
}

TEST_CASE("A bar made of two halves that recur elsewhere is danced as two half-bar units", "[choreography]") {
  // P = [0|1] and Q = [1|2] recur as bars; X = [0|2] is no other bar, but
  // its first half is P's and its second Q's.
  const std::vector<std::array<int, 2>> bars = {{0, 1}, {1, 2}, {0, 2}, {0, 1}, {1, 2}};
  const Recording rec = dance_of_halves(bars);
  const MetricGrid grid = make_metric_grid(beats_every(0.5, 4 * 5), 4, 2);
  const Score score = make_score(rec, grid);
  REQUIRE(score.bars[2].halves.size() == 2);
  CHECK(score.bars[2].halves[0].poses.size() == 5);  // W/2 + 1 at B 4, r 2
  // The grid-aligned distances the decision reads: X is far from both
  // bars, its halves are near P's first and Q's second.
  const ChoreographyModel m = analyse_choreography({score}, "halves");
  const double tau = m.join_distance_m;
  CHECK(bar_distance(score.bars[2], score.bars[0]) > tau);
  CHECK(bar_distance(score.bars[2], score.bars[1]) > tau);
  CHECK(bar_distance(score.bars[2].halves[0], score.bars[0].halves[0]) < tau);
  CHECK(bar_distance(score.bars[2].halves[1], score.bars[1].halves[1]) < tau);
  CHECK(unit_sequence(m) == std::vector<int>{0, 1, 2, 3, 0, 1});
  REQUIRE(m.units.size() == 4);
  CHECK(m.units[0].beats == 4);
  CHECK(m.units[1].beats == 4);
  CHECK(m.units[2].beats == 2);
  CHECK(m.units[3].beats == 2);
  // The half-bar units' spheres pool every half grouped in them: P's first
  // halves and X's, Q's second halves and X's.
  CHECK(m.units[2].occurrences == 3);
  CHECK(m.units[3].occurrences == 3);
  CHECK(m.dance_bars(0) == 5);
  CHECK(m.placed_units() == 6);
  CHECK(m.units[2].successors == std::vector<int>{3});
  CHECK(m.numbers_stored() == 2 * (21 * 9 * 4 + 6) + 2 * (21 * 5 * 4 + 6) + 6 * 5);

  // The model file keeps the half-bar units (their own W/2 + 1 classes) bit for bit.
  const std::string text = format_choreography_model(m);
  CHECK(format_choreography_model(parse_choreography_model(text, "h.yaml")) == text);
  std::string misaligned = text;  // the first bar unit moved to after a half
  misaligned.replace(misaligned.find("      - [0, "), 12, "      - [2, ");
  CHECK_THAT(test_util::error_of([&] { parse_choreography_model(misaligned, "h.yaml"); }), Catch::Contains("mid-bar"));

  // Synthesis: the dance back, bar and half-bar aligned.
  const KeyPoses fixed = synthesize_choreography(m, grid, {});
  CHECK(fixed.poses.size() == grid.times.size() + 1);
  CHECK(r_against(interpolate_key_poses(fixed, cycle_view(m)), rec) > 0.98);
  // The walk past the dance keeps half-bar units in pairs filling bars.
  ChoreographySynthesisOptions opt;
  opt.seed = 4;
  const std::vector<PlannedUnit> plan = plan_choreography(m, 30, opt);
  int beats = 0;
  for (const PlannedUnit& p : plan) {
    const int b = m.units[static_cast<size_t>(p.bar.unit)].beats;
    if (b == 4) CHECK(beats % 4 == 0);
    beats += b;
  }
  CHECK(beats == 30 * 4);
  const MetricGrid longer = make_metric_grid(beats_every(0.5, 4 * 30), 4, 2);
  int walked = 0;
  CHECK(synthesize_choreography(m, longer, opt, &walked).poses.size() == longer.times.size() + 1);
  CHECK(walked == 25);

  // The same bars in 3/4 are not split (the meter does not split a 3-beat bar).
  const MetricGrid waltz = make_metric_grid(beats_every(2.0 / 3, 3 * 5), 3, 2);
  const Score three = make_score(rec, waltz);
  CHECK(three.bars[0].halves.empty());
  for (const MovementUnit& u : analyse_choreography({three}, "waltz").units) CHECK(u.beats == 3);
}

namespace {

// A joint's local speed at class m (m per beat), as choreography.h defines it.
double speed_at(const JointTopology& t, int n, int m, int resolution) {
  const int a = std::max(m - 1, 0), b = std::min(m + 1, n - 1);
  return (t.classes[static_cast<size_t>(b)].centroid - t.classes[static_cast<size_t>(a)].centroid).norm() * resolution /
         (b - a);
}

}  // namespace

TEST_CASE("A unit seen once gets spheres of its local variability", "[choreography]") {
  // Unit 0 recurs (its spheres: the 1 mm noise across its occurrences), unit 1 is seen once.
  const Recording rec = dance_of_units({0, 0, 1});
  const MetricGrid grid = make_metric_grid(beats_every(0.5, 12), 4, 2);
  const ChoreographyModel m = analyse_choreography({make_score(rec, grid)}, "once");
  REQUIRE(m.units.size() == 2);
  REQUIRE(m.units[1].occurrences == 1);
  const int n = m.classes() + 1;
  double moving = 0;
  for (const JointTopology& t : m.units[1].joints)
    for (int c = 0; c < n; ++c) {
      const double v = speed_at(t, n, c, 2);
      CHECK(t.classes[static_cast<size_t>(c)].radius == Approx(kLocalVariabilityBeats * v).margin(1e-12));
      moving = std::max(moving, v);
    }
  CHECK(moving > 0.1);                                             // the arms move: the spheres are not empty
  CHECK(m.units[0].joints[kLeftWrist].classes[2].radius < 0.003);  // the recurring unit's: the noise

  // A dance of one bar: the radius is the same at any resolution (a local
  // speed, not a grid step).
  const Recording one = dance_of_units({2});
  double wrist_mid[2] = {0, 0};
  for (int r : {2, 8}) {
    const MetricGrid g = make_metric_grid(beats_every(0.5, 4), 4, r);
    const ChoreographyModel single = analyse_choreography({make_score(one, g)}, "one");
    wrist_mid[r == 8] = single.units[0].joints[kLeftWrist].classes[static_cast<size_t>(g.classes() / 4)].radius;
    // Variability synthesis on the same grid: non-zero, and every joint
    // within its sphere plus the re-centring shift (the pose's mean
    // displacement, itself at most the mean radius) and the bone mismatch
    // of the capture (1 mm noise).
    ChoreographySynthesisOptions opt;
    opt.variability = true;
    opt.seed = 9;
    const KeyPoses fixed = synthesize_choreography(single, g, {}), var = synthesize_choreography(single, g, opt);
    double largest = 0;
    for (size_t c = 0; c < var.poses.size(); ++c) {
      double mean_radius = 0;
      for (const JointTopology& t : single.units[0].joints) mean_radius += t.classes[c].radius / kTga20JointCount;
      for (int j = 0; j < kTga20JointCount; ++j) {
        const double dev = (var.poses[c][static_cast<size_t>(j)] - fixed.poses[c][static_cast<size_t>(j)]).norm();
        const double r_j = single.units[0].joints[static_cast<size_t>(j)].classes[c].radius;
        CHECK(dev <= r_j + mean_radius + 0.005);
        largest = std::max(largest, dev);
      }
    }
    CHECK(largest > 0.001);
  }
  CHECK(wrist_mid[1] == Approx(wrist_mid[0]).epsilon(0.1));
}

TEST_CASE("Choreography model file: format and version checked, reads back bit for bit", "[choreography]") {
  const Recording rec = dance_of_units({0, 1, 2, 1});
  const ChoreographyModel m =
      analyse_choreography({make_score(rec, make_metric_grid(beats_every(0.5, 16), 4, 2))}, "units");
  const std::string text = format_choreography_model(m);
  CHECK(model_file_format(text, "m.yaml") == kChoreographyFormat);
  const ChoreographyModel back = parse_choreography_model(text, "m.yaml");
  CHECK(format_choreography_model(back) == text);
  CHECK(back.units[1].joints[kRightWrist].classes[3].centroid == m.units[1].joints[kRightWrist].classes[3].centroid);
  auto error = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return test_util::error_of([&] { parse_choreography_model(t, "m.yaml"); });
  };
  CHECK_THAT(error("version: 3", "version: 4"), Catch::Contains("version 4 is not supported"));
  // The active vocabulary's size: recorded, read back, checked.
  CHECK(text.find("\nactive_units: 512\n") != std::string::npos);
  const ChoreographyModel four = analyse_choreography({make_score(rec, make_metric_grid(beats_every(0.5, 16), 4, 2))},
                                                      "units", 0, UnitSearch::indexed, 4);
  CHECK(parse_choreography_model(format_choreography_model(four), "m.yaml").active_units == 4);
  CHECK_THAT(error("active_units: 512", "active_units: 0"),
             Catch::Contains("m.yaml") && Catch::Contains("field 'active_units': expected an integer >= 1"));
  CHECK_THAT(error("active_units: 512", "active_units: many"), Catch::Contains("field 'active_units'"));
  CHECK_THAT(error("active_units: 512\n", ""), Catch::Contains("missing field 'active_units'"));
  // A version 2 file (no 'active_units') reads as the same model, grouped
  // with the 512 units ginga's analysis used; a version 1 file (bar units,
  // no 'beats') too.
  std::string v2 = text;
  v2.replace(v2.find("version: 3"), 10, "version: 2");
  v2.erase(v2.find("active_units: 512\n"), 18);
  CHECK(format_choreography_model(parse_choreography_model(v2, "v2.yaml")) == text);
  std::string v1 = v2;
  v1.replace(v1.find("version: 2"), 10, "version: 1");
  for (size_t at; (at = v1.find("    beats: 4\n")) != std::string::npos;) v1.erase(at, 13);
  CHECK(format_choreography_model(parse_choreography_model(v1, "v1.yaml")) == text);
  CHECK_THAT(error("    beats: 4", "    beats: 3"), Catch::Contains("units[0].beats"));
  CHECK_THAT(error("format: ginga-choreography-model", "format: ginga-tga-model"), Catch::Contains("field 'format'"));
  CHECK_THAT(error("      - [0, ", "      - [9, "), Catch::Contains("dances[0].bars[0]"));
  CHECK_THAT(error("    successors: [", "    successors: [7, "), Catch::Contains("units[0].successors"));
  CHECK_THAT(error("  left_knee:", "  knee:"), Catch::Contains("segment_lengths_m.left_knee"));
  CHECK_THAT(test_util::error_of([&] { parse_choreography_model(text.substr(0, text.size() / 3), "m.yaml"); }),
             Catch::Contains("m.yaml"));
  CHECK(model_file_format(format_tga_model(TgaModel{}), "t.yaml") == kTgaModelFormat);
}

TEST_CASE("Choreography synthesis: the dance back, bones kept, seeded, walking or stopping", "[choreography]") {
  const std::vector<int> order = {0, 1, 0, 2, 1, 0, 2, 2};
  const Recording rec = dance_of_units(order);
  const MetricGrid grid = make_metric_grid(beats_every(0.5, 32), 4, 4);
  const ChoreographyModel m = analyse_choreography({make_score(rec, grid)}, "units");
  const KeyPoses fixed = synthesize_choreography(m, grid, {});
  CHECK(fixed.poses.size() == grid.times.size() + 1);
  CHECK(worst_bone_error(fixed, m.segment_lengths) < 1e-9);
  CHECK(r_against(interpolate_key_poses(fixed, cycle_view(m)), rec) > 0.98);

  ChoreographySynthesisOptions opt;
  opt.variability = true;
  opt.seed = 11;
  const KeyPoses a = synthesize_choreography(m, grid, opt), b = synthesize_choreography(m, grid, opt);
  CHECK(a.poses == b.poses);
  CHECK(worst_bone_error(a, m.segment_lengths) < 1e-9);
  opt.seed = 12;
  CHECK_FALSE(synthesize_choreography(m, grid, opt).poses == a.poses);

  // 20 bars from an 8-bar dance: 12 walked, each unit one the last was seen followed by.
  const MetricGrid longer = make_metric_grid(beats_every(0.5, 80), 4, 4);
  opt.variability = false;
  const std::vector<PlannedUnit> plan = plan_choreography(m, 20, opt);
  int walked = 0;
  for (size_t i = 1; i < plan.size(); ++i) {
    const auto& s = m.units[static_cast<size_t>(plan[i - 1].bar.unit)].successors;
    if (plan[i].walked) CHECK(std::find(s.begin(), s.end(), plan[i].bar.unit) != s.end());
    walked += plan[i].walked;
  }
  CHECK(walked == 12);
  int reported = 0;
  const KeyPoses walk = synthesize_choreography(m, longer, opt, &reported);
  CHECK(reported == 12);
  // Blended joins: no key-pose step larger than the dance's own largest.
  auto largest_step = [](const KeyPoses& k) {
    double s = 0;
    for (size_t i = 1; i < k.poses.size(); ++i)
      for (int j = 0; j < kTga20JointCount; ++j)
        s = std::max(s, (k.poses[i][static_cast<size_t>(j)] - k.poses[i - 1][static_cast<size_t>(j)]).norm());
    return s;
  };
  CHECK(largest_step(walk) <= 1.05 * largest_step(fixed));
  opt.continuation = Continuation::stop;
  const KeyPoses stop = synthesize_choreography(m, longer, opt);
  REQUIRE(stop.poses.size() == longer.times.size() + 1);
  CHECK(stop.poses.back() == stop.poses[8 * 16]);  // the closing pose of bar 8 held to the end
}

TEST_CASE("Fixed TGA synthesis keeps the bone lengths at every key-pose", "[choreography][synthesis]") {
  const Recording rec = dance_of_units({0, 1, 2, 0, 1, 2});
  const MetricGrid grid = make_metric_grid(beats_every(0.5, 24), 4, 2);
  const TgaModel cycle = analyse_tga(rec, grid, "units");
  CHECK(worst_bone_error(synthesize_key_poses(cycle, grid, {}), cycle.segment_lengths) < 1e-9);
  // The paper's centroids as they are: averaging bars of different units shortens the arms.
  CHECK(worst_bone_error(synthesize_key_poses(cycle, grid, {.bones = BoneLengths::centroids}), cycle.segment_lengths) >
        0.05);
}

// The unit index (tga/unit_index.h): its bound never exceeds the distance,
// and the indexed search finds the exhaustive search's units, so the model
// files are the same bytes: on a dance of units that recur (few units, the
// halves split), and on the varied reference dancers forced through the
// choreography analysis, where most bars are units of their own.
TEST_CASE("Unit index: a lower bound of the bar distance, and the same model as the exhaustive search",
          "[choreography]") {
  const Score units =
      make_score(dance_of_units({0, 1, 0, 2, 1, 2, 2, 0, 1, 1, 0, 2}), make_metric_grid(beats_every(0.5, 48), 4, 2));
  std::vector<const std::vector<Pose>*> poses;
  for (const ScoreBar& b : units.bars) poses.push_back(&b.poses);
  UnitIndex index(poses, INFINITY);
  CHECK(index.components() >= 2);
  for (size_t b = 0; b < units.bars.size(); ++b) index.add(b, static_cast<int>(b));
  for (size_t a = 0; a < units.bars.size(); ++a) {
    const auto& found = index.candidates(a);
    REQUIRE(found.size() == units.bars.size());  // an infinite radius rules nothing out
    for (const UnitIndex::Candidate& c : found)
      CHECK(c.bound_m <= bar_distance(units.bars[a], units.bars[static_cast<size_t>(c.unit)]) + 1e-12);
  }
  auto same_model = [](const std::vector<Score>& scores) {
    const ChoreographyModel indexed = analyse_choreography(scores, "x", 0, UnitSearch::indexed);
    const ChoreographyModel exhaustive = analyse_choreography(scores, "x", 0, UnitSearch::exhaustive);
    CHECK(format_choreography_model(indexed) == format_choreography_model(exhaustive));
    return indexed;
  };
  CHECK(same_model({units}).units.size() == 3);
  for (DanceStyle style : {DanceStyle::samba, DanceStyle::charleston}) {
    const auto [d, rec] = test_util::reference_tga20(style, 120);
    const Score s = make_score(rec, make_metric_grid(d.beats, d.beats_per_bar, 2));
    const ChoreographyModel m = same_model({s});
    INFO(dance_style_name(style) << ": " << m.units.size() << " units over " << s.bars.size() << " bars");
    CHECK(m.units.size() > s.bars.size() / 2);  // many units: the search is exercised
    // A small active vocabulary: units are closed, the index drops them as the exhaustive search does.
    CHECK(format_choreography_model(analyse_choreography({s}, "x", 0, UnitSearch::indexed, 8)) ==
          format_choreography_model(analyse_choreography({s}, "x", 0, UnitSearch::exhaustive, 8)));
    CHECK(analyse_choreography({s}, "x", 0, UnitSearch::indexed, 8).units.size() >= m.units.size());
    // Several recordings (the units' dance has the Charleston's meter) and
    // a wider join distance, so bars also join units.
    const std::vector<Score> several = {s, style == DanceStyle::charleston ? units : s};
    const ChoreographyModel wide = analyse_choreography(several, "y", 1.5 * m.join_distance_m);
    CHECK(wide.units.size() < static_cast<size_t>(wide.placed_units()));
    CHECK(format_choreography_model(wide) == format_choreography_model(analyse_choreography(
                                                 several, "y", 1.5 * m.join_distance_m, UnitSearch::exhaustive)));
  }
}

TEST_CASE("Which model fits: reference dancers cyclic, a dance of units a choreography", "[choreography]") {
  for (DanceStyle style : {DanceStyle::samba, DanceStyle::charleston, DanceStyle::waltz}) {
    const auto [d, rec] = test_util::reference_tga20(style, 30);
    const MetricGrid grid = make_metric_grid(d.beats, d.beats_per_bar, 2);
    const Score s = make_score(rec, grid);
    const ModelEvidence e = decide_model(s, analyse_tga(rec, grid, "ref"), analyse_choreography({s}, "ref"));
    INFO(dance_style_name(style) << ": " << e.line());
    CHECK(e.kind == DanceModelKind::cycle);
  }
  const Recording rec = dance_of_units({0, 1, 0, 2, 1, 2, 2, 0, 1, 1, 0, 2});
  const MetricGrid grid = make_metric_grid(beats_every(0.5, 48), 4, 2);
  const Score s = make_score(rec, grid);
  const ModelEvidence e = decide_model(s, analyse_tga(rec, grid, "units"), analyse_choreography({s}, "units"));
  INFO(e.line());
  CHECK(e.kind == DanceModelKind::choreography);
  CHECK(e.units == 3);
  CHECK_THAT(e.line(), Catch::StartsWith("a choreography: 12 bars, 3 units"));
}

TEST_CASE("fit_dance_model: the fitting model kept, or the one asked for, several recordings one vocabulary",
          "[choreography]") {
  const Recording units = dance_of_units({0, 1, 0, 2, 1, 2, 2, 0, 1, 1, 0, 2});
  const BeatList beats = beats_every(0.5, 48);
  const DanceFit fit = fit_dance_model(units, beats, {.beats_per_bar = 4, .resolution = 2, .style = "units"});
  CHECK(fit.kind == DanceModelKind::choreography);
  CHECK_FALSE(fit.forced());
  REQUIRE(fit.evidence.size() == 1);
  CHECK(fit.evidence[0].units == 3);
  CHECK(fit.choreography.units.size() == 3);
  CHECK(fit.cycle.classes() == 8);  // B 4 x r 2, analysed beside it
  CHECK(fit.frames == units.frames());
  const DanceFit cycle = fit_dance_model(
      units, beats, {.beats_per_bar = 4, .resolution = 2, .style = "units", .choice = ModelChoice::cycle});
  CHECK(cycle.kind == DanceModelKind::cycle);
  CHECK(cycle.fitting == DanceModelKind::choreography);
  CHECK(cycle.forced());

  ReferenceDanceSpec spec;
  spec.seconds = 30;
  const ReferenceDance d = make_reference_dance(spec);
  const Recording samba =
      apply_skeleton_map(bvh_to_recording(d.clip, 0.01, UpAxis::y, 100), builtin_skeleton_map("tga20"), "ref");
  const DanceFit cyclic =
      fit_dance_model(samba, d.beats, {.beats_per_bar = d.beats_per_bar, .resolution = 2, .style = "samba"});
  CHECK(cyclic.kind == DanceModelKind::cycle);
  CHECK(fit_dance_model(
            samba, d.beats,
            {.beats_per_bar = d.beats_per_bar, .resolution = 2, .style = "samba", .choice = ModelChoice::choreography})
            .forced());

  // Two dances of the same units: one vocabulary of both, a verdict each,
  // the cycle from the first alone (12 bars, not 12 + 6).
  const Recording other = dance_of_units({2, 1, 0, 0, 2, 1}, 5);
  const DanceFit both = fit_dance_model({&units, &other}, {beats, beats_every(0.5, 24)},
                                        {.beats_per_bar = 4, .resolution = 2, .style = "units"});
  CHECK(both.evidence.size() == 2);
  CHECK(both.choreography.dances.size() == 2);
  CHECK(both.choreography.units.size() == 3);
  CHECK(both.cycle.cycles == fit.cycle.cycles);
  CHECK(both.frames == units.frames() + other.frames());
  CHECK_THROWS(fit_dance_model({&units, &other}, {beats}, {}));
}

// ---- The shared real dances (skipped without ../shared).
namespace {

struct RealDance {
  ImportedMotion motion;
  BeatList beats;
  int bar = 4;
};

// Beats from the motion (issue 16); the bar's phase from ChoreoNet's first
// annotated unit, which starts a bar (the motion's accent picks beat 3 of
// the bar in two of the four dances, half a bar off every unit).
RealDance real_dance(const std::string& path, int bar) {
  RealDance d{import_motion(path, ImportOptions{}), {}, bar};
  d.beats = estimate_beats_from_motion(d.motion.tga20, bar).beats;
  const std::string dance = std::filesystem::path(path).filename().string();
  const double start =
      test_util::choreonet_counts(std::filesystem::path(path).parent_path().string() + "/choreonet_annotations", dance)
          .start_s;
  size_t nearest = 0;
  for (size_t i = 0; i < d.beats.times.size(); ++i)
    if (std::abs(d.beats.times[i] - start) < std::abs(d.beats.times[nearest] - start)) nearest = i;
  d.beats.downbeat = static_cast<int>(nearest % static_cast<size_t>(bar));
  return d;
}

// The capture's beats from the downbeat scaled by 1/speed about it.
BeatList scaled_beats(const BeatList& b, double speed) {
  BeatList out;
  const double t0 = b.times[static_cast<size_t>(b.downbeat)];
  for (size_t i = static_cast<size_t>(b.downbeat); i < b.times.size(); ++i)
    out.times.push_back(t0 + (b.times[i] - t0) / speed);
  return out;
}

// The synthesis on re-timed beats, read back at the capture's metrical
// positions, against the capture.
double retimed_r(const ChoreographyModel& m, const RealDance& d, double speed) {
  const BeatList target = scaled_beats(d.beats, speed);
  const MetricGrid grid = make_metric_grid(target, d.bar, m.resolution);
  const Recording syn = interpolate_key_poses(synthesize_choreography(m, grid, {}), cycle_view(m));
  std::vector<double> from(d.beats.times.begin() + d.beats.downbeat, d.beats.times.end());
  const double t0 = from.front(), end = from[static_cast<size_t>(grid.cycles * d.bar)];
  Recording back = syn;
  back.positions.clear();
  back.source.start_time_s = t0;
  std::vector<Vec3> pose;
  for (double t = t0; t <= end - 0.01; t += 0.01) {
    positions_at(syn, same_metrical_position(t, from, target.times, d.bar), pose);
    back.positions.insert(back.positions.end(), pose.begin(), pose.end());
  }
  return r_against(back, d.motion.tga20);
}

// The model's units against ChoreoNet's annotation of the dance.
ChoreoNetReport choreonet_fit(const std::string& root, const std::string& dance, const Score& s,
                              const ChoreographyModel& m) {
  const auto annotation = find_choreonet_annotation(root + "/" + dance);
  REQUIRE(annotation);
  return choreonet_report(*annotation, s, m);
}

}  // namespace

// ChoreoNet's annotations as the reference (tga/choreonet_reference.h): a dance of
// known units, 2 s bars of 4 beats, against annotations made by hand.
TEST_CASE("ChoreoNet report: boundary F within a beat and repeats in one unit, against hand-made annotations",
          "[choreography]") {
  const std::vector<int> order = {0, 1, 0, 2, 1, 2, 2, 0, 1, 1, 0, 2};
  const Score s = make_score(dance_of_units(order), make_metric_grid(beats_every(0.5, 48), 4, 2));
  const ChoreographyModel m = analyse_choreography({s}, "units");
  REQUIRE(unit_sequence(m) == order);
  ChoreoNetAnnotation bars;  // a unit per bar, named by the movement danced
  bars.start_s = 0, bars.end_s = 24;
  for (int u : order) bars.movements.push_back("u" + std::to_string(u)), bars.beats.push_back(4);
  const ChoreoNetReport exact = choreonet_report(bars, s, m);
  CHECK(exact.boundary_f == 1.0);
  CHECK(exact.repeat_pairs == 9);  // each movement four times: three later occurrences each
  CHECK(exact.repeats_same_unit == 9);
  CHECK(exact.placed_units == 12);
  // Runs of one unit: 11 boundaries (bars 6 and 9 continue a run), 11 of the 13 annotated.
  CHECK(exact.run_boundary_f == Approx(2.0 * 11 / (11 + 13)));
  ChoreoNetAnnotation pairs = bars;  // two bars per annotated unit, all different
  pairs.movements.clear(), pairs.beats.clear();
  for (int k = 0; k < 6; ++k) pairs.movements.push_back("p" + std::to_string(k)), pairs.beats.push_back(8);
  const ChoreoNetReport coarse = choreonet_report(pairs, s, m);
  CHECK(coarse.boundary_f == Approx(2.0 * 7 / (13 + 7)));  // 7 annotated boundaries, all found among 13
  CHECK(coarse.repeat_pairs == 0);
  ChoreoNetAnnotation off = bars;  // two beats late: no boundary within one beat
  off.start_s += 1, off.end_s += 1;
  const ChoreoNetReport late = choreonet_report(off, s, m);
  CHECK(late.boundary_f == 0.0);
  CHECK(late.repeat_pairs == 0);
  ChoreoNetAnnotation one_unit = bars;  // u0 named u1: its repeats now cross units
  for (std::string& name : one_unit.movements)
    if (name == "u0") name = "u1";
  const ChoreoNetReport mixed = choreonet_report(one_unit, s, m);
  CHECK(mixed.repeat_pairs == 7 + 3);       // "u1" eight times (its first in unit 0), u2 four
  CHECK(mixed.repeats_same_unit == 3 + 3);  // the three renamed u0 repeats and u2's three
}

TEST_CASE("ChoreoNet annotations found beside a music-to-dance folder, none elsewhere, bad files refused",
          "[choreography]") {
  const auto root = test_util::temp_dir("choreonet");
  std::filesystem::create_directories(root / "DANCE_X_1");
  std::filesystem::create_directories(root / "choreonet_annotations");
  write_file_atomic((root / "DANCE_X_1" / "skeletons.json").string(), "{}");
  write_file_atomic((root / "choreonet_annotations" / "X.json").string(),
                    R"([{"name": "DANCE_X_0", "start_pos": 0, "end_pos": 25, "movements": ["a"], "durations": [2]},
                 {"name": "DANCE_X_1", "start_pos": 50, "end_pos": 650, "movements": ["a", "b", "a"], "durations": [4, 8, 4]}])");
  for (const auto& path : {root / "DANCE_X_1", root / "DANCE_X_1" / "skeletons.json"}) {
    const auto a = find_choreonet_annotation(path.string());
    REQUIRE(a);
    CHECK(a->dance == "DANCE_X_1");
    CHECK(a->start_s == 2.0);
    CHECK(a->end_s == 26.0);
    CHECK(a->beat_s() == 1.5);
    CHECK(a->boundaries_s() == std::vector<double>{2, 8, 20, 26});
  }
  std::filesystem::create_directories(root / "DANCE_Y_1");
  CHECK_FALSE(find_choreonet_annotation((root / "DANCE_Y_1").string()));
  CHECK_FALSE(find_choreonet_annotation((root / "choreonet_annotations" / "X.json").string()));
  write_file_atomic((root / "choreonet_annotations" / "X.json").string(),
                    R"([{"name": "DANCE_X_1", "start_pos": 50, "movements": ["a"], "durations": [4]}])");
  CHECK_THROWS_AS(find_choreonet_annotation((root / "DANCE_X_1").string()), InputError);
  std::filesystem::remove_all(root);
}

TEST_CASE("A ChoreoNet annotation is found from the recording's own folder, however the path is written",
          "[choreography]") {
  const auto root = test_util::temp_dir("choreonet_relative");
  for (const char* folder : {"DANCE_X_1", "choreonet_annotations"}) std::filesystem::create_directories(root / folder);
  const std::string entry =
      R"({"name": "DANCE_X_1", "start_pos": 50, "end_pos": 650, "movements": ["a"], "durations": [4]})";
  write_file_atomic((root / "choreonet_annotations" / "X.json").string(), "[" + entry + "]");
  write_file_atomic((root / "DANCE_X_1" / "skeletons.json").string(), "{}");
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(root / "DANCE_X_1");  // a file given without a folder: its dance is this one
  const auto bare = find_choreonet_annotation("skeletons.json");
  std::filesystem::current_path(root);
  const auto slash = find_choreonet_annotation("DANCE_X_1/");
  const auto dotted = find_choreonet_annotation("DANCE_X_1/./skeletons.json");
  std::filesystem::current_path(cwd);
  for (const auto& a : {bare, slash, dotted}) {
    REQUIRE(a);
    CHECK(a->dance == "DANCE_X_1");
    CHECK(a->start_s == 2.0);
  }
  std::filesystem::remove_all(root);
}

TEST_CASE("Real dances: choreography model r at half-beat, 1/10 of the numbers, re-timed, called choreographies",
          "[choreography][data]") {
  const std::string root = test_util::shared_data("mocap/music_to_dance");
  for (auto [dance, bar] :
       {std::pair{"DANCE_C_2", 4}, std::pair{"DANCE_R_2", 4}, std::pair{"DANCE_R_3", 4}, std::pair{"DANCE_W_3", 3}}) {
    const std::string path = root + "/" + dance;
    if (!std::filesystem::exists(path + "/skeletons.json") ||
        !std::filesystem::exists(root + "/choreonet_annotations")) {
      WARN("skipped: " << path << " or its annotations are absent (the shared mocap data is not on this machine)");
      continue;
    }
    const RealDance d = real_dance(path, bar);
    const MetricGrid grid = make_metric_grid(d.beats, bar, 2);
    const Score s = make_score(d.motion.tga20, grid);
    const ChoreographyModel m = analyse_choreography({s}, dance);
    const double captured = 3.0 * kTga20JointCount * d.motion.tga20.frames();
    auto fixed_r = [&](const ChoreographyModel& model) {
      return r_against(interpolate_key_poses(synthesize_choreography(model, grid, {}), cycle_view(model)),
                       d.motion.tga20);
    };
    const double r = fixed_r(m);
    const double numbers = m.numbers_stored() / captured;
    // Beside it, the bars-only model (the halves cleared).
    Score bars_only = s;
    for (ScoreBar& b : bars_only.bars) b.halves.clear();
    const ChoreographyModel whole = analyse_choreography({bars_only}, dance);
    const ChoreoNetReport fw = choreonet_fit(root, dance, bars_only, whole);
    WARN(dance << ": " << m.placed_units() - m.bars() << " of " << m.bars() << " bars as two half-bar units, "
               << m.units.size() << " units (bars only: " << whole.units.size() << " units, r " << fixed_r(whole)
               << ", numbers " << whole.numbers_stored() / captured << ", " << fw.line() << ")");
    const double faster = retimed_r(m, d, 1.15), slower = retimed_r(m, d, 1 / 1.15);
    const ModelEvidence e = decide_model(s, analyse_tga(d.motion.tga20, grid, dance), m);
    const ChoreoNetReport f = choreonet_fit(root, dance, s, m);
    WARN(dance << ": r " << r << ", numbers " << numbers << " of the 100 Hz recording's, re-timed r " << faster
               << " (15 % faster) " << slower << " (slower); " << e.line() << "; " << f.line());
    CHECK(r >= 0.95);
    CHECK(numbers <= 0.1);
    CHECK(faster >= 0.9);
    CHECK(slower >= 0.9);
    CHECK(e.kind == DanceModelKind::choreography);
    CHECK(f.boundary_f >= 0.5);  // units start ChoreoNet's units: most boundaries within a beat
  }
}

TEST_CASE("Real dances: a vocabulary from one dance explains bars of another of its style", "[choreography][data]") {
  const std::string root = test_util::shared_data("mocap/music_to_dance");
  if (!std::filesystem::exists(root + "/DANCE_R_2/skeletons.json") ||
      !std::filesystem::exists(root + "/DANCE_C_2/skeletons.json")) {
    WARN("skipped: " << root << " is absent (the shared mocap data is not on this machine)");
    return;
  }
  // The two rumbas.
  const RealDance r2 = real_dance(root + "/DANCE_R_2", 4), r3 = real_dance(root + "/DANCE_R_3", 4);
  const Score s2 = make_score(r2.motion.tga20, make_metric_grid(r2.beats, 4, 2));
  const Score s3 = make_score(r3.motion.tga20, make_metric_grid(r3.beats, 4, 2));
  const VocabularyFit rumba = explain_bars(analyse_choreography({s2}, "rumba"), s3);
  // The one cha-cha's first half as the vocabulary of its second half.
  const RealDance c2 = real_dance(root + "/DANCE_C_2", 4);
  const Score s = make_score(c2.motion.tga20, make_metric_grid(c2.beats, 4, 2));
  Score first = s, second = s;
  first.bars.resize(s.bars.size() / 2);
  second.bars.erase(second.bars.begin(), second.bars.begin() + static_cast<long>(s.bars.size() / 2));
  const VocabularyFit chacha = explain_bars(analyse_choreography({first}, "cha-cha"), second);
  WARN("R_2's units explain " << rumba.matched << " of " << rumba.unit.size() << " R_3 bars (r " << rumba.matched_r
                              << "); C_2's first half explains " << chacha.matched << " of " << chacha.unit.size()
                              << " bars of its second (r " << chacha.matched_r << ")");
  CHECK(rumba.matched > 0);
  CHECK(rumba.matched_r >= 0.9);
  CHECK(chacha.matched > 0);
  CHECK(chacha.matched_r >= 0.9);
  // One vocabulary from both rumbas: R_3's bars that matched R_2's units reuse them.
  const ChoreographyModel both = analyse_choreography({s2, s3}, "rumba");
  CHECK(both.dances.size() == 2);
  CHECK(both.units.size() <
        analyse_choreography({s2}, "r").units.size() + analyse_choreography({s3}, "r").units.size());
}

TEST_CASE("The experiment reports both models' rows: the choreography beats the cycle on a dance of units",
          "[choreography][experiment]") {
  const Recording rec = dance_of_units({0, 1, 0, 2, 1, 2, 2, 0, 1, 1, 0, 2});
  ExperimentSpec spec;
  spec.runs = 2;
  spec.style = "units";
  const ExperimentResult e = run_experiment(rec, beats_every(0.5, 48), 4, spec);
  INFO(experiment_markdown(e));
  const ExperimentRow& choreo = test_util::named(e.rows, "Choreography-Fixed-2");
  CHECK(choreo.choreography);
  CHECK(choreo.r.mean > 0.98);
  CHECK(choreo.r.mean > test_util::named(e.rows, "Fixed-2").r.mean + 0.1);
  CHECK(
      choreo.dim ==
      analyse_choreography({make_score(rec, make_metric_grid(beats_every(0.5, 48), 4, 2))}, "units").numbers_stored());
  CHECK(test_util::named(e.rows, "Original").numbers_per_second == 6000);
  CHECK(test_util::named(e.rows, "Choreography-Variability-2").r.std > 0);
}
