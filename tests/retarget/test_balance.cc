#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

#include "retarget/balance.h"
#include "retarget/mini_robot.h"
#include "tga/error.h"

using namespace retarget;

namespace {
using Mini = test_util::MiniRobot;

// The stand pose with the pelvis swaying sideways at `hz` (amplitude in m),
// feet re-planted.
JointTrajectory sway(const Mini& r, double seconds, double amplitude, double hz) {
  JointTrajectory tr;
  tr.rate_hz = 200;
  tr.frames = static_cast<int>(seconds * tr.rate_hz) + 1;
  for (int f = 0; f < tr.frames; ++f) {
    std::vector<double> q = r.mo.stand_qpos;
    q[static_cast<size_t>(r.m->jnt_qposadr[r.mo.free_joint] + 1)] +=
        amplitude * std::sin(2 * M_PI * hz * f / tr.rate_hz);
    q[static_cast<size_t>(r.m->jnt_qposadr[r.mo.free_joint] + 2)] -= 0.02;  // knees bent a little
    tr.qpos.insert(tr.qpos.end(), q.begin(), q.end());
  }
  plant_feet(r.model(), tr);
  return tr;
}

double floor_of(const Mini& r) {
  DataPtr d = make_data(r.m.get());
  return lowest_geom_z(r.m.get(), d.get(), r.mo.stand_qpos.data());
}
}  // namespace

TEST_CASE("The ZMP of a pose held still is the COM's ground projection", "[retarget][balance]") {
  const Mini r;
  JointTrajectory tr = sway(r, 0.1, 0.0, 1.0);
  const auto zmp = zero_moment_points(r.m.get(), tr, floor_of(r));
  DataPtr d = make_data(r.m.get());
  mju_copy(d->qpos, tr.qpos.data(), r.m->nq);
  mj_kinematics(r.m.get(), d.get());
  mj_comPos(r.m.get(), d.get());
  const double* com = d->subtree_com + 3 * r.mo.root_body;
  CHECK(zmp[5].x() == Approx(com[0]).margin(1e-4));
  CHECK(zmp[5].y() == Approx(com[1]).margin(1e-4));
  // Measured only: the floor carries the whole weight, at every frame.
  BalanceFilterOptions measure;
  measure.passes = 0;
  const BalanceFilterResult res = balance_filter(r.model(), tr, measure);
  CHECK(res.worst_load_share == Approx(1).epsilon(1e-6));
  CHECK(res.worst_at_s >= 0);
  CHECK(res.worst_at_s <= (tr.frames - 1) / tr.rate_hz);
}

TEST_CASE("A fast sway puts the ZMP beyond the COM, as the cart-table model predicts", "[retarget][balance]") {
  const Mini r;
  const double a = 0.01, hz = 2.0;
  const JointTrajectory tr = sway(r, 2, a, hz);
  const auto zmp = zero_moment_points(r.m.get(), tr, floor_of(r));
  DataPtr d = make_data(r.m.get());
  double com_amp = 0, zmp_amp = 0, z = 0;
  for (int f = tr.frames / 4; f < 3 * tr.frames / 4; ++f) {
    mju_copy(d->qpos, &tr.qpos[static_cast<size_t>(f * r.m->nq)], r.m->nq);
    mj_kinematics(r.m.get(), d.get());
    mj_comPos(r.m.get(), d.get());
    com_amp = std::max(com_amp, std::abs(d->subtree_com[3 * r.mo.root_body + 1]));
    zmp_amp = std::max(zmp_amp, std::abs(zmp[static_cast<size_t>(f)].y()));
    z = d->subtree_com[3 * r.mo.root_body + 2] - floor_of(r);
  }
  // p = c - (z/g) c'': for c = A sin(wt) the ZMP swings A (1 + z w^2 / g).
  const double w = 2 * M_PI * hz;
  CHECK(zmp_amp == Approx(com_amp * (1 + z * w * w / 9.81))
                       .epsilon(0.25));  // the legs and the angular momentum are beyond the cart-table
}

TEST_CASE("The ZMP by Newton-Euler alone is mj_inverse's, and armature on the base falls back to it",
          "[retarget][balance]") {
  const Mini r;
  const JointTrajectory tr = sway(r, 2, 0.03, 1.5);
  REQUIRE(newton_euler_suffices(r.m.get(), r.mo.free_joint));
  const auto fast = zero_moment_points(r.m.get(), tr, floor_of(r));
  // A vanishing armature on the base: the same physics, through mj_inverse.
  ModelPtr slow_model(mj_copyModel(nullptr, r.m.get()));
  slow_model->dof_armature[slow_model->jnt_dofadr[r.mo.free_joint]] = 1e-300;
  REQUIRE_FALSE(newton_euler_suffices(slow_model.get(), r.mo.free_joint));
  const auto slow = zero_moment_points(slow_model.get(), tr, floor_of(r));
  REQUIRE(fast.size() == slow.size());
  double worst = 0;
  for (size_t f = 0; f < fast.size(); ++f) worst = std::max(worst, (fast[f] - slow[f]).norm());
  CHECK(worst < 1e-9);
  // Damping on the base is a passive force mj_inverse subtracts: not Newton-Euler's alone.
  slow_model->dof_armature[slow_model->jnt_dofadr[r.mo.free_joint]] = 0;
  slow_model->dof_damping[slow_model->jnt_dofadr[r.mo.free_joint] + 2] = 5;
  CHECK_FALSE(newton_euler_suffices(slow_model.get(), r.mo.free_joint));
}

TEST_CASE("The balance filter brings the ZMP inside the feet with its margin", "[retarget][balance]") {
  const Mini r;
  JointTrajectory tr = sway(r, 3, 0.015, 2.0);
  const auto hull = stand_support_polygon(r.model());
  double before = INFINITY;
  for (const auto& p : zero_moment_points(r.m.get(), tr, floor_of(r)))
    before = std::min(before, polygon_margin(hull, p));
  REQUIRE(before < 0);  // the sway is too fast for these feet
  const BalanceFilterResult res = balance_filter(r.model(), tr, BalanceFilterOptions{});
  double after = INFINITY;
  for (const auto& p : zero_moment_points(r.m.get(), tr, floor_of(r))) after = std::min(after, polygon_margin(hull, p));
  CHECK(res.zmp_margin_before_m == Approx(before).margin(1e-9));
  CHECK(after == Approx(res.zmp_margin_after_m).margin(1e-9));
  // The least margin's frame, found again: its time; a sideways sway of
  // 15 mm keeps the floor's load within a few per cent of the weight.
  const auto zmp = zero_moment_points(r.m.get(), tr, floor_of(r));
  size_t least = 0;
  for (size_t f = 1; f < zmp.size(); ++f)
    if (polygon_margin(hull, zmp[f]) < polygon_margin(hull, zmp[least])) least = f;
  CHECK(res.worst_at_s == Approx(static_cast<double>(least) / tr.rate_hz).margin(1e-12));
  CHECK(res.worst_load_share == Approx(1).margin(0.05));
  CHECK(res.reached);
  for (double q : tr.qpos) REQUIRE(std::isfinite(q));
  CHECK(after >= res.zmp_margin_target_m - 1e-3);
  CHECK(res.zmp_margin_target_m > 0.01);
}

