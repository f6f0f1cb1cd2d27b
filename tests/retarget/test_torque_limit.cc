// The torque limit (retarget/torque_limit.h) on a hand-built pendulum whose
// torques are known in closed form: tau = m l^2 qdd + m g l cos(q).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "retarget/balance.h"
#include "retarget/mini_robot.h"
#include "retarget/robot.h"
#include "retarget/torque_limit.h"
#include "test_util.h"

using namespace retarget;

namespace {

constexpr double kMass = 1, kLength = 0.5, kRate = 500, kGravity = 9.81;

// A point mass on a massless rod, a hinge about y at the origin, a motor.
ModelPtr pendulum() {
  const auto dir = test_util::temp_dir("torque_limit");
  const auto path = dir / "pendulum.xml";
  std::ofstream(path) << R"(<mujoco><option gravity="0 0 -9.81"/><worldbody><body>
    <joint name="swing" type="hinge" axis="0 -1 0" damping="0" armature="0"/>
    <geom type="sphere" size="0.01" pos="0.5 0 0" mass="1" contype="0" conaffinity="0"/>
    </body></worldbody><actuator><motor name="swing" joint="swing"/></actuator></mujoco>)";
  return load_model(path.string());
}

// Exact inverse dynamics of the pendulum, at every frame (no balance filter).
Balanced with_torques(JointTrajectory t) {
  t.tau_ff.resize(static_cast<size_t>(t.frames));
  for (int f = 0; f < t.frames; ++f) {
    const double q = t.qpos[static_cast<size_t>(f)], qdd = t.qacc[static_cast<size_t>(f)];
    t.tau_ff[static_cast<size_t>(f)] = kMass * kLength * kLength * qdd + kMass * kGravity * kLength * std::cos(q);
  }
  return {t, {}};
}

// 8 s of frames: a sway of +-0.2 rad at 0.5 Hz about `centre`, with a
// 4 Hz flick of up to 0.3 rad from 4 to 4.5 s when `flick` (windowed by
// sin^2: the acceleration stays continuous).
double sway_rad(double s, double centre, bool flick) {
  const bool on = flick && s >= 4 && s < 4.5;
  return centre + 0.2 * std::sin(M_PI * s) +
         (on ? 0.3 * std::sin(2 * M_PI * 4 * (s - 4)) * std::pow(std::sin(2 * M_PI * (s - 4)), 2) : 0.0);
}
constexpr int kSwayFrames = static_cast<int>(8 * kRate) + 1;

// Hanging down (q = -pi/2: no gravity torque), swaying, with the flick.
JointTrajectory sway_with_flick(const mjModel* m) {
  JointTrajectory t;
  t.rate_hz = kRate;
  t.frames = kSwayFrames;
  for (int f = 0; f < t.frames; ++f) t.qpos.push_back(sway_rad(f / kRate, -M_PI / 2, true));
  fill_derivatives(m, t);
  return t;
}

HardwareLimits limits(double stall_nm) {
  HardwareLimits h;
  h.torque_limit_nm = stall_nm, h.torque_share = 0.8;
  return h;
}

}  // namespace

TEST_CASE("torque shares are the feed-forward torque over the allowed torque", "[torque_limit]") {
  const ModelPtr m = pendulum();
  JointTrajectory t;
  t.frames = 2;
  t.qpos = {0.0, -M_PI / 2};  // held level (m g l), then hanging (no torque)
  t.qvel = t.qacc = {0.0, 0.0};
  t = with_torques(t).trajectory;
  std::string worst;
  const auto share = torque_shares(m.get(), limits(5), t, &worst);
  CHECK(share[0] == Approx(kMass * kGravity * kLength / (0.8 * 5)));
  CHECK(share[1] == Approx(0).margin(1e-12));
  CHECK(worst == "swing");
}

TEST_CASE("a motion within the torque limit is left as it is", "[torque_limit]") {
  const ModelPtr m = pendulum();
  const JointTrajectory shaped = sway_with_flick(m.get());
  Balanced balanced = with_torques(shaped);
  const auto r = limit_torque(m.get(), limits(100), shaped, with_torques, balanced);
  CHECK(r.passes == 0);
  CHECK(r.gain.empty());  // all 1
  CHECK(balanced.trajectory.qpos == shaped.qpos);
}

