#include "retarget/balance.h"

#include <algorithm>
#include <cmath>

#include "retarget/mujoco_compat.h"
#include "tga/error.h"

namespace retarget {

namespace {

// The point of the support polygon shrunk by `margin` nearest to p (p itself
// when inside): the ZMP's target.
Eigen::Vector2d clamp_into(const std::vector<Eigen::Vector2d>& hull, double margin, const Eigen::Vector2d& p) {
  Eigen::Vector2d q = p;
  // Convex: pull back across every violated (shrunk) edge, twice for corners.
  for (int pass = 0; pass < 2; ++pass)
    for (size_t i = 0; i < hull.size(); ++i) {
      const Eigen::Vector2d a = hull[i], e = (hull[(i + 1) % hull.size()] - a).normalized();
      const Eigen::Vector2d inward(-e.y(), e.x());
      const double inside = inward.dot(q - a) - margin;
      if (inside < 0) q -= inside * inward;
    }
  return q;
}

// Solves -k x[i-1] + (1 + 2k) x[i] - k x[i+1] = e[i], x[-1] = x[n] = 0
// (Thomas algorithm; diagonally dominant, so stable).
std::vector<double> solve_cart_table(const std::vector<double>& e, double k) {
  const size_t n = e.size();
  std::vector<double> c(n), x(n);
  double prev_c = 0, prev_x = 0;
  for (size_t i = 0; i < n; ++i) {
    const double den = (1 + 2 * k) + k * prev_c;
    c[i] = -k / den;
    x[i] = (e[i] + k * prev_x) / den;
    prev_c = c[i], prev_x = x[i];
  }
  for (size_t i = n - 1; i-- > 0;) x[i] -= c[i] * x[i + 1];
  return x;
}

}  // namespace

namespace {

// A copy of the model with constraints off: inverse dynamics then puts the
// whole ground wrench the motion needs on the floating base.
ModelPtr inverse_model(const mjModel* m) {
  ModelPtr copy(mj_copyModel(nullptr, m));
  copy->opt.disableflags |= mjDSBL_CONSTRAINT;
  return copy;
}

void set_frame(const mjModel* m, mjData* d, const JointTrajectory& tr, int f) {
  mju_copy(d->qpos, &tr.qpos[static_cast<size_t>(f * m->nq)], m->nq);
  mju_copy(d->qvel, &tr.qvel[static_cast<size_t>(f * m->nv)], m->nv);
  mju_copy(d->qacc, &tr.qacc[static_cast<size_t>(f * m->nv)], m->nv);
}

// The wrench on the floating base after mj_inverse, in world axes: force,
// and torque about `origin` (the base body's origin).
struct BaseWrench {
  Vec3 force, torque, origin;
};
BaseWrench base_wrench(const mjModel* m, const mjData* d, int free_joint) {
  const int va = m->jnt_dofadr[free_joint], body = m->jnt_bodyid[free_joint];
  // Free joint: force in world axes, torque in the body's axes.
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rot(d->xmat + 9 * body);
  return {Vec3(d->qfrc_inverse[va], d->qfrc_inverse[va + 1], d->qfrc_inverse[va + 2]),
          rot * Vec3(d->qfrc_inverse[va + 3], d->qfrc_inverse[va + 4], d->qfrc_inverse[va + 5]),
          Vec3(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2])};
}

// Where on the floor z = floor_z the wrench has no horizontal moment:
// torque + (origin - p) x force has zero x and y.
// Undefined (NaN) when the floor would carry less than min_fz: a motion
// that lifts the robot (or needs the floor to pull) has no ZMP.
Eigen::Vector2d zmp_of(const BaseWrench& w, double floor_z, double min_fz) {
  const double h = w.origin.z() - floor_z, fz = w.force.z();
  if (!(fz > min_fz)) return {NAN, NAN};
  return {w.origin.x() - (w.torque.y() + h * w.force.x()) / fz, w.origin.y() - (h * w.force.y() - w.torque.x()) / fz};
}

}  // namespace

bool newton_euler_suffices(const mjModel* m, int free_joint) {
  const int va = m->jnt_dofadr[free_joint];
  for (int k = 0; k < 6; ++k)
    if (m->dof_armature[va + k] != 0 || m->dof_damping[va + k] != 0 || m->dof_frictionloss[va + k] != 0) return false;
  return m->jnt_stiffness[free_joint] == 0 && m->opt.density == 0 && m->opt.viscosity == 0 &&
         !has_gravity_compensation(m);
}

