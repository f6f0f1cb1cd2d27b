#include "sim/sim.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "retarget/balance.h"
#include "sim/json_file.h"
#include "sim/tracker.h"
#include "tga/error.h"

namespace sim {

namespace {

using retarget::body_name;
using retarget::DataPtr;
using retarget::ModelPtr;

void fail(Check& c, double t, const std::string& why) {
  if (c.pass) c.first_failure_s = t, c.detail = why;
  c.pass = false;
}

// A duration something lasts without a break, against its limit.
struct Spell {
  double current = 0, longest = 0, total = 0;
  void add(bool on, double dt) {
    current = on ? current + dt : 0;
    longest = std::max(longest, current);
    total += on ? dt : 0;
  }
};

void check_self(const mjModel* m, const std::vector<SelfCollision::Contact>& contacts, double t, Check& self) {
  for (const auto& c : contacts) {
    self.value = std::max(self.value, c.depth_m);
    char buf[64];
    std::snprintf(buf, sizeof buf, ", penetration %.1f mm", 1000 * c.depth_m);
    fail(self, t, body_name(m, c.body1) + " and " + body_name(m, c.body2) + " collide" + buf);
  }
}

void check_limits(const mjModel* m, const mjData* d, double t, const SimOptions& opt, Check& limits) {
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) continue;
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    if (m->jnt_limited[j]) {
      const double q = d->qpos[m->jnt_qposadr[j]];
      const double excess = std::max(m->jnt_range[2 * j] - q, q - m->jnt_range[2 * j + 1]);
      limits.value = std::max(limits.value, excess);
      if (excess > opt.thresholds.max_joint_excess_rad) fail(limits, t, std::string(name ? name : "?") + " beyond its range");
    }
    const double limit = opt.hardware && name ? opt.hardware->velocity_limit(name) : 0;
    const double v = std::abs(d->qvel[m->jnt_dofadr[j]]);
    if (limit > 0 && v > limit) {
      char buf[96];
      std::snprintf(buf, sizeof buf, " at %.2f rad/s, over its %.2f rad/s limit", v, limit);
      fail(limits, t, std::string(name) + buf);
    }
  }
}

// The time shift (s) that best aligns the tracked joints with the
// reference: the cross-correlation peak within +-max_lag (positive: the
// robot is late).
double best_lag(const std::vector<std::vector<double>>& ref, const std::vector<std::vector<double>>& got, double dt, double max_lag) {
  const int n = ref.empty() ? 0 : static_cast<int>(ref[0].size()), k_max = static_cast<int>(max_lag / dt);
  // Centred once: the score is then a plain dot product per lag.
  std::vector<std::vector<double>> r = ref, g = got;
  for (auto* set : {&r, &g})
    for (auto& v : *set) {
      double mean = 0;
      for (double x : v) mean += x / n;
      for (double& x : v) x -= mean;
    }
  double best = -INFINITY;
  int best_k = 0;
  // k = 0 first: a reference that does not move has no lag.
  for (int i = 0; i <= 2 * k_max; ++i) {
    const int k = (i + 1) / 2 * (i % 2 ? 1 : -1);
    double score = 0;
    for (size_t j = 0; j < r.size(); ++j)
      for (int t = std::max(0, -k); t < std::min(n, n - k); ++t) score += r[j][static_cast<size_t>(t)] * g[j][static_cast<size_t>(t + k)];
    if (score > best) best = score, best_k = k;
  }
  return best_k * dt;
}

}  // namespace

