// Balance in single support (docs/method.md s.8.4): a robot standing on one
// foot, hand-built, the filter alone bringing the weight over the stance sole.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <utility>

#include "retarget/balance.h"
#include "retarget/mini_robot.h"

using namespace retarget;

namespace {
using Mini = test_util::MiniRobot;

// ginga_mini standing, the pelvis 20 mm low, for `seconds` at 200 Hz,
// nothing else moving: the weight shift is the filter's to make. Its stand
// pose has straight knees: the legs start bent (the IK from a straight knee
// is at a singularity, where lowering the pelvis has no gradient and the
// feet end 20 mm under their targets).
JointTrajectory stand(const Mini& r, double seconds) {
  JointTrajectory tr;
  tr.rate_hz = 200;
  tr.frames = static_cast<int>(std::lround(seconds * tr.rate_hz)) + 1;
  std::vector<double> q = r.mo.stand_qpos;
  q[static_cast<size_t>(r.m->jnt_qposadr[r.mo.free_joint] + 2)] -= 0.02;
  for (const std::string side : {"l_", "r_"})
    for (const auto& [joint, rad] :
         {std::pair{"hip_pitch", -0.4}, std::pair{"knee", 0.8}, std::pair{"ankle_pitch", -0.4}})
      q[static_cast<size_t>(r.m->jnt_qposadr[mj_name2id(r.m.get(), mjOBJ_JOINT, (side + joint).c_str())])] = rad;
  for (int f = 0; f < tr.frames; ++f) tr.qpos.insert(tr.qpos.end(), q.begin(), q.end());
  return tr;
}

// Both feet where the robot stands; the right one lifted over [lift_s, land_s]
// and put back on its footprint.
ContactSchedule right_foot_lifted(const Mini& r, double seconds, double lift_s, double land_s) {
  ContactSchedule c;
  for (size_t side = 0; side < 2; ++side) {
    Stance s;
    s.end_s = seconds;
    s.footprint.at = r.mo.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>();
    c.feet[side].push_back(s);
  }
  Stance after = c.feet[1][0];
  c.feet[1][0].end_s = lift_s, after.start_s = land_s;
  c.feet[1].push_back(after);
  return c;
}

double floor_of(const Mini& r) {
  DataPtr d = make_data(r.m.get());
  return lowest_geom_z(r.m.get(), d.get(), r.mo.stand_qpos.data());
}
}  // namespace

TEST_CASE("Stepping: standing on the left foot with the right lifted, the ZMP stays inside the stance sole",
          "[retarget][balance][steps]") {
  // Stand 1 s, the right foot up 30 mm for 0.5 s, stand 1.5 s.
  const Mini r;
  const double seconds = 3, lift_s = 1, land_s = 1.5, lift_m = 0.03;
  JointTrajectory tr = stand(r, seconds);
  const FootTrack track = foot_track(right_foot_lifted(r, seconds, lift_s, land_s), tr, lift_m, 0);
  plant_feet(r.model(), tr, &track);
  const JointTrajectory planted = tr;
  const BalanceFilterResult res = balance_filter(r.model(), tr, BalanceFilterOptions{}, &track);
  CHECK(res.reached);
  CHECK(res.amplitude == 1);  // nothing to scale: the pose is still
  // The model of the ZMP's response is right when one pass is enough: the
  // cart-table's COM correction made by the pelvis shift that moves the COM
  // by it (21f). Taking the COM to move with the pelvis 1:1 (the legs'
  // mass does not: 0.8 on ginga_mini) leaves a fifth of the weight shift.
  JointTrajectory once = planted;
  BalanceFilterOptions one_pass;
  one_pass.passes = 1, one_pass.min_amplitude = 1;
  CHECK(balance_filter(r.model(), once, one_pass, &track).reached);
  // Independently of the filter's own measure: the left sole (the stand's,
  // the foot does not move), shrunk by half its inner radius, holds the ZMP
  // at every frame of single support.
  const auto sole = foot_soles(r.model())[0].hull;
  const double target = 0.5 * polygon_inner_radius(sole);
  REQUIRE(target > 0.01);
  const auto zmp = zero_moment_points(r.m.get(), tr, floor_of(r));
  double worst = INFINITY;
  for (int f = 0; f < tr.frames; ++f)
    if (!track[static_cast<size_t>(f)][1].stance)
      worst = std::min(worst, polygon_margin(sole, zmp[static_cast<size_t>(f)]));
  CHECK(worst >= target - 1e-3);
  // ... and the feet are where the track puts them: the right one lifted, the left one still.
  Configuration config(r.model());
  const auto ankle_at = [&](int f, int j) {
    config.update(&tr.qpos[static_cast<size_t>(f * r.m->nq)]);
    return config.landmark(j);
  };
  const int mid = static_cast<int>(std::lround(0.5 * (lift_s + land_s) * tr.rate_hz));
  CHECK(ankle_at(mid, tga::kRightAnkle).z() - r.mo.stand_landmarks[tga::kRightAnkle].z() ==
        Approx(lift_m).margin(1e-3));
  for (int f = 0; f < tr.frames; f += 20)
    REQUIRE((ankle_at(f, tga::kLeftAnkle) - r.mo.stand_landmarks[tga::kLeftAnkle]).norm() < 1e-3);
}