TEST_CASE("A sway too big for the feet is danced smaller until the ZMP fits", "[retarget][balance]") {
  const Mini r;
  JointTrajectory tr = sway(r, 3, 0.04, 1.5);
  const BalanceFilterResult res = balance_filter(r.model(), tr, BalanceFilterOptions{});
  CHECK(res.amplitude < 1.0);
  CHECK(res.amplitude >= BalanceFilterOptions{}.min_gain);  // planted: the least share kept per frame
  CHECK(res.reached);
  CHECK(res.max_shift_m <= 0.5 * 0.048 + 1e-9);  // half the inner radius of ginga_mini's feet
}

namespace {
// The sway with the left shoulder swinging 0.6 rad at 1.5 Hz; its joint's qpos address.
// The whole trajectory scaled by one gain.
void scale_uniformly(const mjModel* m, JointTrajectory& tr, double k, const FootTrack* steps = nullptr,
                     const ArmsAndHead* arms_and_head = nullptr) {
  scale_amplitude(m, tr, std::vector<double>(static_cast<size_t>(tr.frames), k), steps, arms_and_head);
}

std::pair<JointTrajectory, int> sway_and_swing(const Mini& r, double seconds, double amplitude, double hz) {
  JointTrajectory tr = sway(r, seconds, amplitude, hz);
  const int shoulder = r.m->jnt_qposadr[mj_name2id(r.m.get(), mjOBJ_JOINT, "l_shoulder_pitch")];
  for (int f = 0; f < tr.frames; ++f)
    tr.qpos[static_cast<size_t>(f * r.m->nq + shoulder)] += 0.6 * std::sin(2 * M_PI * 1.5 * f / tr.rate_hz);
  fill_derivatives(r.m.get(), tr);
  return {tr, shoulder};
}

double swing_of(const JointTrajectory& tr, int nq, int qpos) {
  double mean = 0, peak = 0;
  for (int f = 0; f < tr.frames; ++f) mean += tr.qpos[static_cast<size_t>(f * nq + qpos)] / tr.frames;
  for (int f = 0; f < tr.frames; ++f)
    peak = std::max(peak, std::abs(tr.qpos[static_cast<size_t>(f * nq + qpos)] - mean));
  return peak;
}
}  // namespace

TEST_CASE("Planted, the amplitude ladder scales the arms' swing with the body's sway", "[retarget][balance]") {
  const Mini r;
  auto [tr, shoulder] = sway_and_swing(r, 3, 0.04, 1.5);
  const JointTrajectory danced = tr;
  const BalanceFilterResult res = balance_filter(r.model(), tr, BalanceFilterOptions{});
  REQUIRE(res.amplitude < 0.9);
  const int pelvis_y = r.m->jnt_qposadr[r.mo.free_joint] + 1;
  CHECK(swing_of(tr, r.m->nq, pelvis_y) < 0.9 * swing_of(danced, r.m->nq, pelvis_y));
  CHECK(swing_of(tr, r.m->nq, shoulder) < 0.9 * swing_of(danced, r.m->nq, shoulder));
}

TEST_CASE("Stepping's scaling leaves the arms and the head as danced, or scales them by their own gain",
          "[retarget][balance]") {
  const Mini r;
  auto [tr, shoulder] = sway_and_swing(r, 2, 0.01, 1.0);
  FootTrack still(static_cast<size_t>(tr.frames));
  for (auto& feet : still)
    for (size_t side = 0; side < 2; ++side)
      feet[side].footprint.at = r.mo.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>();
  const ArmsAndHead apart = arms_and_head_apart(r.mo, true);
  REQUIRE(arms_and_head_apart(r.mo, false).qpos.empty());  // planted: scaled with the body
  JointTrajectory kept = tr, own = tr, whole = tr, arms = tr;
  scale_uniformly(r.m.get(), kept, 0.5, &still, &apart);
  const ArmsAndHead at_08{apart.qpos, std::vector<double>(static_cast<size_t>(tr.frames), 0.8)};
  scale_uniformly(r.m.get(), own, 0.5, &still, &at_08);
  scale_uniformly(r.m.get(), whole, 0.5, &still);
  scale_uniformly(r.m.get(), arms, 0.8, &still);
  for (int f = 0; f < tr.frames; ++f) {
    const size_t at = static_cast<size_t>(f * r.m->nq);
    for (int c = 0; c < r.m->nq; ++c) {
      const size_t i = at + static_cast<size_t>(c);
      const bool arm = std::binary_search(apart.qpos.begin(), apart.qpos.end(), c);
      REQUIRE(kept.qpos[i] == (arm ? tr.qpos[i] : whole.qpos[i]));                       // as danced / as the body's
      REQUIRE(own.qpos[i] == Approx(arm ? arms.qpos[i] : whole.qpos[i]).margin(1e-12));  // x 0.8 / x 0.5
    }
  }
  CHECK(swing_of(kept, r.m->nq, shoulder) == Approx(0.6).epsilon(0.01));
}

namespace {
// The stand pose turned about the vertical through the pelvis by yaw(t).
JointTrajectory turned(const Mini& r, double seconds, const std::function<double(double)>& yaw) {
  JointTrajectory tr;
  tr.rate_hz = 500;
  tr.frames = static_cast<int>(seconds * tr.rate_hz) + 1;
  const int qa = r.m->jnt_qposadr[r.mo.free_joint] + 3;
  for (int f = 0; f < tr.frames; ++f) {
    std::vector<double> q = r.mo.stand_qpos;
    const Eigen::Quaterniond o = Eigen::Quaterniond(Eigen::AngleAxisd(yaw(f / tr.rate_hz), Vec3::UnitZ())) *
                                 Eigen::Quaterniond(q[qa], q[qa + 1], q[qa + 2], q[qa + 3]);
    q[qa] = o.w(), q[qa + 1] = o.x(), q[qa + 2] = o.y(), q[qa + 3] = o.z();
    tr.qpos.insert(tr.qpos.end(), q.begin(), q.end());
  }
  fill_derivatives(r.m.get(), tr);
  return tr;
}
}  // namespace