std::vector<PdGain> pd_gains(const mjModel* m, mjData* d, const std::vector<char>& standing, double control_dt, const SimOptions& opt) {
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_crb(m, d);  // qM: each joint's reflected inertia of what it moves (armature included)
  // A joint is in stance when a geom the robot stands on is below it: it
  // then carries the rest of the robot, shared between the legs on the floor.
  auto below = [&](int body, int top) {
    for (int b = body; b > 0; b = m->body_parentid[b])
      if (b == top) return true;
    return false;
  };
  std::set<int> legs;  // the root's children that hold a standing geom
  for (int g = 0; g < m->ngeom; ++g) {
    if (!standing[static_cast<size_t>(g)]) continue;
    int b = m->geom_bodyid[g];
    while (m->body_parentid[b] > 0 && m->body_parentid[m->body_parentid[b]] > 0) b = m->body_parentid[b];
    legs.insert(b);
  }
  const double w = 2 * M_PI * opt.natural_frequency_hz, g0 = -m->opt.gravity[2];
  std::vector<PdGain> out(static_cast<size_t>(m->nu));
  for (int a = 0; a < m->nu; ++a) {
    PdGain& pd = out[static_cast<size_t>(a)];
    const char* name = mj_id2name(m, mjOBJ_ACTUATOR, a);
    pd.name = name ? name : "actuator " + std::to_string(a);
    const int j = m->actuator_trnid[2 * a], dof = m->jnt_dofadr[j], body = m->jnt_bodyid[j];
    const double inertia = d->qM[m->dof_Madr[dof]];
    pd.kp = inertia * w * w;
    pd.kd = 2 * opt.damping_ratio * inertia * w;
    bool stance = false;
    for (int g = 0; g < m->ngeom && !stance; ++g) stance = standing[static_cast<size_t>(g)] && below(m->geom_bodyid[g], body);
    if (stance && !legs.empty() && (m->jnt_type[j] == mjJNT_HINGE)) {
      // Gravity's toppling stiffness about the axis, k = sum m g (r_z - a_z (a . r))
      // over the bodies it carries.
      const Vec3 p(d->xanchor[3 * j], d->xanchor[3 * j + 1], d->xanchor[3 * j + 2]);
      const Vec3 ax(d->xaxis[3 * j], d->xaxis[3 * j + 1], d->xaxis[3 * j + 2]);
      double k_gravity = 0;
      for (int b = 1; b < m->nbody; ++b) {
        if (below(b, body)) continue;
        const Vec3 r = Vec3(d->xipos[3 * b], d->xipos[3 * b + 1], d->xipos[3 * b + 2]) - p;
        const double mass = m->body_mass[b];
        k_gravity += mass * g0 * (r.z() - ax.z() * ax.dot(r));
      }
      const double n = static_cast<double>(legs.size());
      pd.stance = true;
      pd.kp = std::max(pd.kp, opt.stance_stiffness_factor * k_gravity / n);
      pd.kd = std::max(pd.kd, 2 * opt.damping_ratio * std::sqrt(pd.kp * inertia));
    }
    // Explicit PD at the control rate stays stable while kd T / I < 2; keep half that.
    pd.kd = std::min(pd.kd, inertia / control_dt);
    for (const auto& [joint_or_actuator, given] : opt.gains) {
      const char* jn = mj_id2name(m, mjOBJ_JOINT, j);
      if (joint_or_actuator == pd.name || (jn && joint_or_actuator == jn)) pd.kp = given.kp, pd.kd = given.kd, pd.from_job = true;
    }
  }
  return out;
}

