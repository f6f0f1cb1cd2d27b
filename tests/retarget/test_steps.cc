#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>

#include "retarget/mini_robot.h"
#include "retarget/retarget.h"
#include "retarget/steps.h"
#include "sim/foot_slip.h"

using namespace retarget;

namespace {

// Hand-built dancer's feet at 20 Hz over 3 s, both standing (ankle 5 cm up,
// toe 10 cm ahead on the floor) at y = +-0.15 unless a move says otherwise.
// A move lifts a foot by `lift` over the samples strictly between off_s and
// on_s (first straight up, then across, then straight down) and puts it
// down at `to` from on_s on.
struct Move {
  int side;
  double off_s, on_s;
  Eigen::Vector2d to;
  double lift = 0.1;
};

struct Dancer {
  std::vector<double> t;
  std::array<std::vector<FootSample>, 2> feet;
  explicit Dancer(const std::vector<Move>& moves) {
    for (int i = 0; i <= 60; ++i) t.push_back(i * 0.05);
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector2d at(0, side == 0 ? 0.15 : -0.15);
      for (size_t i = 0; i < t.size(); ++i) {
        Eigen::Vector2d xy = at;
        double z = 0;
        for (const Move& m : moves) {
          if (m.side != side) continue;
          const int first = static_cast<int>(std::lround(m.off_s / 0.05)) + 1,
                    last = static_cast<int>(std::lround(m.on_s / 0.05)) - 1, k = static_cast<int>(i);
          if (k >= first && k <= last) {
            const double u = last > first ? static_cast<double>(k - first) / (last - first) : 1;
            xy = at + u * (m.to - at), z = m.lift;
          }
          if (k == last + 1) at = m.to, xy = at;
        }
        FootSample s;
        s.ankle = Eigen::Vector3d(xy.x(), xy.y(), 0.05 + z);
        s.toe = Eigen::Vector3d(xy.x() + 0.1, xy.y(), z);
        feet[static_cast<size_t>(side)].push_back(s);
      }
    }
  }
};

// A foot's toe 0.1 ahead of its ankle and 0.05 below it, turned yaw_rad
// about the vertical (the Dancer's feet at yaw 0).
Eigen::Vector3d toe_turned(const FootSample& f, double yaw_rad) {
  return f.ankle + Eigen::Vector3d(0.1 * std::cos(yaw_rad), 0.1 * std::sin(yaw_rad), -0.05);
}

StepOptions options() {
  StepOptions o;
  o.low_on_m = 0.02, o.low_off_m = 0.04, o.still_radius_m = 0.05;
  o.max_swing_s = 10;  // no swing cut but where a test asks for it
  o.min_stance_s = 0.25, o.min_swing_s = 0.2, o.min_lateral_m = 0.1, o.max_stride_m = 0.6;
  o.stand[0].at = Eigen::Vector2d(0, 0.1), o.stand[1].at = Eigen::Vector2d(0, -0.1);
  return o;
}

void check_stance(const Stance& s, double start, double end, double x, double y) {
  CHECK(s.start_s == Approx(start));
  CHECK(s.end_s == Approx(end));
  CHECK(s.footprint.at.x() == Approx(x).margin(1e-12));
  CHECK(s.footprint.at.y() == Approx(y).margin(1e-12));
  CHECK(s.footprint.yaw_rad == Approx(0).margin(1e-12));
}

ContactSchedule schedule_of(const std::vector<Move>& moves) {
  const Dancer d(moves);
  return contact_schedule(d.t, d.feet, options());
}

}  // namespace

TEST_CASE("Standing still is one stance per foot where the robot stands", "[retarget][steps]") {
  const ContactSchedule c = schedule_of({});
  CHECK(c.steps() == 0);
  REQUIRE(c.feet[0].size() == 1);
  REQUIRE(c.feet[1].size() == 1);
  check_stance(c.feet[0][0], 0, 3, 0, 0.1);
  check_stance(c.feet[1][0], 0, 3, 0, -0.1);
}

TEST_CASE("A side step: the left foot's stance moves as the dancer's, from the stand", "[retarget][steps]") {
  // Both feet down at the start: each moves from its stand footprint as the
  // dancer's moves from its first (0.3 to the left, from 0.15 to 0.45).
  const ContactSchedule c = schedule_of({{0, 1.0, 1.5, Eigen::Vector2d(0, 0.45)}});
  CHECK(c.steps() == 1);
  REQUIRE(c.feet[0].size() == 2);
  check_stance(c.feet[0][0], 0, 1.0, 0, 0.1);
  check_stance(c.feet[0][1], 1.5, 3, 0, 0.4);
  REQUIRE(c.feet[1].size() == 1);
  check_stance(c.feet[1][0], 0, 3, 0, -0.1);
}

TEST_CASE("A step forward and back is two steps, the middle stance forward", "[retarget][steps]") {
  const ContactSchedule c =
      schedule_of({{0, 1.0, 1.5, Eigen::Vector2d(0.3, 0.15)}, {0, 2.0, 2.5, Eigen::Vector2d(0, 0.15)}});
  CHECK(c.steps() == 2);
  REQUIRE(c.feet[0].size() == 3);
  check_stance(c.feet[0][0], 0, 1.0, 0, 0.1);
  check_stance(c.feet[0][1], 1.5, 2.0, 0.3, 0.1);
  check_stance(c.feet[0][2], 2.5, 3, 0, 0.1);
}