TEST_CASE("The soles' friction a turn uses: its yaw moment over the torsional radius, against mu m g",
          "[retarget][balance]") {
  const Mini r;
  // The whole robot starting to turn at 4 rad/s^2 (still at t = 0.1 s: no
  // centripetal force yet).
  const double alpha = 4;
  const JointTrajectory tr = turned(r, 0.2, [&](double t) { return 0.5 * alpha * (t - 0.1) * (t - 0.1); });
  const int f = 50;
  const auto use = friction_use(r.model(), tr, 0.5);
  // Independently: the whole body's yaw inertia about the vertical through
  // the pelvis, the tangential force m alpha r of its COM, the ZMP where
  // the COM stands (between the feet), and the torsional radius about it:
  // at most the mean distance of both soles' area to it (both pressed all
  // over), at least one sole's own about its centre (a fine grid).
  DataPtr d = make_data(r.m.get());
  mju_copy(d->qpos, &tr.qpos[static_cast<size_t>(f * r.m->nq)], r.m->nq);
  mj_kinematics(r.m.get(), d.get());
  mj_comPos(r.m.get(), d.get());
  const int root = r.mo.root_body;
  const Vec3 o(d->xpos[3 * root], d->xpos[3 * root + 1], d->xpos[3 * root + 2]);
  double inertia = 0, mass = 0;
  for (int b = 1; b < r.m->nbody; ++b) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rot(d->ximat + 9 * b);
    const Vec3 i(r.m->body_inertia[3 * b], r.m->body_inertia[3 * b + 1], r.m->body_inertia[3 * b + 2]);
    const Vec3 at = Vec3(d->xipos[3 * b], d->xipos[3 * b + 1], d->xipos[3 * b + 2]) - o;
    inertia += (rot * i.asDiagonal() * rot.transpose())(2, 2) + r.m->body_mass[b] * at.head<2>().squaredNorm();
    mass += r.m->body_mass[b];
  }
  const Eigen::Vector2d com(d->subtree_com[3 * root], d->subtree_com[3 * root + 1]);
  const double force = mass * alpha * (com - o.head<2>()).norm();
  const auto soles = foot_soles(r.model());
  double both = 0, own = 0;
  int count = 0;
  for (const auto& sole : soles) {
    Eigen::Vector2d lo = sole.hull.front(), hi = lo;
    for (const auto& c : sole.hull) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
    for (int i = 0; i < 200; ++i)
      for (int j = 0; j < 200; ++j) {
        const Eigen::Vector2d p =
            lo + Eigen::Vector2d((i + 0.5) / 200 * (hi - lo).x(), (j + 0.5) / 200 * (hi - lo).y());
        if (polygon_margin(sole.hull, p) < 0) continue;
        both += (p - com).norm(), own += (p - sole.centre).norm(), ++count;
      }
  }
  both /= count, own /= count;
  REQUIRE(own > 0.01);
  REQUIRE(both > 1.5 * own);
  // About the ZMP (the COM's vertical) the yaw moment is the one about the
  // pelvis's vertical less the tangential force's: I_com alpha.
  const double i_com = inertia - mass * (com - o.head<2>()).squaredNorm(), mu = 0.5 * r.m->geom_friction[0];
  const double u = use[static_cast<size_t>(f)];
  CHECK(u >= (force + i_com * alpha / both) / (mu * mass * 9.81));
  CHECK(u <= (force + i_com * alpha / own) / (mu * mass * 9.81));
  // Twice the turn's acceleration, twice the share (the force and moment
  // scale with it).
  const JointTrajectory faster = turned(r, 0.2, [&](double t) { return alpha * (t - 0.1) * (t - 0.1); });
  CHECK(friction_use(r.model(), faster, 0.5)[static_cast<size_t>(f)] == Approx(2 * u).epsilon(1e-3));
  // Standing still uses none of it.
  const JointTrajectory still = turned(r, 0.2, [](double) { return 0.0; });
  CHECK(friction_use(r.model(), still, 0.5)[50] == Approx(0).margin(1e-6));
  // Stepping: the same turn on a foot track whose one stance sole, the
  // left, is centred under the COM (the right in the air): one sole's own
  // torsional radius carries the moment.
  FootTrack track(static_cast<size_t>(tr.frames));
  const Eigen::Vector2d ankle = r.mo.stand_landmarks[tga::kLeftAnkle].head<2>();
  for (auto& feet : track) {
    feet[0].footprint.at = ankle + (com - soles[0].centre);
    feet[1].stance = false;
  }
  CHECK(friction_use(r.model(), tr, 0.5, &track)[static_cast<size_t>(f)] ==
        Approx((force + i_com * alpha / own) / (mu * mass * 9.81)).epsilon(0.02));
}

TEST_CASE("A twist the soles' friction cannot hold is danced smaller there only", "[retarget][balance]") {
  const Mini r;
  // 6 s: the pelvis twisting +-0.1 rad at 1.5 Hz from 2.5 to 3.5 s, feet planted.
  JointTrajectory tr =
      turned(r, 6, [](double t) { return t > 2.5 && t < 3.5 ? 0.1 * std::sin(2 * M_PI * 1.5 * (t - 2.5)) : 0.0; });
  plant_feet(r.model(), tr);
  const BalanceFilterResult res = balance_filter(r.model(), tr, BalanceFilterOptions{});
  REQUIRE(res.friction_use_before > 1.5);  // the case is real: the feet would turn on the floor
  CAPTURE(res.amplitude, res.mean_amplitude, res.friction_use_before, res.passes);
  CHECK(res.friction_use_after <= 1);
  CHECK(res.reached);
  REQUIRE(res.gain.size() == static_cast<size_t>(tr.frames));
  CHECK(res.amplitude < 1);
  CHECK(res.amplitude >= BalanceFilterOptions{}.min_gain);
  // A gain per frame: the dance away from the twist is kept whole.
  CHECK(res.gain[static_cast<size_t>(0.5 * tr.rate_hz)] == 1);
  CHECK(res.gain[static_cast<size_t>(5.5 * tr.rate_hz)] == 1);
  CHECK(res.mean_amplitude > res.amplitude);
  const auto use = friction_use(r.model(), tr, BalanceFilterOptions{}.friction_share);
  CHECK(*std::max_element(use.begin(), use.end()) == Approx(res.friction_use_after));
}