retarget::TrajectoryFile read_trajectory_json(const std::string& path) {
  const nlohmann::json j = read_versioned_json(path, "ginga-trajectory", retarget::TrajectoryFile::kSchemaVersion, "ginga trajectory");
  retarget::TrajectoryFile t;
  try {
    t.robot_path = j["robot"]["file"];
    t.robot_sha256 = j["robot"]["sha256"];
    t.robot_name = j["robot"]["name"];
    t.nq = j["robot"]["nq"];
    t.nv = j["robot"]["nv"];
    t.qpos_names = j["robot"]["qpos_names"].get<std::vector<std::string>>();
    t.mode = j["source"]["mode"];
    t.seed = j["source"]["seed"];
    t.trajectory.rate_hz = j["rate_hz"];
    t.trajectory.start_s = j["start_s"];
    t.trajectory.frames = j["frames"];
    t.beat_times = j["beat_times"].get<std::vector<double>>();
    t.beats_per_bar = j.value("beats_per_bar", 0);
    t.key_times = j["key_pose_times"].get<std::vector<double>>();
    auto read_rows = [&](const std::string& key, int width, std::vector<double>& out) {
      const auto& rows = j[key];
      if (!rows.is_array() || static_cast<int>(rows.size()) != t.trajectory.frames)
        throw tga::InputError(path, 0, "field '" + key + "': expected " + std::to_string(t.trajectory.frames) + " rows");
      for (size_t f = 0; f < rows.size(); ++f) {
        if (!rows[f].is_array() || static_cast<int>(rows[f].size()) != width)
          throw tga::InputError(path, 0, "field '" + key + "[" + std::to_string(f) + "]': expected " + std::to_string(width) + " numbers");
        for (const auto& v : rows[f]) {
          if (!v.is_number()) throw tga::InputError(path, 0, "field '" + key + "[" + std::to_string(f) + "]': not a number");
          out.push_back(v.get<double>());
        }
      }
    };
    read_rows("qpos", t.nq, t.trajectory.qpos);
    read_rows("qvel", t.nv, t.trajectory.qvel);
    read_rows("qacc", t.nv, t.trajectory.qacc);
    if (j.contains("tau_ff")) {
      t.actuator_names = j["actuator_names"].get<std::vector<std::string>>();
      read_rows("tau_ff", static_cast<int>(t.actuator_names.size()), t.trajectory.tau_ff);
    }
  } catch (const nlohmann::json::exception& e) {
    throw tga::InputError(path, 0, std::string("malformed trajectory: ") + e.what());
  }
  return t;
}