namespace {

// d->qfrc_inverse's free-joint dofs for frame f (and the kinematics).
void base_inverse_dynamics(const mjModel* m, mjData* d, const JointTrajectory& tr, int f, bool newton_euler) {
  set_frame(m, d, tr, f);
  if (!newton_euler) return mj_inverse(m, d);
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_comVel(m, d);
  mj_rne(m, d, 1, d->qfrc_inverse);
}

}  // namespace

std::vector<Eigen::Vector2d> zero_moment_points(const mjModel* m_in, const JointTrajectory& tr, double floor_z) {
  const int fj = free_joint_of(m_in);
  if (fj < 0) throw tga::InputError("", 0, "the ZMP needs a floating base (free joint)");
  const ModelPtr m = inverse_model(m_in);
  DataPtr d = make_data(m.get());
  std::vector<Eigen::Vector2d> out(static_cast<size_t>(tr.frames));
  double weight = 0;
  for (int b = 1; b < m->nbody; ++b) weight += m->body_mass[b] * -m->opt.gravity[2];
  const bool newton_euler = newton_euler_suffices(m.get(), fj);
  for (int f = 0; f < tr.frames; ++f) {
    base_inverse_dynamics(m.get(), d.get(), tr, f, newton_euler);
    out[static_cast<size_t>(f)] = zmp_of(base_wrench(m.get(), d.get(), fj), floor_z, 0.01 * weight);
  }
  return out;
}

std::vector<double> feedforward_torques(const RobotModel& model, const JointTrajectory& tr) {
  const mjModel* m_in = model.m;
  const Morphology& robot = model.morphology;
  const int nu = m_in->nu, nv = m_in->nv;
  std::vector<double> tau(static_cast<size_t>(tr.frames * nu), 0.0);
  if (robot.free_joint < 0) {  // fixed base: the world takes any wrench
    const ModelPtr m = inverse_model(m_in);
    DataPtr d = make_data(m.get());
    for (int f = 0; f < tr.frames; ++f) {
      set_frame(m.get(), d.get(), tr, f);
      mj_inverse(m.get(), d.get());
      for (int a = 0; a < nu; ++a)
        if (m->actuator_trntype[a] == mjTRN_JOINT)
          tau[static_cast<size_t>(f * nu + a)] =
              d->qfrc_inverse[m->jnt_dofadr[m->actuator_trnid[2 * a]]] / m->actuator_gear[6 * a];
    }
    return tau;
  }
  const auto soles = foot_soles(model);
  const ModelPtr m = inverse_model(m_in);
  DataPtr d = make_data(m.get());
  const double floor_z = lowest_geom_z(m.get(), d.get(), robot.stand_qpos.data());
  // Each sole's centre on the floor as a point of its first body.
  std::array<Vec3, 2> local;
  mj_kinematics(m.get(), d.get());
  for (int s = 0; s < 2; ++s) {
    const int b = soles[static_cast<size_t>(s)].bodies.front();
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(d->xmat + 9 * b);
    const Vec3 w(soles[static_cast<size_t>(s)].centre.x(), soles[static_cast<size_t>(s)].centre.y(), floor_z);
    local[static_cast<size_t>(s)] = r.transpose() * (w - Vec3(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]));
  }
  std::vector<double> jacp(static_cast<size_t>(3 * nv)), jacr(static_cast<size_t>(3 * nv)),
      qfrc(static_cast<size_t>(nv)), tmp(static_cast<size_t>(nv));
  for (int f = 0; f < tr.frames; ++f) {
    set_frame(m.get(), d.get(), tr, f);
    mj_inverse(m.get(), d.get());
    const BaseWrench w = base_wrench(m.get(), d.get(), robot.free_joint);
    const Eigen::Vector2d p =
        zmp_of(w, floor_z, 0);  // undefined only when the floor carries nothing: then split evenly
    std::array<Vec3, 2> c;
    std::array<double, 2> share{0, 0};
    for (int s = 0; s < 2; ++s) {
      const int b = soles[static_cast<size_t>(s)].bodies.front();
      c[static_cast<size_t>(s)] = body_point(d.get(), b, local[static_cast<size_t>(s)]);
      share[static_cast<size_t>(s)] = c[static_cast<size_t>(s)].z() < floor_z + 0.005 ? 1.0 : 0.0;  // on the floor
    }
    // The ground wrench shared by where the ZMP lies between the soles
    // (Kajita et al., Introduction to Humanoid Robotics, 4.4).
    if (share[0] > 0 && share[1] > 0) {
      const Eigen::Vector2d a = c[0].head<2>(), b = c[1].head<2>();
      share[0] =
          p.allFinite() ? std::clamp((p - b).dot(a - b) / std::max((a - b).squaredNorm(), 1e-12), 0.0, 1.0) : 0.5;
      share[1] = 1 - share[0];
    }
    const Eigen::Vector2d mid = share[0] * c[0].head<2>() + share[1] * c[1].head<2>();
    const Vec3 zmp(p.x(), p.y(), floor_z);
    const double yaw_moment = (w.torque + (w.origin - zmp).cross(w.force)).z();
    mju_copy(qfrc.data(), d->qfrc_inverse, nv);
    for (int s = 0; s < 2; ++s) {
      if (share[static_cast<size_t>(s)] == 0) continue;
      // This foot's share acts at its sole centre moved by the ZMP's offset
      // from the shares' mean: the shares then add up to the whole wrench.
      Vec3 at = c[static_cast<size_t>(s)];
      at.head<2>() += p - mid;
      at.z() = floor_z;
      mj_jac(m.get(), d.get(), jacp.data(), jacr.data(), at.data(), soles[static_cast<size_t>(s)].bodies.front());
      const Vec3 force = share[static_cast<size_t>(s)] * w.force,
                 moment(0, 0, share[static_cast<size_t>(s)] * yaw_moment);
      mju_mulMatTVec(tmp.data(), jacp.data(), force.data(), 3, nv);
      for (int i = 0; i < nv; ++i) qfrc[static_cast<size_t>(i)] -= tmp[static_cast<size_t>(i)];
      mju_mulMatTVec(tmp.data(), jacr.data(), moment.data(), 3, nv);
      for (int i = 0; i < nv; ++i) qfrc[static_cast<size_t>(i)] -= tmp[static_cast<size_t>(i)];
    }
    for (int a = 0; a < nu; ++a)
      if (m->actuator_trntype[a] == mjTRN_JOINT)
        tau[static_cast<size_t>(f * nu + a)] =
            qfrc[static_cast<size_t>(m->jnt_dofadr[m->actuator_trnid[2 * a]])] / m->actuator_gear[6 * a];
  }
  return tau;
}