TEST_CASE("Soles without friction are refused, naming the robot: the turn's bound would freeze every turn",
          "[retarget][balance]") {
  const Mini r;
  CHECK(turn_acceleration_limit(r.model(), 0.5) > 0);
  const ModelPtr slippery(mj_copyModel(nullptr, r.m.get()));
  for (int g = 0; g < slippery->ngeom; ++g) slippery->geom_friction[3 * g] = 0;
  const RobotModel model{slippery.get(), r.mo, r.map};
  CHECK_THROWS_AS(turn_acceleration_limit(model, 0.5), tga::InputError);
  CHECK_THROWS_WITH(turn_acceleration_limit(model, 0.5),
                    Catch::Contains("ginga_mini.xml") && Catch::Contains("has no sliding friction"));
}

TEST_CASE("The amplitude ladder's options are checked: each rung must step down", "[retarget][balance]") {
  const Mini r;
  JointTrajectory tr = sway(r, 0.5, 0.001, 1);
  const auto refused = [&](const std::function<void(BalanceFilterOptions&)>& set) {
    BalanceFilterOptions opt;
    set(opt);
    JointTrajectory t = tr;
    CHECK_THROWS_AS(balance_filter(r.model(), t, opt), std::invalid_argument);
  };
  refused([](BalanceFilterOptions& o) { o.max_step_down = 0.9; });  // over amplitude_step 0.8
  refused([](BalanceFilterOptions& o) { o.max_step_down = 0; });
  refused([](BalanceFilterOptions& o) { o.amplitude_step = 1, o.max_step_down = 0.5; });
  refused([](BalanceFilterOptions& o) { o.min_gain = 0; });
  refused([](BalanceFilterOptions& o) { o.min_gain = 1.5; });
  refused([](BalanceFilterOptions& o) { o.friction_share = 0; });
  BalanceFilterOptions equal;  // a rung of exactly the predicted share is fine
  equal.max_step_down = equal.amplitude_step;
  CHECK_NOTHROW(balance_filter(r.model(), tr, equal));
}

TEST_CASE("The planted amplitude ladder stops at its cap of rungs and says so", "[retarget][balance]") {
  const Mini r;
  JointTrajectory tr = sway(r, 3, 0.04, 1.5);  // too big for the feet: it takes x 0.8 rungs to fit
  BalanceFilterOptions opt;
  opt.amplitude_step = opt.max_step_down = 0.999;  // 0.1 % a rung: it fits near x 0.9, about 110 rungs down
  opt.min_gain = 0.05;
  const BalanceFilterResult res = balance_filter(r.model(), tr, opt);
  // kMaxRungs dances tried: the gain lowered by 0.1 % at most each time, 23 times.
  CHECK(res.amplitude >= std::pow(0.999, kMaxRungs - 1) - 1e-9);
  CHECK(res.amplitude < 0.999);
  REQUIRE(res.gain.size() == static_cast<size_t>(tr.frames));
  CHECK(*std::min_element(res.gain.begin(), res.gain.end()) == res.amplitude);  // the gain danced, not the next
  CHECK(std::any_of(tr.scaled.begin(), tr.scaled.end(), [](const std::string& s) {
    return s.find("stopped at its cap of 24 rungs") != std::string::npos;
  }));
}

TEST_CASE("Fading in and out starts and ends at rest and keeps the middle", "[retarget][balance]") {
  const Mini r;
  JointTrajectory tr = sway(r, 4, 0.01, 1.0);
  const JointTrajectory original = tr;
  fade_in_out(r.m.get(), tr, 1.0);
  const int nq = r.m->nq, nv = r.m->nv, mid = tr.frames / 2;
  for (int c = 0; c < nq; ++c) {
    CHECK(tr.qpos[static_cast<size_t>(c)] == Approx(original.qpos[static_cast<size_t>(c)]).margin(1e-12));
    CHECK(tr.qpos[static_cast<size_t>(mid * nq + c)] ==
          Approx(original.qpos[static_cast<size_t>(mid * nq + c)]).margin(1e-12));
  }
  for (int c = 0; c < nv; ++c) {
    CHECK(std::abs(tr.qvel[static_cast<size_t>(c)]) < 1e-3);
    CHECK(std::abs(tr.qvel[static_cast<size_t>((tr.frames - 1) * nv + c)]) < 1e-3);
  }
}

TEST_CASE("Feed-forward torques of a still pose hold it: gravity at the knees", "[retarget][balance]") {
  const Mini r;
  const JointTrajectory tr = sway(r, 0.1, 0.0, 1.0);
  const auto tau = feedforward_torques(r.model(), tr);
  REQUIRE(tau.size() == static_cast<size_t>(tr.frames * r.m->nu));
  // Symmetric stance: each leg carries half the weight; the knees bend, so
  // they need a torque, the same on both sides; the arms hang: none.
  const int lk = mj_name2id(r.m.get(), mjOBJ_ACTUATOR, "l_knee"), rk = mj_name2id(r.m.get(), mjOBJ_ACTUATOR, "r_knee");
  const int le = mj_name2id(r.m.get(), mjOBJ_ACTUATOR, "l_elbow");
  const size_t f = 5 * static_cast<size_t>(r.m->nu);
  CHECK(std::abs(tau[f + static_cast<size_t>(lk)]) > 0.01);
  CHECK(tau[f + static_cast<size_t>(lk)] == Approx(tau[f + static_cast<size_t>(rk)]).epsilon(0.05));
  CHECK(std::abs(tau[f + static_cast<size_t>(le)]) < 1e-3);
}