TEST_CASE("A footprint turns as the foot does on the floor, not as a pointed toe points", "[retarget][steps]") {
  // A stamp in place, the left foot landing turned 0.3 rad left; every
  // third sample of that stance it is rolled onto its toe, the toe below
  // the ankle and 5 mm behind it (a foot pointed or rolled reads its toe's
  // direction half a turn off). Flattened, the rolled samples are 1/20 of
  // a flat one: the footprint turns 0.3 rad, to within 0.03 (the mean of
  // the toe's directions read 1.25).
  Dancer d({{0, 1.0, 1.5, Eigen::Vector2d(0, 0.15)}});
  for (size_t i = 0; i < d.t.size(); ++i) {
    if (d.t[i] < 1.5) continue;
    FootSample& f = d.feet[0][i];
    f.toe = i % 3 ? toe_turned(f, 0.3) : Eigen::Vector3d(f.ankle + Eigen::Vector3d(-0.005, 0, -0.05));
  }
  const ContactSchedule c = contact_schedule(d.t, d.feet, options());
  REQUIRE(c.feet[0].size() == 2);
  CHECK(c.feet[0][0].footprint.yaw_rad == Approx(0).margin(1e-12));
  CHECK(c.feet[0][1].footprint.yaw_rad == Approx(0.3).margin(0.03));
}

TEST_CASE("The feet turn from their first stance, not from the first sample", "[retarget][steps]") {
  // The left foot's first sample is pointed sideways (its toe below the
  // ankle, 5 mm to the left): turning from that sample put every later
  // footprint of the foot a quarter turn off. From the first stance's
  // mean the stamp in place lands straight.
  Dancer d({{0, 1.0, 1.5, Eigen::Vector2d(0, 0.15)}});
  d.feet[0][0].toe = d.feet[0][0].ankle + Eigen::Vector3d(0, 0.005, -0.05);
  const ContactSchedule c = contact_schedule(d.t, d.feet, options());
  REQUIRE(c.feet[0].size() == 2);
  CHECK(c.feet[0][1].footprint.yaw_rad == Approx(0).margin(0.01));
}

TEST_CASE("A foot landing turned half a turn from the other is still put beside it", "[retarget][steps]") {
  // The right foot crosses over to the left foot's left (a cross step),
  // landing turned 3 rad (the dancer's foot flicked behind, its toe behind
  // its ankle). Its yaw is clamped to 0.5 rad from the left foot's, and it
  // lands on the left foot's right: halfway to the unclamped yaw the
  // heading was sideways, "beside" in it was along x, and the foot stayed
  // across (at y 0.24, the left foot at 0.1).
  Dancer d({{1, 1.0, 1.5, Eigen::Vector2d(0, 0.2)}});
  for (size_t i = 0; i < d.t.size(); ++i)
    if (d.t[i] >= 1.5) d.feet[1][i].toe = toe_turned(d.feet[1][i], 3.0);
  const StepOptions o = options();
  const ContactSchedule c = contact_schedule(d.t, d.feet, o);
  REQUIRE(c.feet[1].size() == 2);
  const Stance& right = c.feet[1][1];
  CHECK(right.footprint.yaw_rad == Approx(0.5).margin(1e-12));
  // In the feet's mean heading (0.25) the right foot is beside the left by
  // at least the minimum, and within the cross step's offset along it.
  const Eigen::Vector2d d_lr = c.feet[0][0].footprint.at - right.footprint.at;
  const Eigen::Vector2d left_dir(-std::sin(0.25), std::cos(0.25)), ahead(std::cos(0.25), std::sin(0.25));
  CHECK(d_lr.dot(left_dir) >= o.min_lateral_m - 1e-12);
  CHECK(std::abs(d_lr.dot(ahead)) < 0.06);
}

TEST_CASE("ginga_mini's feet turn from each other by at most half the room its hips leave the pelvis",
          "[retarget][steps]") {
  // The left foot stamps in place and lands turned 0.5 rad: on ginga_mini
  // (+-45 deg hips, the turn's margin 0.35 of that range at each end) the
  // pelvis has 0.3 x pi / 2 between two feet turned alike, and the
  // footprint turns half that from the right foot: wider would pin the
  // pelvis between them (keep_turn_within_legs).
  const test_util::MiniRobot r;
  Dancer d({{0, 1.0, 1.5, Eigen::Vector2d(0, 0.15)}});
  for (size_t i = 0; i < d.t.size(); ++i)
    if (d.t[i] >= 1.5) d.feet[0][i].toe = toe_turned(d.feet[0][i], 0.5);
  StepOptions o = step_options(r.model(), 0.5);
  o.low_on_m = 0.02, o.low_off_m = 0.04, o.still_radius_m = 0.05;  // the hand-built dancer's scale
  const ContactSchedule c = contact_schedule(d.t, d.feet, o);
  REQUIRE(c.feet[0].size() == 2);
  CHECK(c.feet[0][1].footprint.yaw_rad == Approx(0.5 * 0.3 * M_PI / 2).margin(1e-9));
}

