#include <catch2/catch.hpp>

#include "retarget/ik.h"
#include "tga/random.h"

using namespace retarget;

namespace {
struct Fixture {
  std::string path = std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/ginga_mini.xml";
  ModelPtr m = load_model(path);
  DataPtr d = make_data(m.get());
  LandmarkMap map = load_landmark_map(std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/tga_map.yaml", m.get());
  Morphology mo = describe_robot(m.get(), map, path);
  Configuration config{RobotModel{m.get(), mo, map}};

  // A random pose inside the limits (a margin off the ends).
  std::vector<double> random_pose(tga::Rng& rng) const {
    std::vector<double> q = mo.stand_qpos;
    for (const auto& j : mo.joints) {
      const double span = j.upper - j.lower;
      q[static_cast<size_t>(j.qpos)] = j.lower + span * (0.1 + 0.8 * rng.uniform());
    }
    return q;
  }
  IkTargets targets_of(const std::vector<double>& q) {
    mju_copy(d->qpos, q.data(), m->nq);
    mj_kinematics(m.get(), d.get());
    IkTargets t;
    for (int j = 0; j < tga::kTga20JointCount; ++j) {
      t.position[static_cast<size_t>(j)] = landmark_position(m.get(), d.get(), map.landmarks[static_cast<size_t>(j)]);
      t.weight[static_cast<size_t>(j)] = 1;
    }
    return t;
  }
  bool within_limits(const std::vector<double>& q) const {
    for (const auto& j : mo.joints)
      if (q[static_cast<size_t>(j.qpos)] < j.lower - 1e-12 || q[static_cast<size_t>(j.qpos)] > j.upper + 1e-12)
        return false;
    return true;
  }
};
}  // namespace

TEST_CASE("IK recovers known poses within 1 mm", "[ik]") {
  Fixture f;
  tga::Rng rng(21);
  IkOptions opt;
  opt.posture_weight = 1e-7;  // a whisper of regularisation: the targets decide
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<double> truth = f.random_pose(rng);
    const IkTargets t = f.targets_of(truth);
    const IkResult r = solve_ik(f.config, t, f.mo.stand_qpos, f.mo.stand_qpos, opt);
    double worst = 0;
    for (double e : r.residual_m) worst = std::max(worst, e);
    INFO("trial " << trial << ": worst residual " << worst * 1000 << " mm after " << r.iterations << " iterations");
    CHECK(worst < 1e-3);
    CHECK(f.within_limits(r.qpos));
  }
}

TEST_CASE("IK never leaves the joint limits, even for unreachable targets", "[ik]") {
  Fixture f;
  IkTargets t = f.targets_of(f.mo.stand_qpos);
  t.position[tga::kLeftFinger] += Vec3(0, 5, 5);  // far out of reach
  t.position[tga::kRightToe] += Vec3(-3, 0, 2);
  t.position[tga::kHead] += Vec3(0, 0, -1);
  const IkResult r = solve_ik(f.config, t, f.mo.stand_qpos, f.mo.stand_qpos);
  CHECK(f.within_limits(r.qpos));
  CHECK(r.residual_m[tga::kLeftFinger] > 1.0);  // and says how far it stayed
  // Restarts ran, and the configuration is left at the result kept (not at
  // the last restart's): the callers read the solved pose off it.
  CHECK(r.attempts > 1);
  Configuration solved(f.config.robot());
  solved.update(r.qpos);
  for (int j = 0; j < tga::kTga20JointCount; ++j) CHECK((f.config.landmark(j) - solved.landmark(j)).norm() < 1e-12);
}

TEST_CASE("IK stops when its steps only creep: fewer iterations, the same cost within its tolerance", "[ik]") {
  Fixture f;
  IkTargets t = f.targets_of(f.mo.stand_qpos);
  t.position[tga::kLeftWrist] += Vec3(0.3, 0.4, 0.2);  // out of reach: the last steps only creep
  t.position[tga::kRightFinger] += Vec3(-0.2, -0.5, 0.3);
  IkOptions full;
  full.restarts = 0;
  full.max_iterations = 400;
  IkOptions early = full;
  early.cost_tolerance = 1e-5;
  const IkResult a = solve_ik(f.config, t, f.mo.stand_qpos, f.mo.stand_qpos, full);
  const IkResult b = solve_ik(f.config, t, f.mo.stand_qpos, f.mo.stand_qpos, early);
  auto cost = [](const IkResult& r) {
    double c = 0;
    for (double e : r.residual_m) c += e * e;
    return c;
  };
  INFO("iterations " << a.iterations << " -> " << b.iterations << ", cost " << cost(a) << " -> " << cost(b));
  CHECK(b.iterations < a.iterations);
  CHECK(cost(b) <= cost(a) * 1.01);
  CHECK(cost(b) >= cost(a) * 0.999);  // it stopped early, it did not find better
}

TEST_CASE("IK restarts that find nothing better leave the configuration at the first descent's result", "[ik]") {
  Fixture f;
  const IkTargets t = f.targets_of(f.mo.stand_qpos);  // reached exactly from the stand pose
  IkOptions opt;
  opt.restart_above_m = -1;  // restart whatever the residual
  opt.restarts = 3;
  opt.max_iterations = 2;  // the jittered starts (up to 1 rad per joint) stay centimetres off in 2 steps
  const IkResult r = solve_ik(f.config, t, f.mo.stand_qpos, f.mo.stand_qpos, opt);
  REQUIRE(r.attempts == 4);
  for (int j = 0; j < f.m->nq; ++j)
    CHECK(r.qpos[static_cast<size_t>(j)] == Approx(f.mo.stand_qpos[static_cast<size_t>(j)]).margin(1e-12));
  // The state is the kept result's, not the last restart's.
  for (int j = 0; j < f.m->nq; ++j) CHECK(f.config.data()->qpos[j] == r.qpos[static_cast<size_t>(j)]);
  for (int j = 0; j < tga::kTga20JointCount; ++j)
    CHECK((f.config.landmark(j) - t.position[static_cast<size_t>(j)]).norm() < 1e-12);
}