namespace {
// A block on a free joint with a hinged arm, swaying sideways on a z = 0
// floor, optionally tied by a spring-damper tendon to the world.
ModelPtr tied_block(const std::string& name, const std::string& tendon) {
  const auto path =
      std::filesystem::temp_directory_path() / ("ginga-test-" + name + "-" + std::to_string(::getpid()) + ".xml");
  std::ofstream(path)
      << "<mujoco><worldbody><site name=\"anchor\" pos=\"0 1 0.5\"/>\n"
         "<body name=\"block\" pos=\"0 0 0.5\"><freejoint/><geom type=\"box\" size=\".1 .1 .1\"/>\n"
         "<site name=\"side\" pos=\"0 .1 0\"/><site name=\"top\" pos=\"0 0 .1\"/>\n"
         "<body name=\"arm\" pos=\"0 0 .1\"><joint name=\"elbow\" axis=\"1 0 0\"/>\n"
         "<geom type=\"capsule\" fromto=\"0 0 0 0 0 .3\" size=\".02\"/><site name=\"hand\" pos=\"0 0 .3\"/>"
         "</body></body></worldbody>\n<tendon>"
      << tendon << "</tendon></mujoco>\n";
  ModelPtr m = load_model(path.string());
  std::filesystem::remove(path);
  return m;
}
// qpos, qvel, qacc of the block at y = a sin(w t), the arm swinging.
JointTrajectory block_sway(const mjModel* m) {
  JointTrajectory tr;
  tr.rate_hz = 100;
  tr.frames = 100;
  const double a = 0.05, w = 2 * M_PI * 1.5;
  for (int f = 0; f < tr.frames; ++f) {
    const double t = f / tr.rate_hz, s = std::sin(w * t), c = std::cos(w * t);
    const std::vector<double> q = {0, a * s, 0.5, 1, 0, 0, 0, 0.3 * s}, v = {0, a * w * c, 0, 0, 0, 0, 0.3 * w * c},
                              acc = {0, -a * w * w * s, 0, 0, 0, 0, -0.3 * w * w * s};
    REQUIRE(static_cast<int>(q.size()) == m->nq);
    tr.qpos.insert(tr.qpos.end(), q.begin(), q.end());
    tr.qvel.insert(tr.qvel.end(), v.begin(), v.end());
    tr.qacc.insert(tr.qacc.end(), acc.begin(), acc.end());
  }
  return tr;
}
double largest_gap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  double worst = 0;
  for (size_t f = 0; f < a.size(); ++f) worst = std::max(worst, (a[f] - b[f]).norm());
  return worst;
}
}  // namespace

TEST_CASE("A spring tendon from the world to the robot sends the ZMP through mj_inverse", "[retarget][balance]") {
  const std::string to_world =
      "<spatial stiffness=\"40\" damping=\"3\" springlength=\"0.2\"><site site=\"anchor\"/><site "
      "site=\"side\"/></spatial>";
  const ModelPtr tied = tied_block("tied", to_world);
  const int fj = free_joint_of(tied.get());
  CHECK_FALSE(newton_euler_suffices(tied.get(), fj));
  const JointTrajectory tr = block_sway(tied.get());
  // mj_inverse's ZMP, forced by a vanishing armature on the base (the same physics).
  ModelPtr forced(mj_copyModel(nullptr, tied.get()));
  forced->dof_armature[forced->jnt_dofadr[fj]] = 1e-300;
  const auto zmp = zero_moment_points(tied.get(), tr, 0), inverse = zero_moment_points(forced.get(), tr, 0);
  CHECK(largest_gap(zmp, inverse) < 1e-9);
  // The tendon does move the ZMP (the case is not vacuous): without it, centimetres away.
  const ModelPtr free = tied_block("free", "");
  REQUIRE(newton_euler_suffices(free.get(), fj));
  CHECK(largest_gap(zmp, zero_moment_points(free.get(), tr, 0)) > 0.01);
  // A tendon inside the robot (block to arm) is an internal force: Newton-Euler still suffices, and agrees.
  const ModelPtr inner = tied_block("inner",
                                    "<spatial stiffness=\"40\" damping=\"3\" springlength=\"0.1\"><site "
                                    "site=\"top\"/><site site=\"hand\"/></spatial>");
  REQUIRE(newton_euler_suffices(inner.get(), fj));
  ModelPtr inner_forced(mj_copyModel(nullptr, inner.get()));
  inner_forced->dof_armature[inner_forced->jnt_dofadr[fj]] = 1e-300;
  CHECK(largest_gap(zero_moment_points(inner.get(), tr, 0), zero_moment_points(inner_forced.get(), tr, 0)) < 1e-9);
}

namespace {
// A schedule for the mini robot standing where it stands over `seconds`,
// one foot (0 left, 1 right) lifted and put back over [lift_s, land_s] if lift_s < land_s.
ContactSchedule stamp(const Mini& r, double seconds, double lift_s, double land_s, size_t lifted = 0) {
  ContactSchedule c;
  for (size_t side = 0; side < 2; ++side) {
    Stance s;
    s.end_s = seconds;
    s.footprint.at = r.mo.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>();
    c.feet[side].push_back(s);
  }
  if (lift_s < land_s) {
    Stance after = c.feet[lifted][0];
    c.feet[lifted][0].end_s = lift_s, after.start_s = land_s;
    c.feet[lifted].push_back(after);
  }
  return c;
}
}  // namespace

TEST_CASE("Stepping: a hop the floor cannot carry is softened until it carries a share of the weight",
          "[retarget][balance]") {
  // The pelvis rises 30 mm and drops back (Gaussian, sigma 0.045 s): at the
  // top its acceleration is -A / sigma^2 = -15 m/s^2, the floor carries nothing.
  const Mini r;
  JointTrajectory tr = sway(r, 2.0, 0.0, 1.0);
  const int qz = r.m->jnt_qposadr[r.mo.free_joint] + 2, nq = r.m->nq;
  for (int f = 0; f < tr.frames; ++f) {
    const double u = (f / tr.rate_hz - 1.0) / 0.045;
    tr.qpos[static_cast<size_t>(f * nq + qz)] += -0.02 + 0.03 * std::exp(-0.5 * u * u);
  }
  const ContactSchedule c = stamp(r, 2.0, 0, 0);
  const FootTrack track = foot_track(c, tr, 0.015, 0);
  plant_feet(r.model(), tr, &track);
  int undefined = 0;
  for (const auto& p : zero_moment_points(r.m.get(), tr, floor_of(r))) undefined += !p.allFinite();
  REQUIRE(undefined > 0);
  const BalanceFilterResult res = balance_filter(r.model(), tr, BalanceFilterOptions{}, &track);
  CHECK(res.hops_left_s == 0);
  CHECK(res.zmp_undefined_s == 0);
  CHECK(res.reached);
  for (const auto& p : zero_moment_points(r.m.get(), tr, floor_of(r))) REQUIRE(p.allFinite());
  // Still a rise, lower: the height's peak kept in part.
  CHECK(tr.qpos[static_cast<size_t>(200 * nq + qz)] > tr.qpos[static_cast<size_t>(100 * nq + qz)] + 0.002);
}