TEST_CASE("A stamp in place is a step onto the same footprint", "[retarget][steps]") {
  const ContactSchedule c = schedule_of({{1, 1.0, 1.5, Eigen::Vector2d(0, -0.15)}});
  CHECK(c.steps() == 1);
  REQUIRE(c.feet[1].size() == 2);
  check_stance(c.feet[1][0], 0, 1.0, 0, -0.1);
  check_stance(c.feet[1][1], 1.5, 3, 0, -0.1);
}

TEST_CASE("A touch shorter than the minimum stance is danced in the air", "[retarget][steps]") {
  // Lifted 1.0-1.5, down 1.5-1.6 (0.1 s), lifted again 1.6-2.0.
  const ContactSchedule c =
      schedule_of({{0, 1.0, 1.5, Eigen::Vector2d(0.1, 0.15)}, {0, 1.6, 2.0, Eigen::Vector2d(0.2, 0.15)}});
  CHECK(c.steps() == 1);
  REQUIRE(c.feet[0].size() == 2);
  check_stance(c.feet[0][0], 0, 1.0, 0, 0.1);
  check_stance(c.feet[0][1], 2.0, 3, 0.2, 0.1);
}

TEST_CASE("A jump is danced with the lower foot kept down until the other lands", "[retarget][steps]") {
  Move left{0, 1.0, 1.5, Eigen::Vector2d(0.2, 0.15)}, right{1, 1.0, 1.5, Eigen::Vector2d(0.2, -0.15)};
  right.lift = 0.2;  // the right foot higher: the left (the floor in the air) is kept down
  const ContactSchedule c = schedule_of({left, right});
  CHECK(c.steps() == 2);
  REQUIRE(c.feet[0].size() == 2);
  REQUIRE(c.feet[1].size() == 2);
  check_stance(c.feet[1][0], 0, 1.0, 0, -0.1);
  check_stance(c.feet[1][1], 1.5, 3, 0.2, -0.1);
  // Waits for the right to land at 1.5, then the minimum swing (0.2 s).
  check_stance(c.feet[0][0], 0, 1.5, 0, 0.1);
  check_stance(c.feet[0][1], 1.7, 3, 0.2, 0.1);
}

TEST_CASE("A foot crossing the other is kept the minimum distance beside it", "[retarget][steps]") {
  // The left foot to y = -0.25 (0.1 right of the right foot): onto the robot
  // y = 0.1 - 0.4 = -0.3, moved back to 0.1 left of the right foot's -0.1.
  const ContactSchedule c = schedule_of({{0, 1.0, 1.5, Eigen::Vector2d(0, -0.25)}});
  REQUIRE(c.feet[0].size() == 2);
  check_stance(c.feet[0][1], 1.5, 3, 0, 0.0);
}

TEST_CASE("A step beyond the robot's reach is shortened to it", "[retarget][steps]") {
  // Forward 0.8: (0.8, 0.1) is 0.82 from the right foot at (0, -0.1); the
  // stride shortened along the heading, 0.2 beside kept: sqrt(0.6^2 - 0.2^2) ahead.
  const ContactSchedule c = schedule_of({{0, 1.0, 1.5, Eigen::Vector2d(0.8, 0.15)}});
  REQUIRE(c.feet[0].size() == 2);
  check_stance(c.feet[0][1], 1.5, 3, std::sqrt(0.36 - 0.04), 0.1);
}

TEST_CASE("The reach clamp keeps the feet the minimum distance apart", "[retarget][steps]") {
  // Forward 1.0 and onto the robot y = 0: 0.1 beside the right foot (the
  // minimum). Scaling the whole offset to 0.6 would put it 0.06 beside.
  const ContactSchedule c = schedule_of({{0, 1.0, 1.5, Eigen::Vector2d(1.0, 0.05)}});
  REQUIRE(c.feet[0].size() == 2);
  check_stance(c.feet[0][1], 1.5, 3, std::sqrt(0.36 - 0.01), 0.0);
  CHECK((c.feet[0][1].footprint.at - c.feet[1][0].footprint.at).norm() == Approx(0.6));
}

namespace {

// The hand-built dancer's feet, checked against what the schedule promises:
// every swing at least the minimum, schedule_problem finding nothing.
ContactSchedule checked_schedule(const std::vector<Move>& moves, const StepOptions& o) {
  const Dancer d(moves);
  const ContactSchedule c = contact_schedule(d.t, d.feet, o);
  CHECK(schedule_problem(c, 0, 3).empty());
  for (const auto& foot : c.feet)
    for (size_t k = 0; k + 1 < foot.size(); ++k) CHECK(foot[k + 1].start_s - foot[k].end_s >= o.min_swing_s - 1e-9);
  return c;
}

}  // namespace