TEST_CASE("a flick over the torque limit is scaled down there only", "[torque_limit]") {
  const ModelPtr m = pendulum();
  const JointTrajectory shaped = sway_with_flick(m.get());
  Balanced balanced = with_torques(shaped);
  // The flick needs up to about m l^2 (2 pi 4)^2 0.3 = 47 N m, the sway
  // under 3 N m.
  const HardwareLimits hw = limits(40);  // 32 N m allowed
  const auto shares_before = torque_shares(m.get(), hw, balanced.trajectory);
  const double before = *std::max_element(shares_before.begin(), shares_before.end());
  REQUIRE(before > 1.3);
  const auto r = limit_torque(m.get(), hw, shaped, with_torques, balanced);
  CHECK(r.peak_share_before == Approx(before));
  CHECK(r.peak_share_after <= 0.97);
  CHECK(r.min_gain < 0.8);
  CHECK(r.min_gain > 0.25);
  const auto share = torque_shares(m.get(), hw, balanced.trajectory);
  CHECK(*std::max_element(share.begin(), share.end()) == Approx(r.peak_share_after));
  // The gain per frame is the one the motion was scaled by: the hinge's
  // swing about the mean of the motion shaped, after over before.
  REQUIRE(r.gain.size() == static_cast<size_t>(shaped.frames));
  CHECK(*std::min_element(r.gain.begin(), r.gain.end()) == r.min_gain);
  double mean = 0;
  for (double q : shaped.qpos) mean += q / shaped.frames;
  for (int f = 0; f < shaped.frames; ++f) {
    const double before = shaped.qpos[static_cast<size_t>(f)] - mean;
    if (std::abs(before) > 1e-3)
      REQUIRE(r.gain[static_cast<size_t>(f)] ==
              Approx((balanced.trajectory.qpos[static_cast<size_t>(f)] - mean) / before).margin(1e-9));
  }
  // Away from the flick (the gain eases over about 0.6 s), the dance is kept
  // about its mean, untouched.
  for (int f = 0; f < shaped.frames; ++f) {
    const double s = f / kRate;
    if (s < 3.2 || s > 5.3)
      REQUIRE(balanced.trajectory.qpos[static_cast<size_t>(f)] ==
              Approx(shaped.qpos[static_cast<size_t>(f)]).margin(1e-12));
  }
}

namespace {

// Two of the pendulums side by side, "body" and "arm", each its motor.
ModelPtr two_pendulums() {
  const auto path = test_util::temp_dir("torque_limit") / "two_pendulums.xml";
  std::ofstream(path) << R"(<mujoco><option gravity="0 0 -9.81"/><worldbody>
    <body><joint name="body" type="hinge" axis="0 -1 0" damping="0" armature="0"/>
    <geom type="sphere" size="0.01" pos="0.5 0 0" mass="1" contype="0" conaffinity="0"/></body>
    <body pos="0 1 0"><joint name="arm" type="hinge" axis="0 -1 0" damping="0" armature="0"/>
    <geom type="sphere" size="0.01" pos="0.5 0 0" mass="1" contype="0" conaffinity="0"/></body>
    </worldbody><actuator><motor name="body" joint="body"/><motor name="arm" joint="arm"/></actuator></mujoco>)";
  return load_model(path.string());
}

Balanced two_with_torques(JointTrajectory t) {
  t.tau_ff.resize(static_cast<size_t>(2 * t.frames));
  for (size_t i = 0; i < t.tau_ff.size(); ++i)
    t.tau_ff[i] = kMass * kLength * kLength * t.qacc[i] + kMass * kGravity * kLength * std::cos(t.qpos[i]);
  return {t, {}};
}

// Joint `flicking` hangs swaying with the flick (as sway_with_flick); the
// other sways about 0.05 rad, across 0 (x - mean there is not exact in
// floating point: a scaling by 1 would show in its last bits).
JointTrajectory one_flicks(const mjModel* m, int flicking) {
  JointTrajectory t;
  t.rate_hz = kRate;
  t.frames = kSwayFrames;
  for (int f = 0; f < t.frames; ++f)
    for (int j = 0; j < 2; ++j)
      t.qpos.push_back(j == flicking ? sway_rad(f / kRate, -M_PI / 2, true) : sway_rad(f / kRate, 0.05, false));
  fill_derivatives(m, t);
  return t;
}

}  // namespace

TEST_CASE("the arms' and head's joints have a gain of their own, asked by their own actuators only", "[torque_limit]") {
  const ModelPtr m = two_pendulums();
  const HardwareLimits hw = limits(40);  // 32 N m allowed: the flick over it, the sway under
  const std::vector<int> arm = {m->jnt_qposadr[1]};
  for (int flicking = 0; flicking < 2; ++flicking) {
    const JointTrajectory shaped = one_flicks(m.get(), flicking);
    Balanced balanced = two_with_torques(shaped);
    const auto r = limit_torque(m.get(), hw, shaped, two_with_torques, balanced, nullptr, arm);
    CHECK(r.peak_share_after <= 0.97);
    const int still = 1 - flicking;  // the joint under the limit: exactly as shaped
    for (int f = 0; f < shaped.frames; ++f)
      REQUIRE(balanced.trajectory.qpos[static_cast<size_t>(2 * f + still)] ==
              shaped.qpos[static_cast<size_t>(2 * f + still)]);
    if (flicking == 0) {  // the body's flick: its gain lowered, the arm's left at 1
      CHECK(r.min_gain < 0.8);
      CHECK(r.arms_and_head_gain.empty());
    } else {  // the arm's flick: the body's gain at 1, the arm's lowered
      CHECK(r.min_gain == 1);
      REQUIRE(!r.arms_and_head_gain.empty());
      CHECK(*std::min_element(r.arms_and_head_gain.begin(), r.arms_and_head_gain.end()) < 0.8);
    }
  }
}

