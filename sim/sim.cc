#include "sim/sim.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include "tga/error.h"

namespace sim {

namespace {

bool finite(const double* x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

// Signed margin of c in the hull of the contact points; without a
// polygon (fewer than three distinct points) minus the distance to the
// nearest point, -inf without contact.
double hull_margin(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& c) {
  const std::vector<Eigen::Vector2d> h = retarget::convex_hull(points);
  if (h.size() >= 3) return retarget::polygon_margin(h, c);
  double d = INFINITY;
  for (const auto& q : points) d = std::min(d, (q - c).norm());
  return -d;
}

void fail(Check& c, double t, const std::string& why) {
  if (c.pass) c.first_failure_s = t, c.detail = why;
  c.pass = false;
}

// Contacts: feet with the floor make the support; any other body on the
// floor is a fall; robot geoms on each other are self-collision.
void check_contacts(const mjModel* m, const mjData* d, double t, Check& fall, Check& self, std::vector<Eigen::Vector2d>* support) {
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const int b1 = m->geom_bodyid[con.geom1], b2 = m->geom_bodyid[con.geom2];
    if (b1 == 0 || b2 == 0) {
      const int body = b1 == 0 ? b2 : b1;
      const std::string name = mj_id2name(m, mjOBJ_BODY, body) ? mj_id2name(m, mjOBJ_BODY, body) : "body";
      const bool foot = name.find("foot") != std::string::npos || name.find("ankle") != std::string::npos || name.find("toe") != std::string::npos;
      if (!foot) fail(fall, t, "'" + name + "' touched the floor");
      if (support) support->emplace_back(con.pos[0], con.pos[1]);
    } else {
      const char* n1 = mj_id2name(m, mjOBJ_BODY, b1);
      const char* n2 = mj_id2name(m, mjOBJ_BODY, b2);
      self.value = std::max(self.value, -con.dist);
      fail(self, t, std::string(n1 ? n1 : "?") + " and " + (n2 ? n2 : "?") + " collide, penetration " + std::to_string(-con.dist) + " m");
    }
  }
}

void check_limits(const mjModel* m, const mjData* d, double t, const CheckThresholds& th, Check& limits) {
  for (int j = 0; j < m->njnt; ++j) {
    if (!m->jnt_limited[j] || (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE)) continue;
    const double q = d->qpos[m->jnt_qposadr[j]];
    const double excess = std::max(m->jnt_range[2 * j] - q, q - m->jnt_range[2 * j + 1]);
    limits.value = std::max(limits.value, excess);
    if (excess > th.max_joint_excess_rad) fail(limits, t, std::string(mj_id2name(m, mjOBJ_JOINT, j)) + " beyond its range");
  }
}

// The trajectory's first pose with its lowest robot geom point on the floor:
// the lift to add to the root height.
double floor_lift(const mjModel* m, mjData* d, const double* qpos) {
  mju_copy(d->qpos, qpos, m->nq);
  mj_forward(m, d);
  // Lowest point of every robot geom: box corners, capsule ends, spheres;
  // other shapes by their bounding sphere.
  double lowest = INFINITY;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == 0) continue;
    const double* x = d->geom_xpos + 3 * g;
    const double* r = d->geom_xmat + 9 * g;
    const double* sz = m->geom_size + 3 * g;
    switch (m->geom_type[g]) {
      case mjGEOM_BOX:
        lowest = std::min(lowest, x[2] - std::abs(r[6]) * sz[0] - std::abs(r[7]) * sz[1] - std::abs(r[8]) * sz[2]);
        break;
      case mjGEOM_CAPSULE:
        lowest = std::min(lowest, x[2] - std::abs(r[8]) * sz[1] - sz[0]);
        break;
      case mjGEOM_SPHERE: lowest = std::min(lowest, x[2] - sz[0]); break;
      default: lowest = std::min(lowest, x[2] - m->geom_rbound[g]);
    }
  }
  return std::isfinite(lowest) ? -lowest : 0.0;
}

}  // namespace

