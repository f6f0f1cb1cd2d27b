#include <catch2/catch.hpp>

#include <cmath>
#include "test_util.h"

#include "sim/sim.h"

using namespace sim;

namespace {
const std::string kScene = std::string(GINGA_SOURCE_DIR) + "/scenes/ginga_mini_floor.xml";

// A trajectory of ginga_mini from a qpos function of time.
retarget::TrajectoryFile trajectory(const mjModel* m, double seconds,
                                    const std::function<void(double, double*)>& pose) {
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

const Check& check(const CheckReport& r, const std::string& name) { return test_util::named(r.checks, name); }
}  // namespace

TEST_CASE("A standing robot holding its pose passes", "[sim]") {
  const retarget::ModelPtr m = retarget::load_model(kScene);
  const CheckReport r = track_and_check(m.get(), trajectory(m.get(), 2, [](double, double*) {}), SimOptions{});
  std::string details;
  for (const auto& c : r.checks) details += c.name + ": " + c.detail + "; ";
  INFO(details);
  CHECK(r.pass);
  CHECK(check(r, "root height").value > 0.98);  // starts on the floor, no drop
  CHECK(r.min_cop_margin_m > 0.02);
  CHECK(check(r, "base position").value < 0.01);
}

TEST_CASE("Leaning the body past the feet fails on balance", "[sim]") {
  const retarget::ModelPtr m = retarget::load_model(kScene);
  const int lp = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "l_ankle_pitch")];
  const int rp = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "r_ankle_pitch")];
  // Ankles pitched 35 degrees over a second: the body leans far past the toes.
  const auto t = trajectory(m.get(), 2, [&](double time, double* q) { q[lp] = q[rp] = -0.6 * std::min(1.0, time); });
  const CheckReport r = track_and_check(m.get(), t, SimOptions{});
  CHECK_FALSE(r.pass);
  const Check &edge = check(r, "CoP on the edge"), &com = check(r, "COM outside");
  CHECK((!edge.pass || !com.pass));
}

TEST_CASE("A NaN in the reference ends the run on numerical health, without a crash", "[sim]") {
  const retarget::ModelPtr m = retarget::load_model(kScene);
  const int knee = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "l_knee")];
  auto t = trajectory(m.get(), 1, [](double, double*) {});
  for (int f = 200; f < t.trajectory.frames; ++f) t.trajectory.qpos[static_cast<size_t>(f * m->nq + knee)] = NAN;
  const CheckReport r = track_and_check(m.get(), t, SimOptions{});
  CHECK_FALSE(r.pass);
  CHECK_FALSE(check(r, "numerical health").pass);
}

TEST_CASE("A hand driven through the torso fails on self-collision naming the two bodies", "[sim]") {
  const retarget::ModelPtr m = retarget::load_model(std::string(GINGA_SOURCE_DIR) + "/scenes/ginga_h_floor.xml");
  const double* stand = m->key_qpos + mj_name2id(m.get(), mjOBJ_KEY, "stand") * m->nq;
  const int yaw = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "l_shoulder_yaw")];
  const int el = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "l_elbow")];
  // Elbow bent 90 degrees, then the upper arm turned inwards: the forearm
  // sweeps across the body, through the torso.
  const auto t = trajectory(m.get(), 2, [&](double time, double* q) {
    std::copy(stand, stand + m->nq, q);
    q[el] = -1.57 * std::min(1.0, 2 * time);
    q[yaw] = -1.5 * std::clamp(time - 0.5, 0.0, 1.0);
  });
  for (const bool dynamic : {false, true}) {
    const CheckReport r =
        dynamic ? track_and_check(m.get(), t, SimOptions{}) : kinematic_check(m.get(), t, SimOptions{});
    CHECK_FALSE(r.pass);
    const Check& self = check(r, "self-collision");
    CHECK_FALSE(self.pass);
    CHECK(self.detail.find("torso") != std::string::npos);
    CHECK((self.detail.find("l_forearm") != std::string::npos || self.detail.find("l_hand") != std::string::npos));
    CHECK(self.first_failure_s > 0.5);
  }
}

TEST_CASE("Stance joints of the torque-controlled robot are stiffer than gravity topples them", "[sim]") {
  const retarget::ModelPtr m = retarget::load_model(std::string(GINGA_SOURCE_DIR) + "/scenes/ginga_h_floor.xml");
  retarget::DataPtr d = retarget::make_data(m.get());
  mju_copy(d->qpos, m->key_qpos + mj_name2id(m.get(), mjOBJ_KEY, "stand") * m->nq, m->nq);
  mj_kinematics(m.get(), d.get());
  std::vector<char> standing(static_cast<size_t>(m->ngeom), 0);
  for (const char* g : {"l_foot", "r_foot"}) standing[static_cast<size_t>(mj_name2id(m.get(), mjOBJ_GEOM, g))] = 1;
  const auto gains = pd_gains(m.get(), d.get(), standing, 0.002, SimOptions{});
  double mass = 0;
  for (int b = 1; b < m->nbody; ++b) mass += m->body_mass[b];
  const PdGain& ankle = test_util::named(gains, "l_ankle_pitch");
  const PdGain& elbow = test_util::named(gains, "l_elbow");
  // Each ankle carries about half the robot, its COM about 1 m above: m g h / 2.
  CHECK(ankle.stance);
  CHECK(ankle.kp > 3 * 0.4 * mass * 9.81 / 2);
  CHECK_FALSE(elbow.stance);
  // Explicit PD stays stable: kd T / I below 2 for every joint.
  mj_crb(m.get(), d.get());
  for (int a = 0; a < m->nu; ++a) {
    const int dof = m->jnt_dofadr[m->actuator_trnid[2 * a]];
    CHECK(gains[static_cast<size_t>(a)].kd * 0.002 / d->qM[m->dof_Madr[dof]] < max_stable_damping(2));
  }
}

TEST_CASE("The damping bound with latency is where the delayed recurrence turns unstable", "[sim]") {
  CHECK(max_stable_damping(0) == Approx(2));
  CHECK(max_stable_damping(1) == Approx(1));
  // v[k+1] = v[k] - a v[k-L]: decays just below the bound, grows just above.
  for (int latency : {1, 2, 3}) {
    for (const double share : {0.97, 1.03}) {
      const double a = share * max_stable_damping(latency);
      std::vector<double> v(static_cast<size_t>(latency + 1), 1.0);
      for (int k = 0; k < 4000; ++k) v.push_back(v.back() - a * v[v.size() - 1 - static_cast<size_t>(latency)]);
      if (share < 1)
        CHECK(std::abs(v.back()) < 1e-3);
      else
        CHECK(std::abs(v.back()) > 1e3);
    }
  }
}