BalanceReport track_and_check(const mjModel* m, const retarget::TrajectoryFile& tf, const SimOptions& opt) {
  const CheckThresholds& th = opt.thresholds;
  Tracker tracker(m, tf, opt);
  const int nu = m->nu;
  const double dt = tracker.control_dt(), total = tracker.total_s();
  BalanceReport rep;
  rep.thresholds = th;
  rep.feedforward = tracker.feedforward();
  rep.gains = tracker.gains();
  rep.self_collision_detection_copy = tracker.self_collision().uses_detection_copy();
  rep.designed_overlaps = tracker.self_collision().designed_list();
  Check fall{"fall", true, 0, th.min_root_height_share, -1, ""};
  Check feet{"feet", true, 0, th.max_foot_slip_m, -1, ""};
  Check balance{"balance margin", true, INFINITY, th.min_cop_margin_m, -1, ""};
  Check self{"self-collision", true, 0, 0, -1, ""};
  Check limits{"joint limits", true, 0, th.max_joint_excess_rad, -1, ""};
  Check torque{"torque", true, 0, th.max_saturation_s, -1, ""};
  Check tracking{"tracking", true, 0, th.max_tracking_rms_rad, -1, ""};
  Check sync{"beat sync", true, 0, th.max_beat_lag_s, -1, ""};
  Check health{"numerical health", true, 0, 0, -1, ""};
  double min_height_share = INFINITY, max_penetration = 0, max_slip = 0, min_com_margin = INFINITY, peak_share = 0;
  Spell com_outside, tipping, flight;
  std::vector<Spell> saturated(static_cast<size_t>(nu));
  std::vector<double> sq_err(static_cast<size_t>(nu), 0.0), max_err(static_cast<size_t>(nu), 0.0);
  std::vector<std::vector<double>> ref_q(static_cast<size_t>(nu)), got_q(static_cast<size_t>(nu));
  std::map<int, Eigen::Vector2d> planted;  // foot body -> where it was put down
  int samples = 0;
  const mjData* d = tracker.data();
  while (!tracker.finished()) {
    const ControlStep& s = tracker.step();
    const double t = s.t;
    for (int a = 0; a < nu && s.dancing; ++a) {
      const size_t i = static_cast<size_t>(a);
      const double e = std::abs(s.q_ref[i] - s.q[i]);
      sq_err[i] += e * e;
      max_err[i] = std::max(max_err[i], e);
      ref_q[i].push_back(s.q_ref[i]);
      got_q[i].push_back(s.q[i]);
    }
    samples += s.dancing;
    if (!s.healthy) {
      fail(health, t, "non-finite state or MuJoCo warning (bad qpos/qvel/qacc/ctrl): the run stops here");
      break;
    }
    if (tracker.root_body() >= 0) {
      min_height_share = std::min(min_height_share, s.root_height_share);
      if (s.root_height_share < th.min_root_height_share) fail(fall, t, "the pelvis dropped to " + std::to_string(s.root_height_share) + " of its height");
      if (s.torso_tilt_rad > th.max_torso_tilt_rad) fail(fall, t, "the pelvis tilted " + std::to_string(s.torso_tilt_rad) + " rad");
    }
    // Anything but a foot on the floor is a fall.
    for (int body : s.floor_bodies) fail(fall, t, "'" + body_name(m, body) + "' touched the floor");
    max_penetration = std::max(max_penetration, s.max_penetration_m);
    // A foot flat on the floor (3+ contacts) stays where it was put down.
    for (auto it = planted.begin(); it != planted.end();)
      it = s.foot_contacts.count(it->first) ? std::next(it) : planted.erase(it);
    for (const auto& [body, n] : s.foot_contacts) {
      const Eigen::Vector2d at(d->xpos[3 * body], d->xpos[3 * body + 1]);
      if (n < 3) continue;
      if (!planted.count(body) || !s.dancing) planted[body] = at;
      const double slip = (at - planted[body]).norm();
      if (slip > max_slip) max_slip = slip;
      if (slip > th.max_foot_slip_m) fail(feet, t, "'" + body_name(m, body) + "' slipped " + std::to_string(1000 * slip) + " mm");
    }
    if (max_penetration > th.max_penetration_m) fail(feet, t, "a foot sank " + std::to_string(1000 * max_penetration) + " mm into the floor");
    if (tracker.root_body() >= 0 && s.dancing) {
      min_com_margin = std::min(min_com_margin, s.com_margin_m);
      com_outside.add(s.com_margin_m < th.min_com_margin_m, dt);
      if (com_outside.current > th.max_outside_s) fail(balance, t, "the COM projection stayed outside the feet's support polygon");
      flight.add(s.normal_force <= 0, dt);
      if (s.normal_force > 0) {
        balance.value = std::min(balance.value, s.cop_margin_m);
        tipping.add(s.cop_margin_m < th.min_cop_margin_m, dt);
        if (tipping.current > th.max_tipping_s) fail(balance, t, "the centre of pressure stayed on the edge of the support polygon: a foot tips");
      }
      if (flight.current > th.max_tipping_s) fail(balance, t, "no foot on the floor");
    }
    check_self(m, s.self_contacts, t, self);
    check_limits(m, d, t, opt, limits);
    for (int a = 0; a < nu && s.dancing; ++a) {
      const double share = s.torque_share[static_cast<size_t>(a)];
      peak_share = std::max(peak_share, share);
      saturated[static_cast<size_t>(a)].add(share > 0.995, dt);
      if (saturated[static_cast<size_t>(a)].current > th.max_saturation_s)
        fail(torque, t, std::string(mj_id2name(m, mjOBJ_ACTUATOR, a)) + " held at its torque limit");
    }
  }
  fall.value = min_height_share;
  feet.value = max_slip;
  if (!std::isfinite(balance.value)) balance.value = -1;
  rep.min_cop_margin_m = balance.value;
  rep.min_com_margin_m = std::isfinite(min_com_margin) ? min_com_margin : -1;
  rep.com_outside_s = com_outside.total;
  rep.tipping_s = tipping.total;
  rep.max_penetration_m = max_penetration;
  double saturated_s = 0;
  for (const auto& s : saturated) saturated_s = std::max(saturated_s, s.total);
  torque.value = 0;
  for (const auto& s : saturated) torque.value = std::max(torque.value, s.longest);
  rep.peak_torque_share = peak_share;
  rep.time_at_torque_limit_s = saturated_s;
  for (int a = 0; a < nu; ++a) {
    JointTracking jt;
    jt.actuator = mj_id2name(m, mjOBJ_ACTUATOR, a) ? mj_id2name(m, mjOBJ_ACTUATOR, a) : "actuator " + std::to_string(a);
    jt.rms_rad = samples ? std::sqrt(sq_err[static_cast<size_t>(a)] / samples) : 0;
    jt.max_rad = max_err[static_cast<size_t>(a)];
    if (jt.rms_rad > tracking.value) tracking.value = jt.rms_rad, tracking.detail = "worst joint: " + jt.actuator;
    rep.joints.push_back(jt);
  }
  if (tracking.value > th.max_tracking_rms_rad) tracking.pass = false, tracking.first_failure_s = total;
  // Beat sync: how late the robot's key-pose instants come against the
  // reference's, which sit on the beat grid.
  sync.value = best_lag(ref_q, got_q, dt, 2 * th.max_beat_lag_s);
  if (std::abs(sync.value) > th.max_beat_lag_s) {
    sync.pass = false, sync.first_failure_s = total;
    sync.detail = "the robot's key-poses come " + std::to_string(static_cast<int>(std::lround(1000 * sync.value))) + " ms off the beat";
  }
  rep.checks = {fall, feet, balance, self, limits, torque, tracking, sync, health};
  for (const auto& c : rep.checks) rep.pass = rep.pass && c.pass;
  rep.simulated_s = d->time;
  return rep;
}

