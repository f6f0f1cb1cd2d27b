#include <catch2/catch.hpp>

#include <cmath>
#include "sim/check_util.h"
#include "test_util.h"

#include "retarget/pipeline.h"
#include "sim/sim.h"
#include "sim/sweep.h"
#include "sim/tracker.h"
#include "tools/app/job_run.h"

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

using test_util::check;
using test_util::failures;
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

namespace {

// A light floating pelvis (yaw inertia 0.09 kg m^2) between a heavy torso
// on a waist yaw and two legs on hip yaws, in free space: ginga_h's yaw chain.
constexpr const char* kYawChain = R"(<mujoco><compiler autolimits="true"/><option timestep="0.002" gravity="0 0 0"/>
  <default><joint armature="0.05" damping="1"/></default>
  <worldbody><body name="pelvis"><freejoint/><geom type="box" size="0.1 0.15 0.07" mass="8"/>
    <body name="torso" pos="0 0 0.08"><joint name="waist" axis="0 0 1"/>
      <geom type="box" size="0.11 0.16 0.2" pos="0 0 0.22" mass="18"/>
      <geom type="capsule" fromto="0 0.3 0.4 0 0.3 -0.1" size="0.04" mass="5"/>
      <geom type="capsule" fromto="0 -0.3 0.4 0 -0.3 -0.1" size="0.04" mass="5"/></body>
    <body name="l_leg" pos="0 0.1 -0.08"><joint name="l_hip" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.8" size="0.06" mass="12"/>
      <geom type="box" size="0.12 0.05 0.03" pos="0.1 0 -0.85" mass="4"/></body>
    <body name="r_leg" pos="0 -0.1 -0.08"><joint name="r_hip" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.8" size="0.06" mass="12"/>
      <geom type="box" size="0.12 0.05 0.03" pos="0.1 0 -0.85" mass="4"/></body>
  </body></worldbody>
  <actuator><motor joint="waist" ctrlrange="-2000 2000"/><motor joint="l_hip" ctrlrange="-2000 2000"/>
    <motor joint="r_hip" ctrlrange="-2000 2000"/></actuator></mujoco>)";

// The joints' speed after 2 s of PD (gains per actuator) toward zero from a
// 0.05 rad offset, each command applied `latency` periods late: the closed
// loop's decay (small) or growth.
double pd_speed_after(const mjModel* m, const std::vector<PdGain>& gains, int latency) {
  retarget::DataPtr d = retarget::make_data(m);
  for (int a = 0; a < m->nu; ++a) d->qpos[m->jnt_qposadr[m->actuator_trnid[2 * a]]] = 0.05 * (a % 2 ? 1 : -1);
  std::vector<std::vector<double>> sent(static_cast<size_t>(latency + 1), std::vector<double>(m->nu, 0.0));
  for (int k = 0; k < 1000; ++k) {
    auto& u = sent[static_cast<size_t>(k % (latency + 1))];
    for (int a = 0; a < m->nu; ++a) {
      const int j = m->actuator_trnid[2 * a];
      u[a] = -gains[a].kp * d->qpos[m->jnt_qposadr[j]] - gains[a].kd * d->qvel[m->jnt_dofadr[j]];
    }
    const auto& applied = sent[static_cast<size_t>(std::max(0, k - latency) % (latency + 1))];
    for (int a = 0; a < m->nu; ++a) d->ctrl[a] = std::clamp(applied[a], -2000.0, 2000.0);
    mj_step(m, d.get());
  }
  double speed = 0;
  for (int a = 0; a < m->nu; ++a) speed = std::max(speed, std::abs(d->qvel[m->jnt_dofadr[m->actuator_trnid[2 * a]]]));
  return speed;
}

// The gains (23)-(25) as they were sized before: from the mass matrix
// diagonal (each joint's subtree, the rest of the robot locked).
std::vector<PdGain> diagonal_gains(const mjModel* m, mjData* d, std::vector<PdGain> gains, const SimOptions& o) {
  mj_crb(m, d);
  const double w = 2 * M_PI * o.natural_frequency_hz;
  for (int a = 0; a < m->nu; ++a) {
    const double i = d->qM[m->dof_Madr[m->jnt_dofadr[m->actuator_trnid[2 * a]]]];
    PdGain& g = gains[static_cast<size_t>(a)];
    g.kp = std::max(g.kp, i * w * w);
    g.kd = std::min(std::max(2 * o.damping_ratio * i * w, 2 * o.damping_ratio * std::sqrt(g.kp * i)),
                    max_stable_damping(o.design_latency_periods) / 2 * i / 0.002);
  }
  return gains;
}

}  // namespace