void scale_amplitude(const mjModel* m, JointTrajectory& tr, double k) {
  if (tr.frames == 0 || k == 1) return;
  scale_amplitude(m, tr, std::vector<double>(static_cast<size_t>(tr.frames), k));
}

void scale_amplitude(const mjModel* m, JointTrajectory& tr, const std::vector<double>& gain) {
  const int nq = m->nq, n = tr.frames;
  if (n == 0) return;
  Eigen::MatrixXd rows =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(tr.qpos.data(), n, nq);
  scale_about_mean(m, rows, Eigen::Map<const Eigen::VectorXd>(gain.data(), n));
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(tr.qpos.data(), n, nq) = rows;
  fill_derivatives(m, tr);
}

namespace {

// Stepping: each frame's support polygon (the hull of the soles in stance
// at their footprints) and its ZMP margin target.
struct FramePolygons {
  std::vector<std::vector<Eigen::Vector2d>> hull;
  std::vector<double> margin;
};
FramePolygons frame_polygons(const RobotModel& model, const FootTrack& track, double share) {
  const auto soles = foot_soles(model);
  FramePolygons out;
  for (const auto& poses : track) {
    std::vector<Eigen::Vector2d> pts;
    for (size_t side = 0; side < 2; ++side) {
      if (!poses[side].stance) continue;
      const Eigen::Vector2d ankle =
          model.morphology.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>();
      const Eigen::Rotation2Dd turn(poses[side].footprint.yaw_rad);
      for (const auto& p : soles[side].hull) pts.push_back(poses[side].footprint.at + turn * (p - ankle));
    }
    out.hull.push_back(convex_hull(pts));
    out.margin.push_back(share * polygon_inner_radius(out.hull.back()));
  }
  return out;
}

}  // namespace

