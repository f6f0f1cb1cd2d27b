#include "sim/sim.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "retarget/balance.h"
#include "sim/json_file.h"
#include "tga/error.h"

namespace sim {

namespace {

using retarget::DataPtr;
using retarget::ModelPtr;

bool finite(const double* x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

void fail(Check& c, double t, const std::string& why) {
  if (c.pass) c.first_failure_s = t, c.detail = why;
  c.pass = false;
}

std::string body_name(const mjModel* m, int b) {
  const char* n = mj_id2name(m, mjOBJ_BODY, b);
  return n ? n : "body " + std::to_string(b);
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

// Self-collision seen even where the scene switches it off: a detection
// copy of the model with every robot geom colliding (excludes and the
// parent-child filter kept, the floor off), used only when the scene's own
// contacts would miss a robot pair. Pairs touching in the rest and stand
// poses are designed overlaps: listed, never failed.
class SelfCollision {
 public:
  explicit SelfCollision(const mjModel* m) : m_(m) {
    bool missing = false;
    for (int a = 0; a < m->ngeom && !missing; ++a)
      for (int b = a + 1; b < m->ngeom && !missing; ++b)
        if (m->geom_bodyid[a] != 0 && m->geom_bodyid[b] != 0 && m->geom_bodyid[a] != m->geom_bodyid[b] &&
            !((m->geom_contype[a] & m->geom_conaffinity[b]) || (m->geom_contype[b] & m->geom_conaffinity[a])))
          missing = true;
    if (missing) {
      detect_.reset(mj_copyModel(nullptr, m));
      for (int g = 0; g < m->ngeom; ++g) {
        const bool robot = m->geom_bodyid[g] != 0;
        detect_->geom_contype[g] = detect_->geom_conaffinity[g] = robot ? 1 : 0;
      }
    }
    const mjModel* dm = detect_ ? detect_.get() : m;
    data_ = retarget::make_data(dm);
    std::vector<std::vector<double>> poses{std::vector<double>(m->qpos0, m->qpos0 + m->nq)};
    const int stand = mj_name2id(m, mjOBJ_KEY, "stand");
    if (stand >= 0) poses.emplace_back(m->key_qpos + stand * m->nq, m->key_qpos + (stand + 1) * m->nq);
    for (const auto& q : poses) {
      mju_copy(data_->qpos, q.data(), m->nq);
      mj_kinematics(dm, data_.get());
      mj_collision(dm, data_.get());
      for (int c = 0; c < data_->ncon; ++c) {
        const auto key = pair_of(data_->contact[c]);
        if (key.first != 0) designed_.insert(key);
      }
    }
  }
  bool uses_detection_copy() const { return detect_ != nullptr; }
  // Contacts between robot bodies in the state d (after mj_step or
  // mj_fwdPosition on the scene).
  template <class F>
  void each(const mjData* d, F&& f) {
    const mjData* src = d;
    if (detect_) {
      mju_copy(data_->qpos, d->qpos, m_->nq);
      mj_kinematics(detect_.get(), data_.get());
      mj_collision(detect_.get(), data_.get());
      src = data_.get();
    }
    for (int c = 0; c < src->ncon; ++c) {
      const auto key = pair_of(src->contact[c]);
      if (key.first == 0 || designed_.count(key)) continue;
      f(key, src->contact[c].dist);
    }
  }
  std::string designed_list() const {
    std::string out;
    for (const auto& [a, b] : designed_) out += (out.empty() ? "" : ", ") + body_name(m_, a) + "/" + body_name(m_, b);
    return out;
  }

 private:
  std::pair<int, int> pair_of(const mjContact& con) const {
    const int a = m_->geom_bodyid[con.geom1], b = m_->geom_bodyid[con.geom2];
    return a == 0 || b == 0 ? std::pair{0, 0} : std::pair{std::min(a, b), std::max(a, b)};
  }
  const mjModel* m_;
  ModelPtr detect_;
  DataPtr data_;
  std::set<std::pair<int, int>> designed_;
};

void check_self(const mjModel* m, SelfCollision& sc, const mjData* d, double t, Check& self) {
  sc.each(d, [&](std::pair<int, int> bodies, double dist) {
    self.value = std::max(self.value, -dist);
    char buf[64];
    std::snprintf(buf, sizeof buf, ", penetration %.1f mm", -1000 * dist);
    fail(self, t, body_name(m, bodies.first) + " and " + body_name(m, bodies.second) + " collide" + buf);
  });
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

// Robot geoms whose lowest point is within 5 mm of the lowest one in the
// start pose: what the robot stands on (its feet), whatever their names.
std::vector<char> standing_geoms(const mjModel* m, mjData* d) {
  mj_kinematics(m, d);
  std::vector<double> bottom(static_cast<size_t>(m->ngeom), INFINITY);
  double lowest = INFINITY;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == 0) continue;
    bottom[static_cast<size_t>(g)] = retarget::geom_bottom_z(m, d, g);
    lowest = std::min(lowest, bottom[static_cast<size_t>(g)]);
  }
  std::vector<char> feet(static_cast<size_t>(m->ngeom), 0);
  for (int g = 0; g < m->ngeom; ++g) feet[static_cast<size_t>(g)] = bottom[static_cast<size_t>(g)] < lowest + 0.005;
  return feet;
}

// Signed distance of p to the edge of a convex hull (positive inside);
// with fewer than three corners, minus the distance to the nearest one;
// -inf without any.
double support_margin(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p) {
  if (hull.size() >= 3) return retarget::polygon_margin(hull, p);
  double d = INFINITY;
  for (const auto& q : hull) d = std::min(d, (q - p).norm());
  return -d;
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
  const auto& tr = tf.trajectory;
  const CheckThresholds& th = opt.thresholds;
  if (tf.nq != m->nq || tf.nv != m->nv)
    throw tga::InputError(tf.robot_path, 0, "the scene's robot has nq " + std::to_string(m->nq) + ", the trajectory " + std::to_string(tf.nq));
  DataPtr dp = retarget::make_data(m);
  mjData* d = dp.get();
  const int nq = m->nq, nv = m->nv, nu = m->nu;
  // The floating base: the body of the free joint.
  const int fj = retarget::free_joint_of(m), root = fj >= 0 ? m->jnt_bodyid[fj] : -1, root_q = fj >= 0 ? m->jnt_qposadr[fj] : -1;
  // Start on the first pose, the lowest robot geom point on the floor.
  const double lift = root >= 0 ? -retarget::lowest_geom_z(m, d, tr.qpos.data()) : 0;
  mju_copy(d->qpos, tr.qpos.data(), nq);
  if (root >= 0) d->qpos[root_q + 2] += lift;
  mju_zero(d->qvel, nv);
  mj_forward(m, d);
  const std::vector<char> foot = standing_geoms(m, d);
  SelfCollision self_collision(m);
  const double control_dt = std::max(1, static_cast<int>(std::lround(1.0 / (opt.control_rate_hz * m->opt.timestep)))) * m->opt.timestep;
  const std::vector<PdGain> gains = pd_gains(m, d, foot, control_dt, opt);
  std::vector<double> torque_limit(static_cast<size_t>(nu), INFINITY);
  for (int a = 0; a < nu; ++a) {
    torque_limit[static_cast<size_t>(a)] = retarget::actuator_force_limit(m, a);
    if (opt.hardware && opt.hardware->torque_limit_nm > 0) torque_limit[static_cast<size_t>(a)] = std::min(torque_limit[static_cast<size_t>(a)], opt.hardware->torque_limit_nm);
  }
  const double start_height = root >= 0 ? d->xpos[3 * root + 2] : 0;
  const bool feedforward = opt.feedforward && static_cast<int>(tr.tau_ff.size()) == tr.frames * nu;
  const int steps_per_control = static_cast<int>(std::lround(control_dt / m->opt.timestep));
  const double total = opt.settle_s + (tr.frames - 1) / tr.rate_hz;

  BalanceReport rep;
  rep.thresholds = th;
  rep.feedforward = feedforward;
  rep.gains = gains;
  rep.self_collision_detection_copy = self_collision.uses_detection_copy();
  rep.designed_overlaps = self_collision.designed_list();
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
  std::vector<Eigen::Vector2d> support;     // this step's sole corners in contact
  std::map<int, int> foot_contacts;         // foot body -> contacts this step
  int samples = 0;
  for (double t = 0; t <= total + 1e-9 && health.pass; t += control_dt) {
    const bool dancing = t >= opt.settle_s;
    // Reference: held at the first pose while settling.
    const double tt = std::max(0.0, t - opt.settle_s) * tr.rate_hz;
    const int f = std::min(static_cast<int>(tt), tr.frames - 1);
    const double* qref = &tr.qpos[static_cast<size_t>(f * nq)];
    const double* vref = &tr.qvel[static_cast<size_t>(f * nv)];
    const double* ff = feedforward ? &tr.tau_ff[static_cast<size_t>(f * nu)] : nullptr;
    for (int a = 0; a < nu; ++a) {
      const int j = m->actuator_trnid[2 * a];
      const int qa = m->jnt_qposadr[j], va = m->jnt_dofadr[j];
      const double tau_ff = ff ? ff[a] : 0.0;
      if (m->actuator_gaintype[a] == mjGAIN_FIXED && m->actuator_biastype[a] == mjBIAS_AFFINE) {
        // Position actuator (MuJoCo's own PD): the feed-forward torque as a
        // target offset tau / kp, the compliance compensation servos use.
        d->ctrl[a] = qref[qa] + tau_ff / m->actuator_gainprm[mjNGAIN * a];
      } else {
        const PdGain& g = gains[static_cast<size_t>(a)];
        double u = tau_ff + g.kp * (qref[qa] - d->qpos[qa]) + g.kd * ((dancing ? vref[va] : 0) - d->qvel[va]);
        if (m->actuator_ctrllimited[a]) u = std::clamp(u, m->actuator_ctrlrange[2 * a], m->actuator_ctrlrange[2 * a + 1]);
        d->ctrl[a] = u;
      }
      if (dancing) {
        const double e = std::abs(qref[qa] - d->qpos[qa]);
        sq_err[static_cast<size_t>(a)] += e * e;
        max_err[static_cast<size_t>(a)] = std::max(max_err[static_cast<size_t>(a)], e);
        ref_q[static_cast<size_t>(a)].push_back(qref[qa]);
        got_q[static_cast<size_t>(a)].push_back(d->qpos[qa]);
      }
    }
    samples += dancing;
    for (int s = 0; s < steps_per_control; ++s) mj_step(m, d);
    // Numerical health first: nothing else is meaningful after a NaN.
    if (!finite(d->qpos, nq) || !finite(d->qvel, nv) || d->warning[mjWARN_BADQACC].number > 0 || d->warning[mjWARN_BADQPOS].number > 0 ||
        d->warning[mjWARN_BADQVEL].number > 0 || d->warning[mjWARN_BADCTRL].number > 0) {
      fail(health, t, "non-finite state or MuJoCo warning (bad qpos/qvel/qacc/ctrl): the run stops here");
      break;
    }
    if (root >= 0) {
      const double share = d->xpos[3 * root + 2] / start_height;
      min_height_share = std::min(min_height_share, share);
      if (share < th.min_root_height_share) fail(fall, t, "the pelvis dropped to " + std::to_string(share) + " of its height");
      const double tilt = std::acos(std::clamp(d->xmat[9 * root + 8], -1.0, 1.0));
      if (tilt > th.max_torso_tilt_rad) fail(fall, t, "the pelvis tilted " + std::to_string(tilt) + " rad");
    }
    // Floor contacts: the feet's soles in contact make the support polygon,
    // their normal forces the centre of pressure; anything else on the
    // floor is a fall.
    support.clear();
    foot_contacts.clear();
    Eigen::Vector2d cop = Eigen::Vector2d::Zero();
    double normal = 0;
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      const int g = m->geom_bodyid[con.geom1] == 0 ? con.geom2 : con.geom1;
      if (m->geom_bodyid[con.geom1] != 0 && m->geom_bodyid[con.geom2] != 0) continue;
      if (!foot[static_cast<size_t>(g)]) {
        fail(fall, t, "'" + body_name(m, m->geom_bodyid[g]) + "' touched the floor");
        continue;
      }
      retarget::geom_footprint(m, d, g, support);
      ++foot_contacts[m->geom_bodyid[g]];
      max_penetration = std::max(max_penetration, -con.dist);
      double force[6];
      mj_contactForce(m, d, c, force);
      cop += force[0] * Eigen::Vector2d(con.pos[0], con.pos[1]);
      normal += force[0];
    }
    // A foot flat on the floor (3+ contacts) stays where it was put down.
    for (auto it = planted.begin(); it != planted.end();)
      it = foot_contacts.count(it->first) ? std::next(it) : planted.erase(it);
    for (const auto& [body, n] : foot_contacts) {
      const Eigen::Vector2d at(d->xpos[3 * body], d->xpos[3 * body + 1]);
      if (n < 3) continue;
      if (!planted.count(body) || !dancing) planted[body] = at;
      const double slip = (at - planted[body]).norm();
      if (slip > max_slip) max_slip = slip;
      if (slip > th.max_foot_slip_m) fail(feet, t, "'" + body_name(m, body) + "' slipped " + std::to_string(1000 * slip) + " mm");
    }
    if (max_penetration > th.max_penetration_m) fail(feet, t, "a foot sank " + std::to_string(1000 * max_penetration) + " mm into the floor");
    if (root >= 0 && dancing) {
      const double* com = d->subtree_com + 3 * root;
      const std::vector<Eigen::Vector2d> hull = retarget::convex_hull(support);
      const double com_margin = support_margin(hull, Eigen::Vector2d(com[0], com[1]));
      min_com_margin = std::min(min_com_margin, com_margin);
      com_outside.add(com_margin < th.min_com_margin_m, control_dt);
      if (com_outside.current > th.max_outside_s) fail(balance, t, "the COM projection stayed outside the feet's support polygon");
      flight.add(normal <= 0, control_dt);
      if (normal > 0) {
        const double cop_margin = support_margin(hull, cop / normal);
        balance.value = std::min(balance.value, cop_margin);
        tipping.add(cop_margin < th.min_cop_margin_m, control_dt);
        if (tipping.current > th.max_tipping_s) fail(balance, t, "the centre of pressure stayed on the edge of the support polygon: a foot tips");
      }
      if (flight.current > th.max_tipping_s) fail(balance, t, "no foot on the floor");
    }
    check_self(m, self_collision, d, t, self);
    check_limits(m, d, t, opt, limits);
    for (int a = 0; a < nu && dancing; ++a) {
      const double share = std::abs(d->actuator_force[a]) / torque_limit[static_cast<size_t>(a)];
      peak_share = std::max(peak_share, share);
      saturated[static_cast<size_t>(a)].add(share > 0.995, control_dt);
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
  sync.value = best_lag(ref_q, got_q, control_dt, 2 * th.max_beat_lag_s);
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
    if (!finite(d->qpos, m->nq) || !finite(d->qvel, m->nv)) {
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
    check_self(m, self_collision, d, t, self);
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
