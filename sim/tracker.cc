#include "sim/tracker.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "retarget/actuator.h"
#include "retarget/balance.h"
#include "tga/error.h"

namespace sim {

namespace {

// Signed distance of p to the edge of a convex hull (positive inside);
// with fewer than three corners, minus the distance to the nearest one;
// -inf without any.
double support_margin(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p) {
  if (hull.size() >= 3) return retarget::polygon_margin(hull, p);
  double d = INFINITY;
  for (const auto& q : hull) d = std::min(d, (q - p).norm());
  return -d;
}

}  // namespace

SelfCollision::SelfCollision(const mjModel* m) : m_(m) {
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

void SelfCollision::contacts(const mjData* d, std::vector<Contact>& out) {
  out.clear();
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
    out.push_back({key.first, key.second, -src->contact[c].dist});
  }
}

std::string SelfCollision::designed_list() const {
  std::string out;
  for (const auto& [a, b] : designed_)
    out += (out.empty() ? "" : ", ") + retarget::body_name(m_, a) + "/" + retarget::body_name(m_, b);
  return out;
}

std::pair<int, int> SelfCollision::pair_of(const mjContact& con) const {
  const int a = m_->geom_bodyid[con.geom1], b = m_->geom_bodyid[con.geom2];
  return a == 0 || b == 0 ? std::pair{0, 0} : std::pair{std::min(a, b), std::max(a, b)};
}

bool finite_state(const mjModel* m, const mjData* d) {
  auto finite = [](const double* x, int n) { return std::all_of(x, x + n, [](double v) { return std::isfinite(v); }); };
  return finite(d->qpos, m->nq) && finite(d->qvel, m->nv);
}

std::vector<char> standing_geoms(const mjModel* m, mjData* d) {
  mj_kinematics(m, d);
  std::vector<double> bottom(static_cast<size_t>(m->ngeom), INFINITY);
  double lowest = INFINITY;
  for (int g = 0; g < m->ngeom; ++g) {
    if (!retarget::collides_with_floor(m, g)) continue;
    bottom[static_cast<size_t>(g)] = retarget::geom_bottom_z(m, d, g);
    lowest = std::min(lowest, bottom[static_cast<size_t>(g)]);
  }
  // A foot is every floor-colliding geom of a body that stands: its heel or
  // toe touching later is the foot rolling, not a fall.
  std::set<int> foot_bodies;
  for (int g = 0; g < m->ngeom; ++g)
    if (bottom[static_cast<size_t>(g)] < lowest + 0.005) foot_bodies.insert(m->geom_bodyid[g]);
  std::vector<char> feet(static_cast<size_t>(m->ngeom), 0);
  for (int g = 0; g < m->ngeom; ++g)
    feet[static_cast<size_t>(g)] =
        std::isfinite(bottom[static_cast<size_t>(g)]) && foot_bodies.count(m->geom_bodyid[g]);
  return feet;
}

Tracker::Tracker(const mjModel* m, const retarget::TrajectoryFile& tf, const SimOptions& opt)
    : m_(m), tf_(tf), opt_(opt), d_(retarget::make_data(m)), self_(m) {
  const auto& tr = tf.trajectory;
  retarget::require_matches_robot(m, tf, tf.robot_path);
  if (tr.frames < 1) throw tga::InputError(tf.robot_path, 0, "the trajectory has no frames");
  mjData* d = d_.get();
  const int fj = retarget::free_joint_of(m);
  root_ = fj >= 0 ? m->jnt_bodyid[fj] : -1;
  root_q_ = fj >= 0 ? m->jnt_qposadr[fj] : -1;
  lift_ = retarget::put_on_floor(m, d, tr.qpos.data());
  mju_zero(d->qvel, m->nv);
  mj_forward(m, d);
  foot_ = standing_geoms(m, d);
  place_soles();
  control_dt_ =
      std::max(1, static_cast<int>(std::lround(1.0 / (opt.control_rate_hz * m->opt.timestep)))) * m->opt.timestep;
  steps_per_control_ = static_cast<int>(std::lround(control_dt_ / m->opt.timestep));
  gains_ = pd_gains(m, d, foot_, control_dt_, opt);
  for (int a = 0; a < m->nu; ++a) {
    actuators_.push_back(retarget::actuator_model(m, a));
    if (!actuators_.back().drivable())
      throw tga::InputError(tf.robot_path, 0,
                            "actuator '" + actuators_.back().name + "': a " +
                                retarget::actuator_kind_name(actuators_.back().kind) +
                                (actuators_.back().joint < 0 ? " without a joint transmission" : "") +
                                "; ginga drives joint motors and position servos");
    torque_limit_.push_back(retarget::joint_torque_limit_nm(m, a, opt.hardware ? opt.hardware->torque_limit_nm : 0));
  }
  start_height_ = root_ >= 0 ? d->xpos[3 * root_ + 2] : 0;
  feedforward_ = opt.feedforward && opt.command == retarget::CommandKind::full &&
                 static_cast<int>(tr.tau_ff.size()) == tr.frames * m->nu;
  latency_ = opt.latency_periods + opt.disturbance.extra_latency_periods;
  rng_.seed(opt.disturbance.noise_seed);
  in_flight_.assign(static_cast<size_t>((latency_ + 1) * m->nu), 0.0);
  total_s_ = opt.settle_s + (tr.frames - 1) / tr.rate_hz;
  for (auto* v : {&last_.q_ref, &last_.q, &last_.torque_share, &last_.joint_torque_nm, &last_.joint_speed})
    v->assign(static_cast<size_t>(m->nu), 0.0);
}

void Tracker::place_soles() {
  const mjData* d = d_.get();
  std::map<int, std::pair<Eigen::Vector3d, int>> sum;  // foot body -> sum of its geoms' centres, count
  double floor_z = INFINITY;
  for (int g = 0; g < m_->ngeom; ++g) {
    if (!foot_[static_cast<size_t>(g)]) continue;
    auto& [c, n] = sum.try_emplace(m_->geom_bodyid[g], Eigen::Vector3d::Zero(), 0).first->second;
    c += Eigen::Vector3d(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]), ++n;
    floor_z = std::min(floor_z, retarget::geom_bottom_z(m_, d, g));
  }
  for (const auto& [body, cn] : sum) {
    Eigen::Vector3d p = cn.first / cn.second;
    p.z() = floor_z;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(d->xmat + 9 * body);
    sole_[body] =
        r.transpose() * (p - Eigen::Vector3d(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]));
  }
}