TEST_CASE("PD gains from the apparent inertia keep a light floating pelvis stable with latency", "[sim]") {
  char error[1000] = "";
  const std::string path = (test_util::temp_dir("yaw-chain") / "yaw_chain.xml").string();
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(kYawChain, f);
  std::fclose(f);
  const retarget::ModelPtr m(mj_loadXML(path.c_str(), nullptr, error, sizeof error));
  INFO(error);
  REQUIRE(m);
  retarget::DataPtr d = retarget::make_data(m.get());
  mj_forward(m.get(), d.get());
  const SimOptions o;
  const std::vector<char> no_feet(static_cast<size_t>(m->ngeom), 0);
  const std::vector<PdGain> gains = pd_gains(m.get(), d.get(), no_feet, 0.002, o);
  const std::vector<PdGain> diagonal = diagonal_gains(m.get(), d.get(), gains, o);
  // The waist meets far less than the torso's inertia: the pelvis turns too.
  mj_crb(m.get(), d.get());
  mj_factorM(m.get(), d.get());
  const int waist = m->jnt_dofadr[mj_name2id(m.get(), mjOBJ_JOINT, "waist")];
  CHECK(apparent_inertia(m.get(), d.get(), waist) < 0.5 * d->qM[m->dof_Madr[waist]]);
  // Up to the 2 periods the gains are designed for, the loop settles; sized
  // on the diagonal, the waist shakes the pelvis apart at 2 periods.
  for (int latency : {0, 1, 2}) {
    INFO("latency " << latency);
    CHECK(pd_speed_after(m.get(), gains, latency) < 1e-3);
  }
  CHECK(pd_speed_after(m.get(), diagonal, 0) < 1e-3);
  CHECK(pd_speed_after(m.get(), diagonal, 2) > 1);
}

TEST_CASE("ginga_h's samba with one period of latency: its derived gains hold, diagonal-sized gains fail the check",
          "[sim]") {
  const ginga_app::Job job = ginga_app::load_job(std::string(GINGA_SOURCE_DIR) + "/scenes/samba_h.yaml");
  retarget::RetargetRequest q = ginga_app::request_of_job(job);
  q.seconds = 2;
  const retarget::TrajectoryFile t = retarget::retarget_dance(q).file;
  const retarget::ModelPtr m = ginga_app::load_scene(job);
  SimOptions o = ginga_app::options_of_job(job);
  o.latency_periods = 1;  // the design latency stays 2: the robust check's worst
  const CheckReport derived = track_and_check(m.get(), t, o);
  INFO(failures(derived));
  CHECK(derived.pass);
  // The same controller with each gain sized on the mass matrix diagonal:
  // the yaw chain (waist, pelvis, hips) shakes and the feet turn.
  retarget::DataPtr d = retarget::make_data(m.get());
  retarget::put_on_floor(m.get(), d.get(), t.trajectory.qpos.data());
  mj_forward(m.get(), d.get());
  for (const PdGain& g : diagonal_gains(m.get(), d.get(), derived.gains, o)) o.gains[g.name] = g;
  const CheckReport diagonal = track_and_check(m.get(), t, o);
  CHECK_FALSE(diagonal.pass);
  CHECK_FALSE(check(diagonal, "base orientation").pass);
}

TEST_CASE("Foot slip is measured at the sole, under the foot's geoms, not at the ankle-high body origin", "[sim]") {
  const retarget::ModelPtr m = retarget::load_model(std::string(GINGA_SOURCE_DIR) + "/scenes/ginga_h_floor.xml");
  const double* stand = m->key_qpos + mj_name2id(m.get(), mjOBJ_KEY, "stand") * m->nq;
  retarget::TrajectoryFile t;
  t.nq = m->nq, t.nv = m->nv;
  t.trajectory.rate_hz = 50, t.trajectory.frames = 2;
  for (int f = 0; f < t.trajectory.frames; ++f) t.trajectory.qpos.insert(t.trajectory.qpos.end(), stand, stand + m->nq);
  retarget::fill_derivatives(m.get(), t.trajectory);
  const Tracker tracker(m.get(), t, SimOptions{});
  const int foot = mj_name2id(m.get(), mjOBJ_BODY, "l_foot"), sole = mj_name2id(m.get(), mjOBJ_GEOM, "l_foot");
  const mjData* d = tracker.data();
  // ginga_h's sole box is centred 35 mm ahead of the ankle: the point is the box's, on the floor.
  const Eigen::Vector2d p = tracker.sole_point(foot);
  CHECK(p.x() == Approx(d->geom_xpos[3 * sole]).margin(1e-9));
  CHECK(p.y() == Approx(d->geom_xpos[3 * sole + 1]).margin(1e-9));
  CHECK(std::abs(p.x() - d->xpos[3 * foot]) > 0.03);
}