namespace {
// ginga_mini standing, the pelvis 20 mm low, for `seconds` at 200 Hz,
// nothing else moving: the weight shift is the filter's to make. The legs
// start bent (the IK from a straight knee is at a singularity, where
// lowering the pelvis has no gradient and the feet end 20 mm under their
// targets).
JointTrajectory stand(const Mini& r, double seconds) {
  JointTrajectory tr;
  tr.rate_hz = 200;
  tr.frames = static_cast<int>(std::lround(seconds * tr.rate_hz)) + 1;
  const std::vector<double> q = r.bent_stand();
  for (int f = 0; f < tr.frames; ++f) tr.qpos.insert(tr.qpos.end(), q.begin(), q.end());
  return tr;
}
}  // namespace

TEST_CASE("Stepping: standing on the left foot with the right lifted, the ZMP stays inside the stance sole",
          "[retarget][balance][steps]") {
  // Stand 1 s, the right foot up 30 mm for 0.5 s, stand 1.5 s.
  const Mini r;
  const double seconds = 3, lift_s = 1, land_s = 1.5, lift_m = 0.03;
  JointTrajectory tr = stand(r, seconds);
  const FootTrack track = foot_track(stamp(r, seconds, lift_s, land_s, 1), tr, lift_m, 0);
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
  one_pass.passes = 1, one_pass.amplitude_ladder = false;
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

TEST_CASE("Stepping: the amplitude scales the pelvis's sway about the feet's travel and keeps the travel",
          "[retarget][balance]") {
  const Mini r;
  JointTrajectory tr = sway(r, 2, 0.01, 1.0);  // 10 mm sideways at 1 Hz
  const int qa = r.m->jnt_qposadr[r.mo.free_joint];
  FootTrack travelling(static_cast<size_t>(tr.frames)), still(static_cast<size_t>(tr.frames));
  for (int f = 0; f < tr.frames; ++f) {
    const double x = 0.1 * f / tr.rate_hz;  // both feet and the pelvis travel 0.1 m/s forward
    tr.qpos[static_cast<size_t>(f * r.m->nq + qa)] += x;
    for (size_t side = 0; side < 2; ++side) {
      const Eigen::Vector2d ankle = r.mo.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>();
      still[static_cast<size_t>(f)][side].footprint.at = ankle;
      travelling[static_cast<size_t>(f)][side].footprint.at = ankle + Eigen::Vector2d(x, 0);
    }
  }
  const JointTrajectory original = tr;
  scale_uniformly(r.m.get(), tr, 0.5, &travelling);
  double mean_y = 0;
  for (int f = 0; f < tr.frames; ++f) mean_y += original.qpos[static_cast<size_t>(f * r.m->nq + qa + 1)] / tr.frames;
  for (int f = 0; f < tr.frames; f += 7) {
    const size_t at = static_cast<size_t>(f * r.m->nq + qa);
    CHECK(tr.qpos[at] == Approx(original.qpos[at]).margin(1e-12));                                    // the travel kept
    CHECK(tr.qpos[at + 1] == Approx(mean_y + 0.5 * (original.qpos[at + 1] - mean_y)).margin(1e-12));  // sway halved
  }
  // With the feet still, the pelvis is scaled about its mean, as planted.
  JointTrajectory about_still = original, about_mean = original;
  scale_uniformly(r.m.get(), about_still, 0.5, &still);
  scale_uniformly(r.m.get(), about_mean, 0.5);
  double worst = 0;
  for (size_t i = 0; i < about_mean.qpos.size(); ++i)
    worst = std::max(worst, std::abs(about_still.qpos[i] - about_mean.qpos[i]));
  CHECK(worst < 1e-12);
}

TEST_CASE("Stepping: the amplitude scales the pelvis's twist about the feet's turn and keeps the turn",
          "[retarget][balance]") {
  // The feet turn 1 rad over 2 s and the pelvis with them, twisting 0.2 rad
  // at 1 Hz about them: halved, the twist about its mean is halved and the
  // turn kept (scaled about the dance's mean facing instead, the pelvis
  // would turn half as far as its feet and leave the hips' reach).
  const Mini r;
  JointTrajectory tr = sway(r, 2, 0.0, 1.0);
  const int qa = r.m->jnt_qposadr[r.mo.free_joint] + 3;
  const auto turn = [](double t) { return 0.5 * t; };
  const auto twist = [](double t) { return 0.2 * std::sin(2 * M_PI * t); };
  FootTrack turning(static_cast<size_t>(tr.frames));
  for (int f = 0; f < tr.frames; ++f) {
    const double t = f / tr.rate_hz;
    double* w = &tr.qpos[static_cast<size_t>(f * r.m->nq + qa)];
    const Eigen::Quaterniond q(Eigen::AngleAxisd(turn(t) + twist(t), Vec3::UnitZ()));
    w[0] = q.w(), w[1] = q.x(), w[2] = q.y(), w[3] = q.z();
    for (size_t side = 0; side < 2; ++side) turning[static_cast<size_t>(f)][side].footprint.yaw_rad = turn(t);
  }
  double mean_twist = 0;
  for (int f = 0; f < tr.frames; ++f) mean_twist += twist(f / tr.rate_hz) / tr.frames;
  scale_uniformly(r.m.get(), tr, 0.5, &turning);
  for (int f = 0; f < tr.frames; f += 7) {
    const double t = f / tr.rate_hz;
    const double* w = &tr.qpos[static_cast<size_t>(f * r.m->nq + qa)];
    const Eigen::Matrix3d o = Eigen::Quaterniond(w[0], w[1], w[2], w[3]).toRotationMatrix();
    const double want = turn(t) + mean_twist + 0.5 * (twist(t) - mean_twist);
    CHECK(std::remainder(std::atan2(o(1, 0), o(0, 0)) - want, 2 * M_PI) == Approx(0).margin(1e-9));
    CHECK(o(2, 2) == Approx(1).margin(1e-9));  // no tilt made
  }
}

TEST_CASE("Stepping: a step the leg reaches only straight lowers the pelvis, the knee keeps its bend",
          "[retarget][balance][steps]") {
  // The right foot steps 0.1 m forward over [1, 1.5] s, the pelvis held
  // where it stands 20 mm low: hip to ankle sqrt(0.2^2 + 0.1^2) = 0.224 m,
  // beyond the 0.22 m straight leg. Lowered to the reach of a knee bent
  // 0.4 rad, 0.22 cos(0.2) = 0.2156 m, the leg lands with that bend instead
  // of snapping straight at the knee's range end (docs/method.md (21h)).
  const Mini r;
  const double seconds = 2.5, stride_m = 0.1;
  JointTrajectory tr = stand(r, seconds);
  ContactSchedule c = stamp(r, seconds, 1.0, 1.5, 1);
  c.feet[1][1].footprint.at.x() += stride_m;
  const FootTrack track = foot_track(c, tr, 0.018, 0);
  plant_feet(r.model(), tr, &track);
  const int nq = r.m->nq, nv = r.m->nv;
  const int knee = r.m->jnt_qposadr[mj_name2id(r.m.get(), mjOBJ_JOINT, "r_knee")],
            knee_dof = r.m->jnt_dofadr[mj_name2id(r.m.get(), mjOBJ_JOINT, "r_knee")];
  Configuration config(r.model());
  const double reach = 0.22 * std::cos(0.2);
  double least_bend = INFINITY, worst_reach = 0, worst_foot = 0, peak_acc = 0;
  for (int f = 0; f < tr.frames; ++f) {
    config.update(&tr.qpos[static_cast<size_t>(f * nq)]);
    least_bend = std::min(least_bend, tr.qpos[static_cast<size_t>(f * nq + knee)]);
    worst_reach = std::max(worst_reach, (config.landmark(tga::kRightHip) - config.landmark(tga::kRightAnkle)).norm());
    const FootPose& p = track[static_cast<size_t>(f)][1];
    const Vec3 target(p.footprint.at.x(), p.footprint.at.y(), r.mo.stand_landmarks[tga::kRightAnkle].z() + p.lift_m);
    worst_foot = std::max(worst_foot, (config.landmark(tga::kRightAnkle) - target).norm());
    peak_acc = std::max(peak_acc, std::abs(tr.qacc[static_cast<size_t>(f * nv + knee_dof)]));
  }
  CHECK(worst_reach <= reach + 1e-3);
  CHECK(least_bend >= 0.4 - 0.05);
  CHECK(worst_foot < 1e-3);  // the foot lands where the step puts it
  // Snapping straight, the knee stops at its range end within a few frames:
  // 708 rad/s^2 (the foot 4 mm short); bent, 70.
  CHECK(peak_acc < 150);  // rad/s^2
}

TEST_CASE("Stepping: the pelvis lowered for a step stops at its lowest without a jump in its speed",
          "[retarget][balance][steps]") {
  // The pelvis 40 mm over its lowest until 1.15 s, then within 0.3 s down to
  // 2 mm over it; the right foot steps 0.12 m forward over [0.6, 1.1] s,
  // which the leg reaches only with the pelvis lowered. The drop's
  // envelope, eased over the cart-table's time constant, reaches into the
  // low frames after 1.2 s: there it must stop at the lowest smoothly, not
  // flat against it and off again at a kink, and the step keep its reach.
  const Mini r;
  const double seconds = 2.5;
  JointTrajectory tr = stand(r, seconds);
  const int nq = r.m->nq, nv = r.m->nv, qz = r.m->jnt_qposadr[r.mo.free_joint] + 2;
  const double legs = r.mo.segment_lengths[tga::kLeftKnee] + r.mo.segment_lengths[tga::kLeftAnkle];
  const double lowest = r.mo.stand_qpos[static_cast<size_t>(qz)] - RetargetOptions{}.max_pelvis_drop * legs;
  for (int f = 0; f < tr.frames; ++f) {
    const double u = std::clamp((f / tr.rate_hz - 1.15) / 0.3, 0.0, 1.0);
    tr.qpos[static_cast<size_t>(f * nq + qz)] = lowest + 0.04 - 0.038 * u * u * u * (10 - 15 * u + 6 * u * u);
  }
  ContactSchedule c = stamp(r, seconds, 0.6, 1.1, 1);
  c.feet[1][1].footprint.at.x() += 0.12;
  const FootTrack track = foot_track(c, tr, 0.018, 0);
  const JointTrajectory danced = tr;
  plant_feet(r.model(), tr, &track);
  const int vz = r.m->jnt_dofadr[r.mo.free_joint] + 2;
  Configuration config(r.model());
  double least_z = INFINITY, peak_acc = 0, rise = -INFINITY, worst_reach = 0;
  for (int f = 0; f < tr.frames; ++f) {
    const size_t z = static_cast<size_t>(f * nq + qz);
    config.update(&tr.qpos[z - 2]);
    worst_reach = std::max(worst_reach, (config.landmark(tga::kRightHip) - config.landmark(tga::kRightAnkle)).norm());
    least_z = std::min(least_z, tr.qpos[z]);
    rise = std::max(rise, tr.qpos[z] - danced.qpos[z]);
    peak_acc = std::max(peak_acc, std::abs(tr.qacc[static_cast<size_t>(f * nv + vz)]));
  }
  // Where the step's reach and the lowest both bind, the lowest gives (0.9
  // mm), not the reach nor the pelvis's speed.
  CHECK(least_z >= lowest - 2e-3);
  CHECK(rise <= 1e-9);                                // lowered, never raised over the dance's own height
  CHECK(worst_reach <= 0.22 * std::cos(0.2) + 1e-3);  // the knee bent 0.4 rad at the step's reach
  // The descent's own 2.4 m/s^2; clamped flat at the lowest and let go, 6.0.
  CHECK(peak_acc < 3);  // m/s^2
}

TEST_CASE("Stepping: the pelvis is scaled about the cart-table COM path over the stance foot, not between the feet",
          "[retarget][balance][steps]") {
  // Stand 1 s, the right foot up for 0.5 s, stand 1.5 s: the support is the
  // feet's midpoint, then the left ankle, then the midpoint again. The COM
  // path whose cart-table ZMP is that pulse of height h on [t1, t2] is,
  // analytically (T = sqrt(z_c / g)), mid + h P(t) with
  //   P = 1 - (e^-(t - t1)/T + e^-(t2 - t)/T) / 2        inside,
  //   P = (e^-|t - t1|/T - e^-|t - t2|/T) / 2 sign       outside.
  const Mini r;
  const double seconds = 3, t1 = 1, t2 = 1.5;
  JointTrajectory tr = stand(r, seconds);
  const FootTrack track = foot_track(stamp(r, seconds, t1, t2, 1), tr, 0.03, 0);
  const Eigen::Vector2d left = r.mo.stand_landmarks[tga::kLeftAnkle].head<2>(),
                        mid = 0.5 * (left + r.mo.stand_landmarks[tga::kRightAnkle].head<2>()), h = left - mid;
  REQUIRE(h.norm() > 0.02);
  Configuration config(r.model());
  const double floor_z = lowest_geom_z(r.m.get(), config.data(), tr.qpos.data());  // and its kinematics
  mj_comPos(r.m.get(), config.data());
  const double T = std::sqrt((config.data()->subtree_com[3 * r.mo.root_body + 2] - floor_z) / 9.81);
  REQUIRE(T > 0.05);
  const auto pulse = [&](double t) {
    const double a = std::exp(-std::abs(t - t1) / T), b = std::exp(-std::abs(t - t2) / T);
    return t >= t1 && t <= t2 ? 1 - 0.5 * (a + b) : 0.5 * (a - b) * (t < t1 ? 1 : -1);
  };
  const std::vector<Eigen::Vector2d> c = support_path(r.m.get(), track, tr);
  REQUIRE(c.size() == static_cast<size_t>(tr.frames));
  double worst = 0;
  for (int f = 0; f < tr.frames; ++f)
    worst = std::max(worst, (c[static_cast<size_t>(f)] - (mid + pulse(f / tr.rate_hz) * h)).norm());
  CHECK(worst < 0.01 * h.norm());
  // Scaled to nothing, the pelvis follows that path (its mean offset from it
  // kept): halfway through the single support it stands over the left foot
  // by 1 - e^(-0.25 s / T) of the way from the feet's midpoint.
  const RootPath still = root_path(r.m.get(), tr);
  pelvis_about_feet(r.m.get(), still, std::vector<double>(static_cast<size_t>(tr.frames), 0.0), track, tr);
  const RootPath moved = root_path(r.m.get(), tr);
  const size_t at = static_cast<size_t>(std::lround(0.5 * (t1 + t2) * tr.rate_hz));
  const double toward_left = (moved.xy[at] - moved.xy[0]).dot(h) / h.squaredNorm();
  CHECK(toward_left == Approx(1 - std::exp(-0.25 / T)).margin(0.01));
}

TEST_CASE("Stepping: a straight travel with both feet down is its own support path", "[retarget][balance][steps]") {
  // Both feet down, moving 0.1 m/s forward and 0.02 m/s left: no
  // acceleration, so the cart-table's COM path is the feet's midpoint itself.
  const Mini r;
  const JointTrajectory tr = stand(r, 2);
  FootTrack track(static_cast<size_t>(tr.frames));
  const Eigen::Vector2d velocity(0.1, 0.02);
  for (int f = 0; f < tr.frames; ++f)
    for (size_t side = 0; side < 2; ++side)
      track[static_cast<size_t>(f)][side].footprint.at =
          r.mo.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>() + velocity * f / tr.rate_hz;
  const std::vector<Eigen::Vector2d> c = support_path(r.m.get(), track, tr);
  double worst = 0;
  for (int f = 0; f < tr.frames; ++f) {
    const auto& feet = track[static_cast<size_t>(f)];
    worst = std::max(worst, (c[static_cast<size_t>(f)] - 0.5 * (feet[0].footprint.at + feet[1].footprint.at)).norm());
  }
  CHECK(worst < 1e-9);
}

TEST_CASE("Stepping, the amplitude ladder scales the body's sway and leaves the arms' swing as danced",
          "[retarget][balance][steps]") {
  const Mini r;
  // A sway the passes alone leave 48 mm outside; at half of it they meet the target.
  auto [tr, shoulder] = sway_and_swing(r, 3, 0.06, 1.5);
  const FootTrack both_down = foot_track(stamp(r, 3, 1, 1), tr, 0.03, 0);  // no lift: both feet in stance
  plant_feet(r.model(), tr, &both_down);
  const JointTrajectory danced = tr;
  const BalanceFilterResult res = balance_filter(r.model(), tr, BalanceFilterOptions{}, &both_down);
  REQUIRE(res.amplitude < 0.9);
  CHECK(res.reached);
  // A gain per frame (here the sway misses everywhere: the same at each).
  REQUIRE(res.gain.size() == static_cast<size_t>(tr.frames));
  CHECK(*std::max_element(res.gain.begin(), res.gain.end()) == Approx(res.amplitude).margin(1e-9));
  const int pelvis_y = r.m->jnt_qposadr[r.mo.free_joint] + 1;
  CHECK(swing_of(tr, r.m->nq, pelvis_y) < 0.9 * swing_of(danced, r.m->nq, pelvis_y));
  for (int f = 0; f < tr.frames; ++f)
    REQUIRE(tr.qpos[static_cast<size_t>(f * r.m->nq + shoulder)] ==
            danced.qpos[static_cast<size_t>(f * r.m->nq + shoulder)]);
}

TEST_CASE("Stepping, a rung of the amplitude ladder that buys no balance is not kept", "[retarget][balance][steps]") {
  // The passes leave the ZMP 3.2 mm out; the first rung, the sway halved
  // where frames miss and eased between, 3.9 mm (the gain's own rate moves
  // the pelvis too).
  const Mini r;
  JointTrajectory tr = sway_and_swing(r, 3, 0.04, 1.5).first;
  const FootTrack both_down = foot_track(stamp(r, 3, 1, 1), tr, 0.03, 0);
  plant_feet(r.model(), tr, &both_down);
  JointTrajectory no_ladder = tr;
  BalanceFilterOptions off;
  off.amplitude_ladder = false;
  const BalanceFilterResult without = balance_filter(r.model(), no_ladder, off, &both_down);
  REQUIRE_FALSE(without.reached);
  const BalanceFilterResult res = balance_filter(r.model(), tr, BalanceFilterOptions{}, &both_down);
  CHECK(res.amplitude == 1);
  CHECK(res.gain.empty());
  CHECK(res.zmp_margin_after_m == without.zmp_margin_after_m);
  CHECK(tr.qpos == no_ladder.qpos);  // the dance as the passes left it at the amplitude asked
}