TEST_CASE("a flick far over the torque limit is not frozen into passing: no pass within it, the dance as given",
          "[torque_limit]") {
  // 8 N m allowed, x6 over: the gain reaches its floor (0.25) and the
  // flick is still over. A quarter of the flick still over the limit buys
  // neither the hardware nor the check: the dance is left as given, for
  // the check to fail, and the lowest peak tried is reported.
  const ModelPtr m = pendulum();
  const JointTrajectory shaped = sway_with_flick(m.get());
  Balanced balanced = with_torques(shaped);
  const auto r = limit_torque(m.get(), limits(10), shaped, with_torques, balanced);
  CHECK(r.passes == 4);
  CHECK(r.kept_pass == 0);
  CHECK(r.min_gain == 1);
  CHECK(r.gain.empty());
  CHECK(r.peak_share_after == r.peak_share_before);
  CHECK(r.peak_share_after > 1);  // left for the check to fail
  CHECK(r.lowest_tried_share > 1);
  CHECK(r.lowest_tried_share < 0.5 * r.peak_share_before);  // the passes lowered it, not enough
  CHECK(balanced.trajectory.qpos == shaped.qpos);
}

TEST_CASE("a peak that a lower amplitude does not lower is left to the check, the dance as given", "[torque_limit]") {
  // A stand-in balance whose 40 N m spike at 2 s is not the motion's: it
  // grows as the sway shrinks (as stepping's pelvis corrections can).
  const ModelPtr m = pendulum();
  const JointTrajectory shaped = sway_with_flick(m.get());
  const auto swing = [](const JointTrajectory& t) {
    const auto [lo, hi] = std::minmax_element(t.qpos.begin(), t.qpos.end());
    return *hi - *lo;
  };
  const double danced = swing(shaped);
  const auto balance = [&](const JointTrajectory& t) {
    Balanced b = with_torques(t);
    b.trajectory.tau_ff[static_cast<size_t>(2 * kRate)] += 40 * danced / swing(t);
    return b;
  };
  Balanced balanced = balance(shaped);
  const auto r = limit_torque(m.get(), limits(40), shaped, balance, balanced);  // 32 N m allowed
  REQUIRE(r.peak_share_before > 1.2);
  CHECK(r.passes == 4);  // each pass lowered the gain and found the peak higher
  CHECK(r.kept_pass == 0);
  CHECK(r.peak_share_after == r.peak_share_before);
  CHECK(r.lowest_tried_share == r.peak_share_before);
  CHECK(r.gain.empty());
  CHECK(r.min_gain == 1);
  CHECK(balanced.trajectory.qpos == shaped.qpos);
  CHECK(balanced.trajectory.tau_ff == balance(shaped).trajectory.tau_ff);
}

TEST_CASE("the torque limit stops where its gain no longer changes", "[torque_limit]") {
  // A stand-in needing 10 N m at every frame whatever the motion, 8 allowed:
  // the gain x (0.95 / 1.25)^2 a pass, 0.58, 0.33, then its floor 0.25; a
  // fourth pass would dance the third again.
  const ModelPtr m = pendulum();
  const JointTrajectory shaped = sway_with_flick(m.get());
  const auto balance = [](const JointTrajectory& t) {
    Balanced b = with_torques(t);
    std::fill(b.trajectory.tau_ff.begin(), b.trajectory.tau_ff.end(), 10.0);
    return b;
  };
  Balanced balanced = balance(shaped);
  const auto r = limit_torque(m.get(), limits(10), shaped, balance, balanced);
  CHECK(r.passes == 3);
  CHECK(r.kept_pass == 0);  // none within what is allowed
}