Eigen::Vector2d Tracker::sole_point(int body) const {
  const mjData* d = d_.get();
  const auto it = sole_.find(body);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(d->xmat + 9 * body);
  const Eigen::Vector3d p = Eigen::Vector3d(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]) +
                            (it == sole_.end() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(r * it->second));
  return p.head<2>();
}

void Tracker::measure_base(const double* qref, ControlStep& s) const {
  const double* q = d_->qpos + root_q_;
  const double* r = qref + root_q_;
  s.base_position_error_m = std::hypot(q[0] - r[0], q[1] - r[1], q[2] - r[2] - lift_);
  const double dot = std::abs(q[3] * r[3] + q[4] * r[4] + q[5] * r[5] + q[6] * r[6]) /
                     std::sqrt(mju_dot(q + 3, q + 3, 4) * mju_dot(r + 3, r + 3, 4));
  s.base_orientation_error_rad = 2 * std::acos(std::min(1.0, dot));
}

// The controller's command from the state it measures (with the rollout's
// sensor noise), for the reference frame f, into ctrl.
void Tracker::command(int f, ControlStep& s, double* ctrl) {
  const mjModel* m = m_;
  const mjData* d = d_.get();
  const auto& tr = tf_.trajectory;
  const double* qref = &tr.qpos[static_cast<size_t>(f * m->nq)];
  const double* vref = &tr.qvel[static_cast<size_t>(f * m->nv)];
  const double* ff = feedforward_ ? &tr.tau_ff[static_cast<size_t>(f * m->nu)] : nullptr;
  const bool velocity_ref = s.dancing && opt_.command == retarget::CommandKind::full;
  const Disturbance& dist = opt_.disturbance;
  s.max_tracking_error_rad = 0;
  for (int a = 0; a < m->nu; ++a) {
    const retarget::ActuatorModel& act = actuators_[static_cast<size_t>(a)];
    const int qa = m->jnt_qposadr[act.joint], va = m->jnt_dofadr[act.joint];
    const double tau_ff = ff ? ff[a] : 0.0;  // actuator units (joint torque / gear)
    if (act.kind == retarget::ActuatorKind::position_servo) {
      // The servo's own PD: the feed-forward as a target offset, the
      // compliance compensation servos use.
      ctrl[a] = retarget::servo_ctrl(act, qref[qa], tau_ff);
    } else {
      const double q = d->qpos[qa] + (dist.position_noise_rad > 0 ? dist.position_noise_rad * noise_(rng_) : 0);
      const double dq = d->qvel[va] + (dist.velocity_noise_rad_s > 0 ? dist.velocity_noise_rad_s * noise_(rng_) : 0);
      const PdGain& g = gains_[static_cast<size_t>(a)];
      const double feedback =
          dist.kp_scale * g.kp * (qref[qa] - q) + dist.kd_scale * g.kd * ((velocity_ref ? vref[va] : 0) - dq);
      ctrl[a] = retarget::motor_ctrl(act, act.gear * tau_ff + feedback);
    }
    s.q_ref[static_cast<size_t>(a)] = qref[qa];
    s.q[static_cast<size_t>(a)] = d->qpos[qa];
    s.max_tracking_error_rad = std::max(s.max_tracking_error_rad, std::abs(qref[qa] - d->qpos[qa]));
  }
}

