// The pelvis's turn kept to what the legs follow (retarget/pelvis_turn.h):
// stepping's bound from the hips' yaw range about each foot.
#include <catch2/catch.hpp>
#include <filesystem>
#include <functional>

#include "mini_robot.h"
#include "retarget/pelvis_turn.h"
#include "test_util.h"

using namespace retarget;

namespace {

constexpr double kHipYaw = M_PI / 4;  // ginga_mini's hip yaw range, +-45 deg

// ginga_mini standing, its pelvis turned by yaw(t) (rad, about the stand's
// facing) over a 0.1 rad lean, at 500 Hz for `seconds`.
JointTrajectory turning(const test_util::MiniRobot& r, double seconds, const std::function<double(double)>& yaw) {
  const int qa = r.m->jnt_qposadr[r.mo.free_joint] + 3;
  JointTrajectory tr;
  tr.rate_hz = 500;
  tr.frames = static_cast<int>(std::lround(seconds * 500)) + 1;
  const Eigen::Quaterniond lean(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
  for (int f = 0; f < tr.frames; ++f) {
    std::vector<double> q = r.mo.stand_qpos;
    const Eigen::Quaterniond o = Eigen::Quaterniond(Eigen::AngleAxisd(yaw(f / 500.0), Eigen::Vector3d::UnitZ())) * lean;
    q[static_cast<size_t>(qa)] = o.w(), q[static_cast<size_t>(qa + 1)] = o.x(), q[static_cast<size_t>(qa + 2)] = o.y(),
    q[static_cast<size_t>(qa + 3)] = o.z();
    tr.qpos.insert(tr.qpos.end(), q.begin(), q.end());
  }
  return tr;
}

// Both feet in stance at these yaws (from the stand's) at every frame.
FootTrack feet_turned(int frames, double left_rad, double right_rad) {
  std::array<FootPose, 2> poses;
  poses[0].footprint.yaw_rad = left_rad, poses[1].footprint.yaw_rad = right_rad;
  return FootTrack(static_cast<size_t>(frames), poses);
}

// The pelvis's yaw at frame f (the stand's is 0 on ginga_mini), and its tilt.
double yaw_at(const test_util::MiniRobot& r, const JointTrajectory& tr, int f, double* tilt = nullptr) {
  const double* w = &tr.qpos[static_cast<size_t>(f * r.m->nq + r.m->jnt_qposadr[r.mo.free_joint] + 3)];
  const Eigen::Matrix3d o = Eigen::Quaterniond(w[0], w[1], w[2], w[3]).toRotationMatrix();
  if (tilt) *tilt = std::acos(o(2, 2));
  return std::atan2(o(1, 0), o(0, 0));
}

}  // namespace

TEST_CASE("The legs' yaw range: the hips' vertical hinges, on ginga_mini and the Unitree G1", "[retarget][turn]") {
  const test_util::MiniRobot r;
  for (const Eigen::Vector2d& range : leg_yaw_ranges(r.model())) {
    CHECK(range.x() == Approx(-kHipYaw));
    CHECK(range.y() == Approx(kHipYaw));
  }
  const std::string g1 = test_util::shared_data("../robots/unitree_g1/g1.xml");
  if (!std::filesystem::exists(g1)) {
    WARN("../shared/robots/unitree_g1 absent: the G1 case is skipped");
    return;
  }
  // The G1's hip yaw comes after its pitch and roll: still vertical at the
  // stand; range +-2.7576 rad in its file, 0 at the stand.
  const ModelPtr m = load_model(g1);
  const LandmarkMap map = load_landmark_map(std::string(GINGA_SOURCE_DIR) + "/models/unitree_g1/tga_map.yaml", m.get());
  const Morphology robot = describe_robot(m.get(), map, g1);
  for (const Eigen::Vector2d& range : leg_yaw_ranges({m.get(), robot, map})) {
    CHECK(range.x() == Approx(-2.7576));
    CHECK(range.y() == Approx(2.7576));
  }
}

TEST_CASE("The hips' yaw room: the narrower leg's range less its margin at both ends, what pins the pelvis",
          "[retarget][turn]") {
  const test_util::MiniRobot r;
  // Each margin at most 0.35 of the range: the default 0.55 is 0.5498 on
  // a range of pi / 2, as 1.0 is.
  CHECK(hips_yaw_room(r.model()) == Approx(0.3 * 2 * kHipYaw));
  CHECK(hips_yaw_room(r.model(), 1.0) == Approx(0.3 * 2 * kHipYaw));
  CHECK(hips_yaw_room(r.model(), 0.15) == Approx(2 * kHipYaw - 0.3));
  // Feet splayed by exactly the room leave the pelvis one yaw, between
  // them: a pelvis turning 0.5 rad over them is held there.
  const double room = hips_yaw_room(r.model(), 0.15);
  JointTrajectory tr = turning(r, 1, [](double t) { return 0.5 * t; });
  keep_turn_within_legs(r.model(), tr, feet_turned(tr.frames, 0.5 * room + 0.2, -0.5 * room + 0.2), INFINITY, 0.15);
  for (int f = 0; f < tr.frames; f += 50) CHECK(yaw_at(r, tr, f) == Approx(0.2).margin(1e-9));
}

TEST_CASE("A spin on still feet is kept within the hips' reach, the facing danced where they reach it",
          "[retarget][turn]") {
  // The pelvis spins a whole turn (pi rad/s) over feet that stay facing
  // ahead: the hips reach +-(pi/4 - 0.15) rad of pelvis yaw.
  const test_util::MiniRobot r;
  JointTrajectory tr = turning(r, 2, [](double t) { return M_PI * t; });
  const JointTrajectory given = tr;
  keep_turn_within_legs(r.model(), tr, feet_turned(tr.frames, 0, 0), INFINITY, 0.15);
  REQUIRE(tr.scaled.size() == 1);
  const double bound = kHipYaw - 0.15;
  int jumps = 0;
  for (int f = 0; f < tr.frames; ++f) {
    double tilt = 0;
    const double yaw = yaw_at(r, tr, f, &tilt), danced = std::remainder(M_PI * f / 500.0, 2 * M_PI);
    CHECK(tilt == Approx(0.1).margin(1e-9));  // the lean kept
    CHECK(std::abs(yaw) <= bound + 1e-9);
    if (std::abs(danced) <= bound) CHECK(yaw == Approx(danced).margin(1e-9));  // where the hips reach: as danced
    // Past the bound by half a turn, the facing comes in from the other side.
    if (f > 0) jumps += std::abs(yaw - yaw_at(r, tr, f - 1)) > 1;
  }
  CHECK(jumps == 1);
  CHECK(yaw_at(r, tr, 250) == Approx(bound));   // 0.5 s: pi/2 danced, held at the bound
  CHECK(yaw_at(r, tr, 750) == Approx(-bound));  // 1.5 s: -pi/2 danced, at the other bound
  // Before the first clamp (pi t reaches the bound at 0.2 s) untouched, bit for bit.
  CHECK(std::equal(given.qpos.begin(), given.qpos.begin() + 100 * r.m->nq, tr.qpos.begin()));
}

TEST_CASE("The spin's jump to the other bound is slewed at the rate asked", "[retarget][turn]") {
  const test_util::MiniRobot r;
  JointTrajectory tr = turning(r, 2, [](double t) { return M_PI * t; });
  keep_turn_within_legs(r.model(), tr, feet_turned(tr.frames, 0, 0), 3.0, 0.15);
  double peak = 0;
  for (int f = 1; f < tr.frames; ++f)
    peak = std::max(peak, std::abs(std::remainder(yaw_at(r, tr, f) - yaw_at(r, tr, f - 1), 2 * M_PI)) * 500);
  CHECK(peak <= 3.0 * 1.001);  // unslewed: the 1.27 rad jump in one frame
  CHECK(peak > 2.5);
  // Through the range the hips reach, not round the back: the jump's
  // middle (the dancer at bound + pi, 1.2 s) faces ahead, and every frame
  // stays near the bounds (the slew lags the spin by little).
  const double bound = kHipYaw - 0.15;
  CHECK(std::abs(yaw_at(r, tr, 601)) < 0.3);
  for (int f = 0; f < tr.frames; ++f) CHECK(std::abs(yaw_at(r, tr, f)) <= bound + 0.1);
}

TEST_CASE("The pelvis's bound turns with the feet, and sits between feet splayed wider than the hips",
          "[retarget][turn]") {
  const test_util::MiniRobot r;
  const double bound = kHipYaw - 0.15;
  // Both feet turned 0.5 rad: a pelvis facing -0.3 is turned to 0.5 - bound.
  JointTrajectory tr = turning(r, 0.1, [](double) { return -0.3; });
  keep_turn_within_legs(r.model(), tr, feet_turned(tr.frames, 0.5, 0.5), INFINITY, 0.15);
  CHECK(yaw_at(r, tr, 20) == Approx(0.5 - bound));
  // Facing 0 is within reach of those feet: nothing changes, nothing is noted.
  JointTrajectory ahead = turning(r, 0.1, [](double) { return 0.0; });
  const JointTrajectory given = ahead;
  keep_turn_within_legs(r.model(), ahead, feet_turned(ahead.frames, 0.5, 0.5), INFINITY, 0.15);
  CHECK(ahead.qpos == given.qpos);
  CHECK(ahead.scaled.empty());
  // Feet at +-1.5 rad: no pelvis yaw reaches both; it faces between them.
  JointTrajectory splayed = turning(r, 0.1, [](double) { return 0.4; });
  keep_turn_within_legs(r.model(), splayed, feet_turned(splayed.frames, 1.5, -1.5), INFINITY, 0.15);
  CHECK(yaw_at(r, splayed, 20) == Approx(0).margin(1e-12));
}