TEST_CASE("A foot that must wait past the dance's end for its swing stays down", "[retarget][steps]") {
  // The left (lower) foot swings 1.0-1.5 while the right is up 0.9-2.65: it
  // waits for the right to land; with a 0.5 s swing it would land at 3.15,
  // after the dance: it stays down to the end.
  StepOptions o = options();
  o.min_swing_s = 0.5;
  Move right{1, 0.9, 2.65, Eigen::Vector2d(0.3, -0.15)};
  right.lift = 0.2;
  const ContactSchedule c = checked_schedule({{0, 1.0, 1.5, Eigen::Vector2d(0.3, 0.15)}, right}, o);
  REQUIRE(c.feet[0].size() == 1);
  check_stance(c.feet[0][0], 0, 3, 0, 0.1);
  REQUIRE(c.feet[1].size() == 2);
}

TEST_CASE("A foot whose wait passes its next stance swings on to the one after", "[retarget][steps]") {
  // The left foot steps 1.0-1.5 and 2.0-2.5; the right (higher) is up
  // 0.9-2.2: the left waits until 2.2, and landing at 2.4 would leave its
  // middle stance (1.5-2.0) behind: it swings from the first to the last.
  Move right{1, 0.9, 2.2, Eigen::Vector2d(0.3, -0.15)};
  right.lift = 0.2;
  const ContactSchedule c = checked_schedule(
      {{0, 1.0, 1.5, Eigen::Vector2d(0.3, 0.15)}, {0, 2.0, 2.5, Eigen::Vector2d(0.6, 0.15)}, right}, options());
  REQUIRE(c.feet[0].size() == 2);
  check_stance(c.feet[0][0], 0, 2.2, 0, 0.1);
  check_stance(c.feet[0][1], 2.5, 3, 0.6, 0.1);
}

TEST_CASE("Overlapping swings the passes leave are resolved by keeping a foot down", "[retarget][steps]") {
  // The jump of the test above with no resolving passes: the left foot, the
  // later to lift (lower, it counts as down a sample longer), stays down.
  StepOptions o = options();
  o.overlap_passes = 0;
  Move left{0, 1.0, 1.5, Eigen::Vector2d(0.2, 0.15)}, right{1, 1.0, 1.5, Eigen::Vector2d(0.2, -0.15)};
  right.lift = 0.2;
  const ContactSchedule c = checked_schedule({left, right}, o);
  REQUIRE(c.feet[0].size() == 1);
  check_stance(c.feet[0][0], 0, 3, 0, 0.1);
  REQUIRE(c.feet[1].size() == 2);
}

TEST_CASE("schedule_problem finds what a schedule must not do", "[retarget][steps]") {
  ContactSchedule c;
  for (auto& foot : c.feet) foot.resize(2);
  c.feet[0][0].end_s = 1, c.feet[0][1].start_s = 1.5, c.feet[0][1].end_s = 3;
  c.feet[1][0].end_s = 2, c.feet[1][1].start_s = 2.5, c.feet[1][1].end_s = 3;
  CHECK(schedule_problem(c, 0, 3).empty());
  CHECK_FALSE(schedule_problem(c, 0, 4).empty());  // not to the end
  ContactSchedule both = c;
  both.feet[1][0].end_s = 1.2;  // right up 1.2-2.5 while the left is up 1-1.5
  CHECK(schedule_problem(both, 0, 3).find("both feet") != std::string::npos);
  ContactSchedule order = c;
  order.feet[0][1].start_s = 0.5;  // the second stance before the first ends
  CHECK(schedule_problem(order, 0, 3).find("order") != std::string::npos);
  ContactSchedule none = c;
  none.feet[1].clear();
  CHECK_FALSE(schedule_problem(none, 0, 3).empty());
}

TEST_CASE("A foot in the air at the start steps from the stand, its footprints where it was down",
          "[retarget][steps]") {
  // The left foot in the air (10 cm up) until 0.5 s coming from x = -0.5, down
  // at x = 0 0.5-1.5, up to x = 0.3 (down 2.0-2.5), then up and away to x = 0.8.
  // The right foot down at the start: its offset onto the stand, (0, 0.05),
  // moves the left's footprints too (the dancer's feet 0.3 apart when the
  // left lands, the robot's too), not the airborne left foot's x = -0.5.
  std::vector<double> t;
  std::array<std::vector<FootSample>, 2> feet;
  for (int i = 0; i <= 60; ++i) {
    const double s = i * 0.05;
    double x = 0, z = 0;
    if (s < 0.5) x = -0.5 + s, z = 0.1;
    if (s > 1.5 && s < 2.0) x = 0.3 * (s - 1.5) / 0.5, z = 0.1;
    if (s >= 2.0) x = 0.3;
    if (s > 2.5) x = 0.3 + (s - 2.5), z = 0.1;
    t.push_back(s);
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector2d at = side ? Eigen::Vector2d(0, -0.15) : Eigen::Vector2d(x, 0.15);
      const double lift = side ? 0 : z;
      FootSample f;
      f.ankle = Eigen::Vector3d(at.x(), at.y(), 0.05 + lift), f.toe = Eigen::Vector3d(at.x() + 0.1, at.y(), lift);
      feet[static_cast<size_t>(side)].push_back(f);
    }
  }
  const ContactSchedule c = contact_schedule(t, feet, options());
  REQUIRE(c.feet[0].size() == 3);
  check_stance(c.feet[0][0], 0, 0, 0, 0.1);      // the robot's stand
  check_stance(c.feet[0][1], 0.5, 1.5, 0, 0.2);  // down from 0.5, level with the right foot as the dancer's
  // Down from 2.0, not averaged over the flight after 2.5.
  check_stance(c.feet[0][2], 2.0, 3, 0.3, 0.2);
}