BalanceReport kinematic_check(const mjModel* m, const retarget::TrajectoryFile& tf, const SimOptions& opt) {
  const auto& tr = tf.trajectory;
  if (tf.nq != m->nq) throw tga::InputError(tf.robot_path, 0, "the scene's robot has nq " + std::to_string(m->nq) + ", the trajectory " + std::to_string(tf.nq));
  DataPtr dp = retarget::make_data(m);
  mjData* d = dp.get();
  const int fj = retarget::free_joint_of(m), root_q = fj >= 0 ? m->jnt_qposadr[fj] : -1;
  const double lift = root_q >= 0 ? -retarget::lowest_geom_z(m, d, tr.qpos.data()) : 0;
  mju_copy(d->qpos, tr.qpos.data(), m->nq);
  if (root_q >= 0) d->qpos[root_q + 2] += lift;
  const std::vector<char> foot = standing_geoms(m, d);
  SelfCollision self_collision(m);
  std::vector<SelfCollision::Contact> self_contacts;
  BalanceReport rep;
  rep.thresholds = opt.thresholds;
  rep.self_collision_detection_copy = self_collision.uses_detection_copy();
  rep.designed_overlaps = self_collision.designed_list();
  Check floor{"floor contact", true, 0, 0, -1, ""};
  Check self{"self-collision", true, 0, 0, -1, ""};
  Check limits{"joint limits", true, 0, opt.thresholds.max_joint_excess_rad, -1, ""};
  Check health{"numerical health", true, 0, 0, -1, ""};
  for (int f = 0; f < tr.frames; ++f) {
    const double t = f / tr.rate_hz;
    mju_copy(d->qpos, &tr.qpos[static_cast<size_t>(f * m->nq)], m->nq);
    mju_copy(d->qvel, &tr.qvel[static_cast<size_t>(f * m->nv)], m->nv);
    if (!finite_state(m, d)) {
      fail(health, t, "non-finite qpos or qvel in the trajectory");
      break;
    }
    if (root_q >= 0) d->qpos[root_q + 2] += lift;
    mj_fwdPosition(m, d);
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      const int g = m->geom_bodyid[con.geom1] == 0 ? con.geom2 : con.geom1;
      if (m->geom_bodyid[con.geom1] != 0 && m->geom_bodyid[con.geom2] != 0) continue;
      if (!foot[static_cast<size_t>(g)]) fail(floor, t, "'" + body_name(m, m->geom_bodyid[g]) + "' touches the floor");
    }
    self_collision.contacts(d, self_contacts);
    check_self(m, self_contacts, t, self);
    check_limits(m, d, t, opt, limits);
  }
  rep.checks = {floor, self, limits, health};
  for (const auto& c : rep.checks) rep.pass = rep.pass && c.pass;
  return rep;
}