BalanceFilterResult balance_filter(const RobotModel& model, JointTrajectory& tr, const BalanceFilterOptions& opt,
                                   const FootTrack* steps) {
  const mjModel* m = model.m;
  const Morphology& robot = model.morphology;
  BalanceFilterResult res;
  if (robot.free_joint < 0 || tr.frames < 3) return res;
  const auto hull = stand_support_polygon(model);
  const double inner = polygon_inner_radius(hull);
  const double margin = opt.zmp_margin_share * inner, max_shift = opt.max_shift_share * inner;
  const FramePolygons frames = steps ? frame_polygons(model, *steps, opt.zmp_margin_share) : FramePolygons{};
  res.zmp_margin_target_m = margin;
  Configuration config(model);
  const double floor_z = lowest_geom_z(m, config.data(), robot.stand_qpos.data());
  const int nq = m->nq, qa = m->jnt_qposadr[robot.free_joint];
  const double dt = 1 / tr.rate_hz;
  // An undefined ZMP counts as outside (no shift of the pelvis brings it in).
  auto measure = [&](const JointTrajectory& t, std::vector<Eigen::Vector2d>& excess, double& min_margin,
                     double& outside) {
    const auto zmp = zero_moment_points(m, t, floor_z);
    min_margin = INFINITY, outside = 0, res.zmp_undefined_s = 0;
    excess.resize(zmp.size());
    for (size_t f = 0; f < zmp.size(); ++f) {
      if (!zmp[f].allFinite()) {
        outside += dt, res.zmp_undefined_s += dt, excess[f].setZero();
        continue;
      }
      const auto& h = steps ? frames.hull[f] : hull;
      const double mg = polygon_margin(h, zmp[f]);
      // Stepping: each frame against its own target, reported on the stand's scale.
      min_margin = std::min(min_margin, steps ? mg - frames.margin[f] + margin : mg);
      if (mg < 0) outside += dt;
      excess[f] = clamp_into(h, steps ? frames.margin[f] : margin, zmp[f]) - zmp[f];
    }
  };
  // COM height above the floor, mean over the dance: the cart-table's z.
  double z_com = 0;
  for (int f = 0; f < tr.frames; ++f) {
    config.update(&tr.qpos[static_cast<size_t>(f * nq)]);
    mj_comPos(m, config.data());
    z_com += (config.data()->subtree_com[3 * robot.root_body + 2] - floor_z) / tr.frames;
  }
  const double k = z_com / 9.81 / (dt * dt);
  std::vector<Eigen::Vector2d> excess;
  measure(tr, excess, res.zmp_margin_before_m, res.outside_before_s);
  const JointTrajectory original = tr;
  for (double amplitude = 1;; amplitude *= opt.amplitude_step) {
    amplitude = std::max(amplitude, opt.min_amplitude);
    tr = original;
    if (amplitude < 1) {
      scale_amplitude(m, tr, amplitude);
      if (steps) {  // the pelvis keeps the steps' travel
        for (int f = 0; f < tr.frames; ++f)
          for (int c = 0; c < 2; ++c)
            tr.qpos[static_cast<size_t>(f * nq + qa + c)] = original.qpos[static_cast<size_t>(f * nq + qa + c)];
        fill_derivatives(m, tr);
      }
      plant_feet(model, tr, steps);
    }
    res.amplitude = amplitude;
    res.passes = 0;
    measure(tr, excess, res.zmp_margin_after_m, res.outside_after_s);
    std::vector<double> total_x(static_cast<size_t>(tr.frames), 0.0), total_y = total_x;
    for (int pass = 0; pass < opt.passes && res.zmp_margin_after_m < margin - 1e-4; ++pass) {
      std::vector<double> ex(excess.size()), ey(excess.size());
      for (size_t f = 0; f < excess.size(); ++f) ex[f] = excess[f].x(), ey[f] = excess[f].y();
      const auto dx = solve_cart_table(ex, k), dy = solve_cart_table(ey, k);
      const JointTrajectory last = tr;
      for (int f = 0; f < tr.frames; ++f) {
        tr.qpos[static_cast<size_t>(f * nq + qa)] += dx[static_cast<size_t>(f)];
        tr.qpos[static_cast<size_t>(f * nq + qa + 1)] += dy[static_cast<size_t>(f)];
        total_x[static_cast<size_t>(f)] += dx[static_cast<size_t>(f)],
            total_y[static_cast<size_t>(f)] += dy[static_cast<size_t>(f)];
      }
      const double last_margin = res.zmp_margin_after_m, last_outside = res.outside_after_s;
      plant_feet(model, tr, steps);  // also refreshes qvel and qacc
      measure(tr, excess, res.zmp_margin_after_m, res.outside_after_s);
      if (res.zmp_margin_after_m <
          last_margin) {  // the legs' re-solve made it worse (an IK branch change): keep the last
        tr = last;
        res.zmp_margin_after_m = last_margin, res.outside_after_s = last_outside;
        for (int f = 0; f < tr.frames; ++f)
          total_x[static_cast<size_t>(f)] -= dx[static_cast<size_t>(f)],
              total_y[static_cast<size_t>(f)] -= dy[static_cast<size_t>(f)];
        break;
      }
      res.passes = pass + 1;
    }
    res.max_shift_m = 0;
    for (int f = 0; f < tr.frames; ++f)
      res.max_shift_m =
          std::max(res.max_shift_m, std::hypot(total_x[static_cast<size_t>(f)], total_y[static_cast<size_t>(f)]));
    res.reached = res.zmp_margin_after_m >= margin - 1e-3 && res.zmp_undefined_s == 0;
    if ((res.reached && res.max_shift_m <= max_shift) || amplitude <= opt.min_amplitude) break;
  }
  return res;
}

}  // namespace retarget