TEST_CASE("A walk keeps the dancer's travel between the feet: a foot first down late lands where it travelled",
          "[retarget][steps]") {
  // The right foot in the air at the start, landing 0.3 ahead at 0.5 s; the
  // left steps to 0.6 (1.0-1.5), the right to 0.9 (2.0-2.5). The left, down
  // at the start, moves from its stand by (0, -0.05); the right by the same,
  // so its first landing is a step 0.3 ahead of the left, not the stand.
  Move first{1, -0.05, 0.5, Eigen::Vector2d(0.3, -0.15)};
  const ContactSchedule c = checked_schedule(
      {first, {0, 1.0, 1.5, Eigen::Vector2d(0.6, 0.15)}, {1, 2.0, 2.5, Eigen::Vector2d(0.9, -0.15)}}, options());
  CHECK(c.steps() == 3);
  REQUIRE(c.feet[0].size() == 2);
  check_stance(c.feet[0][0], 0, 1.0, 0, 0.1);
  check_stance(c.feet[0][1], 1.5, 3, 0.6, 0.1);
  REQUIRE(c.feet[1].size() == 3);
  check_stance(c.feet[1][0], 0, 0, 0, -0.1);
  check_stance(c.feet[1][1], 0.5, 2.0, 0.3, -0.2);
  check_stance(c.feet[1][2], 2.5, 3, 0.9, -0.2);
}

namespace {

// The hand-built dancer's feet at 20 Hz over 3 s: the right foot standing
// as in Dancer, the left foot's samples from `left` (its time in seconds).
Dancer with_left(const std::function<FootSample(double)>& left) {
  Dancer d({});
  for (size_t i = 0; i < d.t.size(); ++i) d.feet[0][i] = left(d.t[i]);
  return d;
}

// The left foot standing where Dancer puts it, its ankle then toe moved by `by`.
FootSample left_foot(const Eigen::Vector3d& by = Eigen::Vector3d::Zero()) {
  FootSample f;
  f.ankle = Eigen::Vector3d(0, 0.15, 0.05) + by, f.toe = Eigen::Vector3d(0.1, 0.15, 0) + by;
  return f;
}

}  // namespace

TEST_CASE("A foot that rolls heel to toe while planted is one stance", "[retarget][steps]") {
  // 1.0-1.4 s the left foot rises onto its toe and down again (the heel 1.1
  // rad about the toe, a sample up and a sample down): the toe stays, the
  // ankle moves 0.1 forward in 0.05 s, the foot's middle 0.05 (1 m/s: a
  // test on the middle's speed takes the roll for a step).
  const Dancer d = with_left([](double s) {
    FootSample f = left_foot();
    const double up = s > 1.02 && s < 1.38 ? 1.1 : 0, r = std::hypot(0.1, 0.05), rest = std::atan2(0.05, 0.1);
    f.ankle.x() = f.toe.x() - r * std::cos(rest + up), f.ankle.z() = r * std::sin(rest + up);
    return f;
  });
  const ContactSchedule c = contact_schedule(d.t, d.feet, options());
  CHECK(c.steps() == 0);
  REQUIRE(c.feet[0].size() == 1);
  check_stance(c.feet[0][0], 0, 3, 0, 0.1);
}

TEST_CASE("A foot sliding on the floor is danced as short steps, not one stance", "[retarget][steps]") {
  // The left foot slides 0.3 forward at 0.15 m/s from 0.5 to 2.5 s, on the
  // floor (below the radius's 0.05 m per minimum stance: settled). Each
  // stance lasts while the foot stays within the radius: at most 0.05 of
  // slide each and a sample's 0.0075 to the next, so at least 0.3 / 0.0575
  // steps; the last where the slide ends.
  const Dancer d =
      with_left([](double s) { return left_foot(Eigen::Vector3d(0.15 * std::clamp(s - 0.5, 0.0, 2.0), 0, 0)); });
  const ContactSchedule c = contact_schedule(d.t, d.feet, options());
  CHECK(schedule_problem(c, 0, 3).empty());
  const auto& left = c.feet[0];
  CHECK(c.steps() >= 5);
  for (size_t k = 0; k + 1 < left.size(); ++k) {
    CHECK(left[k + 1].footprint.at.x() > left[k].footprint.at.x());
    CHECK(left[k + 1].footprint.at.x() - left[k].footprint.at.x() <= 2 * options().still_radius_m);
  }
  CHECK(left.back().footprint.at.x() == Approx(0.3).margin(0.5 * options().still_radius_m));
}

