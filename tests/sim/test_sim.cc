#include <catch2/catch.hpp>

#include "test_util.h"
#include <cmath>

#include "sim/sim.h"

using namespace sim;

namespace {
const std::string kScene = std::string(GINGA_SOURCE_DIR) + "/scenes/ginga_mini_floor.xml";

// A trajectory of ginga_mini from a qpos function of time.
retarget::TrajectoryFile trajectory(const mjModel* m, double seconds, const std::function<void(double, double*)>& pose) {
  retarget::TrajectoryFile t;
  t.nq = m->nq;
  t.nv = m->nv;
  t.trajectory.rate_hz = 500;
  t.trajectory.frames = static_cast<int>(seconds * 500) + 1;
  std::vector<double> q(static_cast<size_t>(m->nq));
  for (int f = 0; f < t.trajectory.frames; ++f) {
    std::fill(q.begin(), q.end(), 0.0);
    q[2] = 0.275, q[3] = 1;
    pose(f / 500.0, q.data());
    t.trajectory.qpos.insert(t.trajectory.qpos.end(), q.begin(), q.end());
  }
  retarget::fill_derivatives(m, t.trajectory);
  return t;
}

const Check& check(const BalanceReport& r, const std::string& name) { return test_util::named(r.checks, name); }
}  // namespace

TEST_CASE("A standing robot holding its pose passes", "[sim]") {
  const retarget::ModelPtr m = retarget::load_model(kScene);
  const BalanceReport r = track_and_check(m.get(), trajectory(m.get(), 2, [](double, double*) {}), SimOptions{});
  std::string details;
  for (const auto& c : r.checks) details += c.name + ": " + c.detail + "; ";
  INFO(details);
  CHECK(r.pass);
  CHECK(check(r, "fall").value > 0.98);  // starts on the floor, no drop
  CHECK(check(r, "balance margin").value > 0.02);
}

TEST_CASE("Leaning the body past the feet fails on balance", "[sim]") {
  const retarget::ModelPtr m = retarget::load_model(kScene);
  const int lp = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "l_ankle_pitch")];
  const int rp = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "r_ankle_pitch")];
  // Ankles pitched 35 degrees over a second: the body leans far past the toes.
  const auto t = trajectory(m.get(), 2, [&](double time, double* q) { q[lp] = q[rp] = -0.6 * std::min(1.0, time); });
  const BalanceReport r = track_and_check(m.get(), t, SimOptions{});
  CHECK_FALSE(r.pass);
  CHECK_FALSE(check(r, "balance margin").pass);
}

TEST_CASE("A NaN in the reference ends the run on numerical health, without a crash", "[sim]") {
  const retarget::ModelPtr m = retarget::load_model(kScene);
  const int knee = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "l_knee")];
  auto t = trajectory(m.get(), 1, [](double, double*) {});
  for (int f = 200; f < t.trajectory.frames; ++f) t.trajectory.qpos[static_cast<size_t>(f * m->nq + knee)] = NAN;
  const BalanceReport r = track_and_check(m.get(), t, SimOptions{});
  CHECK_FALSE(r.pass);
  CHECK_FALSE(check(r, "numerical health").pass);
}