retarget::TrajectoryFile read_trajectory_json(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(tga::read_file(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw tga::InputError(path, 0, std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_object() || j.value("format", "") != "ginga-trajectory") throw tga::InputError(path, 0, "not a ginga trajectory (format: ginga-trajectory)");
  if (j.value("version", 0) != retarget::TrajectoryFile::kSchemaVersion)
    throw tga::InputError(path, 0, "trajectory version " + std::to_string(j.value("version", 0)) + " is not supported");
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
    t.key_times = j["key_pose_times"].get<std::vector<double>>();
    for (const char* key : {"qpos", "qvel", "qacc"}) {
      const int width = std::string(key) == "qpos" ? t.nq : t.nv;
      std::vector<double>& out = std::string(key) == "qpos" ? t.trajectory.qpos : std::string(key) == "qvel" ? t.trajectory.qvel : t.trajectory.qacc;
      const auto& rows = j[key];
      if (!rows.is_array() || static_cast<int>(rows.size()) != t.trajectory.frames)
        throw tga::InputError(path, 0, std::string("field '") + key + "': expected " + std::to_string(t.trajectory.frames) + " rows");
      for (size_t f = 0; f < rows.size(); ++f) {
        if (!rows[f].is_array() || static_cast<int>(rows[f].size()) != width)
          throw tga::InputError(path, 0, std::string("field '") + key + "[" + std::to_string(f) + "]': expected " + std::to_string(width) + " numbers");
        for (const auto& v : rows[f]) {
          if (!v.is_number()) throw tga::InputError(path, 0, std::string("field '") + key + "[" + std::to_string(f) + "]': not a number");
          out.push_back(v.get<double>());
        }
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw tga::InputError(path, 0, std::string("malformed trajectory: ") + e.what());
  }
  return t;
}

BalanceReport track_and_check(const mjModel* m, const retarget::TrajectoryFile& tf, const SimOptions& opt) {
  const auto& tr = tf.trajectory;
  if (tf.nq != m->nq || tf.nv != m->nv)
    throw tga::InputError(tf.robot_path, 0, "the scene's robot has nq " + std::to_string(m->nq) + ", the trajectory " + std::to_string(tf.nq));
  retarget::DataPtr dp = retarget::make_data(m);
  mjData* d = dp.get();
  const int nq = m->nq, nv = m->nv;
  // The floating base: the body of the free joint.
  int root = -1;
  for (int j = 0; j < m->njnt; ++j)
    if (m->jnt_type[j] == mjJNT_FREE) root = m->jnt_bodyid[j];
  // Start on the first pose, the lowest robot geom point on the floor.
  const double lift = root >= 0 ? floor_lift(m, d, tr.qpos.data()) : 0;
  std::vector<double> offset(static_cast<size_t>(nq), 0.0);
  if (root >= 0) offset[static_cast<size_t>(m->jnt_qposadr[0]) + 2] = lift;
  for (int i = 0; i < nq; ++i) d->qpos[i] = tr.qpos[static_cast<size_t>(i)] + offset[static_cast<size_t>(i)];
  mju_zero(d->qvel, nv);
  mj_forward(m, d);
  // PD gains from the reflected inertia at the start pose.
  std::vector<double> kp(static_cast<size_t>(m->nu)), kd(static_cast<size_t>(m->nu));
  const double w = 2 * M_PI * opt.natural_frequency_hz;
  for (int a = 0; a < m->nu; ++a) {
    const int dof = m->jnt_dofadr[m->actuator_trnid[2 * a]];
    const double inertia = d->qM[m->dof_Madr[dof]] + m->dof_armature[dof];
    kp[static_cast<size_t>(a)] = inertia * w * w;
    kd[static_cast<size_t>(a)] = 2 * opt.damping_ratio * inertia * w;
  }
  const double start_height = root >= 0 ? d->xpos[3 * root + 2] : 0;
  const int steps_per_control = std::max(1, static_cast<int>(std::lround(1.0 / (opt.control_rate_hz * m->opt.timestep))));
  const double total = opt.settle_s + (tr.frames - 1) / tr.rate_hz;

  BalanceReport rep;
  Check fall{"fall", true, 0, opt.thresholds.min_root_height_share, -1, ""};
  Check balance{"balance margin", true, INFINITY, opt.thresholds.min_balance_margin_m, -1, ""};
  Check self{"self-collision", true, 0, 0, -1, ""};
  Check limits{"joint limits", true, 0, opt.thresholds.max_joint_excess_rad, -1, ""};
  Check tracking{"tracking", true, 0, opt.thresholds.max_tracking_rms_rad, -1, ""};
  Check health{"numerical health", true, 0, 0, -1, ""};
  double outside_s = 0, min_height_share = INFINITY;
  std::vector<double> sq_err(static_cast<size_t>(m->nu), 0.0);
  int samples = 0;
  for (double t = 0; t <= total + 1e-9 && health.pass; t += steps_per_control * m->opt.timestep) {
    // Reference: held at the first pose while settling.
    const double tt = std::max(0.0, t - opt.settle_s) * tr.rate_hz;
    const int f = std::min(static_cast<int>(tt), tr.frames - 1);
    const double* qref = &tr.qpos[static_cast<size_t>(f * nq)];
    const double* vref = &tr.qvel[static_cast<size_t>(f * nv)];
    for (int a = 0; a < m->nu; ++a) {
      const int j = m->actuator_trnid[2 * a];
      const int qa = m->jnt_qposadr[j], va = m->jnt_dofadr[j];
      if (m->actuator_gaintype[a] == mjGAIN_FIXED && m->actuator_biastype[a] == mjBIAS_AFFINE) {
        d->ctrl[a] = qref[qa];  // position actuator: MuJoCo's own PD
      } else {
        double u = kp[static_cast<size_t>(a)] * (qref[qa] - d->qpos[qa]) + kd[static_cast<size_t>(a)] * ((t < opt.settle_s ? 0 : vref[va]) - d->qvel[va]);
        if (m->actuator_ctrllimited[a]) u = std::clamp(u, m->actuator_ctrlrange[2 * a], m->actuator_ctrlrange[2 * a + 1]);
        d->ctrl[a] = u;
      }
      if (t >= opt.settle_s) sq_err[static_cast<size_t>(a)] += (qref[qa] - d->qpos[qa]) * (qref[qa] - d->qpos[qa]);
    }
    if (t >= opt.settle_s) ++samples;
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
      if (share < opt.thresholds.min_root_height_share) fail(fall, t, "the pelvis dropped to " + std::to_string(share) + " of its height");
      const double tilt = std::acos(std::clamp(d->xmat[9 * root + 8], -1.0, 1.0));
      if (tilt > opt.thresholds.max_torso_tilt_rad) fail(fall, t, "the pelvis tilted " + std::to_string(tilt) + " rad");
    }
    std::vector<Eigen::Vector2d> support;
    check_contacts(m, d, t, fall, self, &support);
    if (root >= 0 && t >= opt.settle_s) {
      const double* com = d->subtree_com + 3 * root;
      const double margin = hull_margin(support, Eigen::Vector2d(com[0], com[1]));
      balance.value = std::min(balance.value, margin);
      if (margin < opt.thresholds.min_balance_margin_m) {
        outside_s += steps_per_control * m->opt.timestep;
        if (outside_s > opt.thresholds.max_outside_s) fail(balance, t, "the COM projection left the support polygon of the feet");
      }
    }
    check_limits(m, d, t, opt.thresholds, limits);
  }
  fall.value = min_height_share;
  for (int a = 0; a < m->nu; ++a) {
    const double rms = samples ? std::sqrt(sq_err[static_cast<size_t>(a)] / samples) : 0;
    if (rms > tracking.value) tracking.value = rms, tracking.detail = std::string("worst joint: ") + mj_id2name(m, mjOBJ_ACTUATOR, a);
  }
  tracking.pass = tracking.value <= opt.thresholds.max_tracking_rms_rad;
  rep.checks = {fall, balance, self, limits, tracking, health};
  for (const auto& c : rep.checks) rep.pass = rep.pass && c.pass;
  rep.simulated_s = d->time;
  return rep;
}

BalanceReport kinematic_check(const mjModel* m, const retarget::TrajectoryFile& tf, const SimOptions& opt) {
  const auto& tr = tf.trajectory;
  if (tf.nq != m->nq) throw tga::InputError(tf.robot_path, 0, "the scene's robot has nq " + std::to_string(m->nq) + ", the trajectory " + std::to_string(tf.nq));
  retarget::DataPtr dp = retarget::make_data(m);
  mjData* d = dp.get();
  int root_q = -1;
  for (int j = 0; j < m->njnt; ++j)
    if (m->jnt_type[j] == mjJNT_FREE) root_q = m->jnt_qposadr[j];
  const double lift = root_q >= 0 ? floor_lift(m, d, tr.qpos.data()) : 0;
  BalanceReport rep;
  Check floor{"floor contact", true, 0, 0, -1, ""};
  Check self{"self-collision", true, 0, 0, -1, ""};
  Check limits{"joint limits", true, 0, opt.thresholds.max_joint_excess_rad, -1, ""};
  Check health{"numerical health", true, 0, 0, -1, ""};
  for (int f = 0; f < tr.frames; ++f) {
    const double t = f / tr.rate_hz;
    mju_copy(d->qpos, &tr.qpos[static_cast<size_t>(f * m->nq)], m->nq);
    if (!finite(d->qpos, m->nq)) {
      fail(health, t, "non-finite qpos in the trajectory");
      break;
    }
    if (root_q >= 0) d->qpos[root_q + 2] += lift;
    mj_fwdPosition(m, d);
    check_contacts(m, d, t, floor, self, nullptr);
    check_limits(m, d, t, opt.thresholds, limits);
  }
  rep.checks = {floor, self, limits, health};
  for (const auto& c : rep.checks) rep.pass = rep.pass && c.pass;
  rep.simulated_s = 0;
  return rep;
}

std::string format_report_json(const BalanceReport& r, const retarget::TrajectoryFile& t, const std::string& scene) {
  nlohmann::json j;
  j["format"] = "ginga-check-report";
  j["version"] = BalanceReport::kSchemaVersion;
  j["pass"] = r.pass;
  j["scene"] = scene;
  j["robot"] = {{"file", t.robot_path}, {"sha256", t.robot_sha256}};
  j["seed"] = t.seed;
  j["simulated_s"] = r.simulated_s;
  for (const auto& c : r.checks)
    j["checks"].push_back({{"name", c.name}, {"pass", c.pass}, {"value", std::isfinite(c.value) ? c.value : 0.0}, {"threshold", c.threshold},
                           {"first_failure_s", c.first_failure_s}, {"detail", c.detail}});
  return j.dump(2) + "\n";
}

}  // namespace sim