TEST_CASE("the torque limit keeps the lowest pass within what is allowed, and none over it", "[torque_limit]") {
  // A stand-in balance whose spike at 2 s, not the motion's, is set per
  // call (32 N m allowed; the gain's floor out of the way).
  const ModelPtr m = pendulum();
  const JointTrajectory shaped = sway_with_flick(m.get());
  for (const double second_pass_nm : {34.0, 31.5, 30.0}) {
    // By call: the dance given, then passes 1-4. The second pass at 34 N m
    // is over what is allowed (1.06): none kept; at 31.5 it is allowed
    // (0.98) but not the 97 % asked, so the passes go on and it is kept as
    // the lowest; at 30 it is within the 97 % (0.94) and the passes stop.
    const bool reached = second_pass_nm <= 32;
    const std::vector<double> spike_nm{40, 36, second_pass_nm, 38, 39};
    std::vector<Balanced> made;
    const auto balance = [&](const JointTrajectory& t) {
      Balanced b = with_torques(t);
      b.trajectory.tau_ff[static_cast<size_t>(2 * kRate)] = spike_nm.at(made.size());
      b.zmp.passes = static_cast<int>(made.size());  // which call made it
      made.push_back(b);
      return b;
    };
    Balanced balanced = balance(shaped);
    const auto r = limit_torque(m.get(), limits(40), shaped, balance, balanced, nullptr, {}, 0.95, 4, 0.01);
    if (reached) {
      CHECK(r.passes == (second_pass_nm == 30 ? 2 : 4));  // done once within the 97 %
      CHECK(r.kept_pass == 2);
      CHECK(r.peak_share_after == Approx(second_pass_nm / 32));
      CHECK(balanced.trajectory.qpos == made[2].trajectory.qpos);
      CHECK(balanced.trajectory.tau_ff == made[2].trajectory.tau_ff);
      CHECK(balanced.zmp.passes == 2);  // the balance filter's result travels with its trajectory
    } else {
      CHECK(r.passes == 4);
      CHECK(r.kept_pass == 0);  // the lowest, 1.06 at pass 2, still over
      CHECK(r.lowest_tried_share == Approx(34 / 32.0));
      CHECK(balanced.trajectory.qpos == shaped.qpos);
      CHECK(balanced.zmp.passes == 0);
    }
  }
}

TEST_CASE("stepping: the torque limit scales the pelvis's sway about the feet and keeps their travel",
          "[torque_limit]") {
  // ginga_mini travelling 0.1 m/s forward with its feet, swaying 10 mm
  // sideways at 1 Hz; a stand-in balance whose first actuator needs
  // torque in proportion to the sway (0.1 N m at its widest, 0.05 allowed).
  const test_util::MiniRobot r;
  const mjModel* m = r.m.get();
  const int qa = m->jnt_qposadr[r.mo.free_joint], nq = m->nq, nu = m->nu;
  JointTrajectory shaped;
  shaped.rate_hz = 200, shaped.frames = 401;
  FootTrack track(static_cast<size_t>(shaped.frames));
  for (int f = 0; f < shaped.frames; ++f) {
    const double s = f / shaped.rate_hz;
    std::vector<double> q = r.mo.stand_qpos;
    q[static_cast<size_t>(qa)] += 0.1 * s, q[static_cast<size_t>(qa + 1)] += 0.01 * std::sin(2 * M_PI * s);
    shaped.qpos.insert(shaped.qpos.end(), q.begin(), q.end());
    for (size_t side = 0; side < 2; ++side)
      track[static_cast<size_t>(f)][side].footprint.at =
          r.mo.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>() + Eigen::Vector2d(0.1 * s, 0);
  }
  fill_derivatives(m, shaped);
  const double y0 = r.mo.stand_qpos[static_cast<size_t>(qa + 1)];
  const auto balance = [&](JointTrajectory t) {
    t.tau_ff.assign(static_cast<size_t>(t.frames * nu), 0.0);
    for (int f = 0; f < t.frames; ++f)
      t.tau_ff[static_cast<size_t>(f * nu)] =
          10 * std::abs(t.qpos[static_cast<size_t>(f * nq + qa + 1)] - y0) / m->actuator_gear[0];
    return Balanced{t, {}};
  };
  Balanced balanced = balance(shaped);
  const auto res = limit_torque(m, limits(0.0625), shaped, balance, balanced, &track);
  REQUIRE(res.min_gain < 0.9);
  double widest_before = 0, widest_after = 0;
  for (int f = 0; f < shaped.frames; ++f) {
    const size_t x = static_cast<size_t>(f * nq + qa);
    CHECK(balanced.trajectory.qpos[x] == Approx(shaped.qpos[x]).margin(1e-9));  // the travel kept
    widest_before = std::max(widest_before, std::abs(shaped.qpos[x + 1] - y0));
    widest_after = std::max(widest_after, std::abs(balanced.trajectory.qpos[x + 1] - y0));
  }
  CHECK(widest_after < 0.9 * widest_before);  // the sway scaled
}