// The command reaches the actuators latency periods late (until then they
// hold the first one): commands in flight in a ring of latency + 1 slots.
void Tracker::command_with_latency(int f, ControlStep& s) {
  const int slots = latency_ + 1, nu = m_->nu;
  command(f, s, &in_flight_[static_cast<size_t>(period_ % slots * nu)]);
  const long sent = std::max(0L, period_ - latency_);
  mju_copy(d_->ctrl, &in_flight_[static_cast<size_t>(sent % slots * nu)], nu);
  ++period_;
}

void Tracker::push(double t) {
  const Disturbance& dist = opt_.disturbance;
  if (root_ < 0 || dist.push_at_s < 0) return;
  const double dance_t = t - opt_.settle_s;
  const bool on = dance_t >= dist.push_at_s && dance_t < dist.push_at_s + dist.push_duration_s;
  for (int i = 0; i < 3; ++i) d_->xfrc_applied[6 * root_ + i] = on ? dist.push_force_n[i] : 0;
}

const ControlStep& Tracker::step() {
  const mjModel* m = m_;
  mjData* d = d_.get();
  const auto& tr = tf_.trajectory;
  ControlStep& s = last_;
  s.t = t_;
  s.dancing = t_ >= opt_.settle_s;
  // Reference: held at the first pose while settling.
  const double tt = std::max(0.0, t_ - opt_.settle_s) * tr.rate_hz;
  const int f = std::min(static_cast<int>(tt), tr.frames - 1);
  const double* qref = &tr.qpos[static_cast<size_t>(f * m->nq)];
  command_with_latency(f, s);
  push(t_);
  for (int k = 0; k < steps_per_control_; ++k) mj_step(m, d);
  t_ += control_dt_;
  // Numerical health first: nothing else is meaningful after a NaN.
  s.healthy = finite_state(m, d) && d->warning[mjWARN_BADQACC].number == 0 && d->warning[mjWARN_BADQPOS].number == 0 &&
              d->warning[mjWARN_BADQVEL].number == 0 && d->warning[mjWARN_BADCTRL].number == 0;
  if (!s.healthy) return s;
  if (root_ >= 0) {
    s.root_height_share = d->xpos[3 * root_ + 2] / start_height_;
    s.torso_tilt_rad = std::acos(std::clamp(d->xmat[9 * root_ + 8], -1.0, 1.0));
    measure_base(qref, s);
  }
  // Floor contacts: the feet's soles in contact make the support polygon,
  // their normal forces the centre of pressure.
  corners_.clear();
  s.foot_contacts.clear();
  s.floor_bodies.clear();
  s.max_penetration_m = 0;
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();
  s.normal_force = 0;
  // A geom's footprint once per period however many contacts it has: the
  // same points again would leave the hull as it is (the monotone chain
  // drops repeated points), only slower.
  footprinted_.assign(static_cast<size_t>(m->ngeom), 0);
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    if (m->geom_bodyid[con.geom1] != 0 && m->geom_bodyid[con.geom2] != 0) continue;
    const int g = m->geom_bodyid[con.geom1] == 0 ? con.geom2 : con.geom1;
    if (!foot_[static_cast<size_t>(g)]) {
      s.floor_bodies.push_back(m->geom_bodyid[g]);
      continue;
    }
    if (!footprinted_[static_cast<size_t>(g)]) retarget::geom_footprint(m, d, g, corners_);
    footprinted_[static_cast<size_t>(g)] = 1;
    ++s.foot_contacts[m->geom_bodyid[g]];
    s.max_penetration_m = std::max(s.max_penetration_m, -con.dist);
    double force[6];
    mj_contactForce(m, d, c, force);
    cop += force[0] * Eigen::Vector2d(con.pos[0], con.pos[1]);
    s.normal_force += force[0];
  }
  s.support = retarget::convex_hull(corners_);
  if (root_ >= 0) {
    const double* com = d->subtree_com + 3 * root_;
    s.com = Eigen::Vector2d(com[0], com[1]);
    s.com_margin_m = support_margin(s.support, s.com);
  }
  s.cop = s.normal_force > 0 ? Eigen::Vector2d(cop / s.normal_force) : s.com;
  s.cop_margin_m = s.normal_force > 0 ? support_margin(s.support, s.cop) : -INFINITY;
  self_.contacts(d, s.self_contacts);
  s.peak_torque_share = 0;
  for (int a = 0; a < m->nu; ++a) {
    const double share = std::abs(actuators_[static_cast<size_t>(a)].gear * d->actuator_force[a]) /
                         torque_limit_[static_cast<size_t>(a)];
    s.torque_share[static_cast<size_t>(a)] = share;
    s.joint_torque_nm[static_cast<size_t>(a)] = actuators_[static_cast<size_t>(a)].gear * d->actuator_force[a];
    s.joint_speed[static_cast<size_t>(a)] = d->qvel[m->jnt_dofadr[actuators_[static_cast<size_t>(a)].joint]];
    s.peak_torque_share = std::max(s.peak_torque_share, share);
  }
  return s;
}

}  // namespace sim