TEST_CASE("A long low hover is cut into stances where the foot is lowest", "[retarget][steps]") {
  // The left foot hovers 0.5-2.5 s, 45 mm up at 1.5 s and higher away from
  // it (above the 40 mm a stance ends at), drifting 0.1 m/s forward: a 2 s
  // swing, longer than the cap of 0.75 s. No cut leaves both sides within
  // the cap, so it is cut at the lowest key-pose leaving both a whole swing
  // (0.2 s), 1.5 s, the stance held back to 1.0 s (0.05 m, the radius). The
  // swing after it, 1.0 s, is cut at the key-pose nearest 1.5 s that leaves
  // both within the cap, 1.75 s, the stance held back to 1.7 s (a whole
  // swing after 1.5 s) and on to 2.2 s (0.05 m; 0.3 s before the landing).
  StepOptions o = options();
  o.max_swing_s = 0.75;
  const Dancer d = with_left([](double s) {
    const bool up = s > 0.52 && s < 2.48;
    return left_foot(
        Eigen::Vector3d(0.1 * std::clamp(s - 0.5, 0.0, 2.0), 0, up ? 0.045 + 0.02 * std::abs(s - 1.5) : 0));
  });
  const ContactSchedule c = contact_schedule(d.t, d.feet, o);
  CHECK(schedule_problem(c, 0, 3).empty());
  const auto& left = c.feet[0];
  REQUIRE(left.size() == 4);
  for (size_t k = 0; k + 1 < left.size(); ++k) CHECK(left[k + 1].start_s - left[k].end_s <= o.max_swing_s + 1e-9);
  check_stance(left[1], 1.0, 1.5, 0.075, 0.1);  // the mean of x = 0.05 to 0.1
  check_stance(left[2], 1.7, 2.2, 0.145, 0.1);  // of 0.12 to 0.17
  check_stance(left[3], 2.5, 3, 0.2, 0.1);
}

TEST_CASE("A foot lifted early and hovering to the end is cut into stances as a long swing is", "[retarget][steps]") {
  // Down to 0.5 s, then 45 mm up (above the 40 mm a stance ends at) to the
  // dance's end, drifting 0.1 m/s forward: its last stance would hold it
  // where it stood for 2.5 s while the dancer's foot travels 0.25 m.
  StepOptions o = options();
  o.max_swing_s = 0.75;
  const Dancer d = with_left(
      [](double s) { return left_foot(Eigen::Vector3d(0.1 * std::max(0.0, s - 0.5), 0, s > 0.52 ? 0.045 : 0)); });
  const ContactSchedule c = contact_schedule(d.t, d.feet, o);
  CHECK(schedule_problem(c, 0, 3).empty());
  const auto& left = c.feet[0];
  REQUIRE(left.size() >= 4);  // 2.5 s of hover in swings of at most 0.75 s
  for (size_t k = 0; k + 1 < left.size(); ++k) {
    CHECK(left[k + 1].start_s - left[k].end_s <= o.max_swing_s + 1e-9);
    CHECK(left[k + 1].start_s - left[k].end_s >= o.min_swing_s - 1e-9);
  }
  CHECK(left.back().footprint.at.x() > 0.15);  // it travels with the dancer's
}

TEST_CASE("A swing too short for a stance with a whole swing on each side is not cut", "[retarget][steps]") {
  // A 0.9 s swing over a cap of 0.75 s where a swing lasts at least 0.4 s
  // and a stance 0.25 s: no cut leaves a stance between two whole swings
  // (1.05 s), so it stays one swing rather than a touch of no length.
  StepOptions o = options();
  o.max_swing_s = 0.75, o.min_swing_s = 0.4;
  const Dancer d = with_left([](double s) {
    const bool up = s > 1.02 && s < 1.88;
    return left_foot(Eigen::Vector3d(0.2 * std::clamp(s - 1.0, 0.0, 0.9) / 0.9, 0, up ? 0.045 : 0));
  });
  const ContactSchedule c = contact_schedule(d.t, d.feet, o);
  CHECK(schedule_problem(c, 0, 3).empty());
  const auto& left = c.feet[0];
  REQUIRE(left.size() == 2);
  CHECK(left[1].start_s - left[0].end_s >= o.min_swing_s - 1e-9);
}

TEST_CASE("A swing lifts the foot from footprint to footprint with zero velocity at both ends", "[retarget][steps]") {
  std::vector<Stance> s(2);
  s[0].end_s = 1, s[1].start_s = 2, s[1].end_s = 3;
  s[1].footprint.at = Eigen::Vector2d(0.2, 0.1), s[1].footprint.yaw_rad = 0.4;
  const FootPose mid = foot_pose(s, 1.5, 0.03);
  CHECK_FALSE(mid.stance);
  CHECK(mid.lift_m == Approx(0.03));
  CHECK(mid.footprint.at.x() == Approx(0.1));
  CHECK(mid.footprint.yaw_rad == Approx(0.2));
  CHECK(foot_pose(s, 0.5, 0.03).stance);
  CHECK(foot_pose(s, 2.5, 0.03).footprint.at.x() == Approx(0.2));
  const double h = 1e-4;
  const FootPose a = foot_pose(s, 1 + h, 0.03), b = foot_pose(s, 2 - h, 0.03);
  CHECK(a.lift_m / h < 1e-6);
  CHECK((a.footprint.at - s[0].footprint.at).norm() / h < 1e-6);
  CHECK((s[1].footprint.at - b.footprint.at).norm() / h < 1e-6);
}