std::string format_report_json(const BalanceReport& r, const retarget::TrajectoryFile& t, const std::string& scene) {
  nlohmann::json j;
  j["format"] = "ginga-check-report";
  j["version"] = BalanceReport::kSchemaVersion;
  j["pass"] = r.pass;
  j["scene"] = scene;
  j["job"] = r.job;
  j["thresholds"] = {{"min_root_height_share", r.thresholds.min_root_height_share}, {"max_torso_tilt_rad", r.thresholds.max_torso_tilt_rad},
                     {"max_foot_slip_m", r.thresholds.max_foot_slip_m}, {"max_penetration_m", r.thresholds.max_penetration_m},
                     {"min_cop_margin_m", r.thresholds.min_cop_margin_m}, {"max_tipping_s", r.thresholds.max_tipping_s},
                     {"min_com_margin_m", r.thresholds.min_com_margin_m}, {"max_outside_s", r.thresholds.max_outside_s},
                     {"max_joint_excess_rad", r.thresholds.max_joint_excess_rad}, {"max_saturation_s", r.thresholds.max_saturation_s},
                     {"max_tracking_rms_rad", r.thresholds.max_tracking_rms_rad}, {"max_beat_lag_s", r.thresholds.max_beat_lag_s}};
  for (const auto& g : r.gains) j["gains"].push_back({{"actuator", g.name}, {"kp", g.kp}, {"kd", g.kd}, {"stance", g.stance}, {"from_job", g.from_job}});
  j["robot"] = {{"file", t.robot_path}, {"sha256", t.robot_sha256}};
  j["trajectory"] = {{"sha256", retarget::trajectory_digest(t)}, {"frames", t.trajectory.frames}, {"rate_hz", t.trajectory.rate_hz}};
  j["seed"] = t.seed;
  j["simulated_s"] = r.simulated_s;
  j["feedforward"] = r.feedforward;
  j["self_collision"] = {{"detection_copy", r.self_collision_detection_copy}, {"designed_overlaps", r.designed_overlaps}};
  j["balance"] = {{"min_cop_margin_m", r.min_cop_margin_m}, {"min_com_margin_m", r.min_com_margin_m},
                  {"com_outside_s", r.com_outside_s}, {"cop_on_edge_s", r.tipping_s}, {"max_penetration_m", r.max_penetration_m}};
  j["torque"] = {{"peak_share", r.peak_torque_share}, {"time_at_limit_s", r.time_at_torque_limit_s}};
  for (const auto& jt : r.joints) j["tracking"].push_back({{"actuator", jt.actuator}, {"rms_rad", jt.rms_rad}, {"max_rad", jt.max_rad}});
  for (const auto& c : r.checks)
    j["checks"].push_back({{"name", c.name}, {"pass", c.pass}, {"value", std::isfinite(c.value) ? c.value : 0.0}, {"threshold", c.threshold},
                           {"first_failure_s", c.first_failure_s}, {"detail", c.detail}});
  return j.dump(2) + "\n";
}

}  // namespace sim