using test_util::MiniRobot;

TEST_CASE("plant_feet solves the legs onto a step's per-frame foot targets", "[retarget][steps]") {
  const MiniRobot r;
  // 1 s at 100 Hz: the pelvis 15 mm forward; the left foot steps 30 mm
  // forward between 0.3 s and 0.7 s. The legs bent: stepping keeps a knee
  // bend (docs/method.md (21h)), which a straight knee's solve cannot find.
  JointTrajectory tr;
  tr.rate_hz = 100, tr.frames = 101;
  const int qa = r.m->jnt_qposadr[r.mo.free_joint];
  for (int f = 0; f < tr.frames; ++f) {
    std::vector<double> q = r.bent_stand();
    q[static_cast<size_t>(qa)] += 0.015 * f / 100.0;
    tr.qpos.insert(tr.qpos.end(), q.begin(), q.end());
  }
  ContactSchedule c;
  for (size_t side = 0; side < 2; ++side) {
    Stance s;
    s.end_s = 1;
    s.footprint.at = r.mo.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>();
    c.feet[side].push_back(s);
  }
  c.feet[0][0].end_s = 0.3;
  Stance forward = c.feet[0][0];
  forward.start_s = 0.7, forward.end_s = 1, forward.footprint.at.x() += 0.03;
  c.feet[0].push_back(forward);
  const FootTrack track = foot_track(c, tr, 0.02, 0);
  plant_feet(r.model(), tr, &track);
  Configuration config(r.model());
  const auto ankle_at = [&](int f, int j) {
    config.update(&tr.qpos[static_cast<size_t>(f * r.m->nq)]);
    return config.landmark(j);
  };
  const Vec3 stand_left = r.mo.stand_landmarks[tga::kLeftAnkle], stand_right = r.mo.stand_landmarks[tga::kRightAnkle];
  CHECK((ankle_at(0, tga::kLeftAnkle) - stand_left).norm() < 1e-3);
  CHECK((ankle_at(100, tga::kLeftAnkle) - (stand_left + Vec3(0.03, 0, 0))).norm() < 1e-3);
  for (int f : {0, 50, 100})
    CHECK((ankle_at(f, tga::kRightAnkle) - stand_right).norm() < 1e-3);  // the stance foot stays
}

TEST_CASE("The check's foot slip: a step re-anchors the swing foot, a dragged stance foot still slips",
          "[retarget][steps]") {
  // A step as the schedule makes it (the shortest swing, 18 mm lift), a foot
  // counted on the floor (flat) below 1 mm; the check's step time 0.1 s.
  const StepOptions o;
  std::vector<Stance> s(2);
  s[0].end_s = 1, s[1].start_s = 1 + o.min_swing_s, s[1].end_s = 3;
  s[1].footprint.at = Eigen::Vector2d(0.05, 0);
  sim::FootSlip slip(0.1);
  const double dt = 0.002;
  double swing_slip = 0, drag_slip = 0;
  for (int i = 0; i * dt < 3; ++i) {
    const double t = i * dt;
    const FootPose p = foot_pose(s, t, 0.018);
    swing_slip = slip.observe(0, p.footprint.at, p.lift_m < 0.001, true, dt);
    // The other foot stands through the step, dragged 20 mm over 1.5-2.5 s.
    const double drag = 0.02 * std::clamp(t - 1.5, 0.0, 1.0);
    drag_slip = slip.observe(1, Eigen::Vector2d(drag, -0.1), true, true, dt);
  }
  CHECK(swing_slip == 0);                          // the step moved the foot 50 mm: no slip
  CHECK(drag_slip == Approx(0.02).margin(0.002));  // over the check's 10 mm bound
}

TEST_CASE("The fade moves no foot on the floor: a stance faded by the weight at its landing and lift-off",
          "[retarget][steps]") {
  // 4 s at 100 Hz faded over 1.5 s at each end: the left foot steps 0.2 m
  // forward (landing at 0.8 s, in the fade in) and on to 0.3 m (lifting
  // off at 2.8 s, in the fade out); the right foot steps once, 0.1 m
  // forward at 0.2-0.5 s, from its first stance onto its last.
  JointTrajectory tr;
  tr.rate_hz = 100, tr.frames = 401;
  ContactSchedule c;
  const auto stance = [](double start, double end, double x, double y) {
    Stance s;
    s.start_s = start, s.end_s = end, s.footprint.at = Eigen::Vector2d(x, y);
    return s;
  };
  c.feet[0] = {stance(0, 0.5, 0, 0.1), stance(0.8, 2.8, 0.2, 0.1), stance(3.1, 4, 0.3, 0.1)};
  c.feet[1] = {stance(0, 0.2, 0, -0.1), stance(0.5, 4, 0.1, -0.1)};
  const double lift = 0.02;
  const FootTrack track = foot_track(c, tr, lift, 1.5);
  // fade_in_out's weight, frames from the end it fades from (150 frames).
  const auto w = [](int frames) {
    const double s = std::min(1.0, frames / 150.0);
    return s * s * s * (10 - 15 * s + 6 * s * s);
  };
  const double in = w(80), out = w(400 - 280);
  const double middle_x = 0.3 + out * (in * 0.2 - 0.3);
  for (int f = 80; f <= 280; ++f) {
    const FootPose& p = track[static_cast<size_t>(f)][0];
    CHECK(p.stance);
    CHECK(p.footprint.at.x() == Approx(middle_x).margin(1e-12));  // a per-frame fade slid it 94 mm
  }
  CHECK(track.front()[0].footprint.at.x() == 0);
  CHECK(track.back()[0].footprint.at.x() == Approx(0.3));
  // A swing lifts by the fade's weight at its middle, all along it: the
  // left's first at 0.55 s (u = 1/6: 64 u^3 (1 - u)^3 of the lift) by the
  // weight at 0.65 s, its second, at the fade out's 2.95 s.
  const double u = 1.0 / 6;
  CHECK(track[55][0].lift_m == Approx(lift * 64 * std::pow(u * (1 - u), 3) * w(65)));
  CHECK(track[295][0].lift_m == Approx(lift * w(400 - 295)));
  // The right foot's stances are its first and last: they stay.
  CHECK(track[10][1].footprint.at.x() == 0);
  CHECK(track[60][1].footprint.at.x() == 0.1);
}

TEST_CASE("The fade turns a footprint the short way round: a dance past half a turn fades out forwards",
          "[retarget][steps]") {
  // 8 s at 100 Hz faded over 1.5 s: the left foot's middle stance faces
  // 3.0 rad and lifts off at 6.8 s, in the fade out (120 frames from the
  // end), towards its last, turned on to 3.28 rad, which the schedule
  // writes within half a turn of the first: -3.0 rad.
  JointTrajectory tr;
  tr.rate_hz = 100, tr.frames = 801;
  ContactSchedule c;
  const auto stance = [](double start, double end, double yaw) {
    Stance s;
    s.start_s = start, s.end_s = end, s.footprint.at = Eigen::Vector2d(0, 0.1), s.footprint.yaw_rad = yaw;
    return s;
  };
  c.feet[0] = {stance(0, 1.5, 0), stance(2.0, 6.8, 3.0), stance(7.2, 8, -3.0)};
  c.feet[1] = {stance(0, 8, 0)};
  const FootTrack track = foot_track(c, tr, 0.02, 1.5);
  const double s = 120 / 150.0, out = s * s * s * (10 - 15 * s + 6 * s * s);
  // 3.0 + (1 - out) x 0.28 forwards; the long way round was 3.0 - (1 - out) x 6.0.
  const double faded = 3.0 + (1 - out) * (2 * M_PI - 6.0);
  for (int f = 200; f <= 680; f += 40) {
    const FootPose& p = track[static_cast<size_t>(f)][0];
    REQUIRE(p.stance);
    CHECK(std::remainder(p.footprint.yaw_rad - faded, 2 * M_PI) == Approx(0).margin(1e-12));
  }
  CHECK(std::remainder(track.back()[0].footprint.yaw_rad + 3.0, 2 * M_PI) == Approx(0).margin(1e-12));
}

TEST_CASE("The stance feet off their targets: none on the stand, a footprint moved 20 mm is 20 mm off for its frames",
          "[retarget][steps]") {
  const MiniRobot r;
  JointTrajectory tr;
  tr.rate_hz = 100, tr.frames = 50, tr.start_s = 1;
  for (int f = 0; f < tr.frames; ++f) tr.qpos.insert(tr.qpos.end(), r.mo.stand_qpos.begin(), r.mo.stand_qpos.end());
  const FeetOffTarget planted = feet_off_target(r.model(), tr, nullptr, 0.005);
  CHECK(planted.worst_m < 1e-9);
  CHECK(planted.seconds_over == 0);
  // A track with both feet where they stand, the left's footprint 20 mm
  // forward over frames 10-19: a pure translation, every point 20 mm off.
  FootTrack track(static_cast<size_t>(tr.frames));
  for (auto& feet : track)
    for (size_t side = 0; side < 2; ++side)
      feet[side].footprint.at = r.mo.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>();
  for (int f = 10; f < 20; ++f) track[static_cast<size_t>(f)][0].footprint.at.x() += 0.02;
  // A swing's path is not a stance's target: 30 mm off there does not count.
  for (int f = 30; f < 40; ++f) {
    track[static_cast<size_t>(f)][0].footprint.at.x() += 0.03;
    track[static_cast<size_t>(f)][0].stance = false;
  }
  const FeetOffTarget moved = feet_off_target(r.model(), tr, &track, 0.005);
  CHECK(moved.worst_m == Approx(0.02).margin(1e-9));
  CHECK(moved.worst_at_s >= 1.1);
  CHECK(moved.worst_at_s <= 1.19 + 1e-9);
  CHECK(moved.seconds_over == Approx(0.1));
  CHECK(feet_off_target(r.model(), tr, &track, 0.03).seconds_over == 0);
}
