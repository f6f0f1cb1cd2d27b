#include "retarget/balance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>
#include <stdexcept>

#include <Eigen/SVD>

#include "retarget/contact_wrench.h"
#include "retarget/mujoco_compat.h"
#include "retarget/pelvis_turn.h"
#include "retarget/velocity_limit.h"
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

namespace {

bool in_subtree(const mjModel* m, int body, int root) {
  for (; body > 0; body = m->body_parentid[body])
    if (body == root) return true;
  return false;
}

// Whether a spring or damper tendon pulls on the free joint: its length
// changes when the free body's subtree moves as one, i.e. its path has
// points both on that subtree and off it (the world, another tree); a
// tendon wholly inside the robot is an internal force, zero on the base.
bool passive_tendon_on_base(const mjModel* m, int free_joint) {
  const int root = m->jnt_bodyid[free_joint];
  for (int t = 0; t < m->ntendon; ++t) {
    if (m->tendon_stiffness[t] == 0 && m->tendon_damping[t] == 0) continue;
    bool inside = false, outside = false;
    for (int w = m->tendon_adr[t]; w < m->tendon_adr[t] + m->tendon_num[t]; ++w) {
      const int id = m->wrap_objid[w];
      int body = -1;
      if (m->wrap_type[w] == mjWRAP_JOINT && id == free_joint) return true;
      if (m->wrap_type[w] == mjWRAP_SITE) body = m->site_bodyid[id];
      if (m->wrap_type[w] == mjWRAP_SPHERE || m->wrap_type[w] == mjWRAP_CYLINDER) body = m->geom_bodyid[id];
      if (body < 0) continue;
      (in_subtree(m, body, root) ? inside : outside) = true;
    }
    if (inside && outside) return true;
  }
  return false;
}

}  // namespace

bool newton_euler_suffices(const mjModel* m, int free_joint) {
  const int va = m->jnt_dofadr[free_joint];
  for (int k = 0; k < 6; ++k)
    if (m->dof_armature[va + k] != 0 || m->dof_damping[va + k] != 0 || m->dof_frictionloss[va + k] != 0) return false;
  // mj_passive also runs a user callback, whose forces no model field shows.
  return m->jnt_stiffness[free_joint] == 0 && m->opt.density == 0 && m->opt.viscosity == 0 &&
         !has_gravity_compensation(m) && !passive_tendon_on_base(m, free_joint) && mjcb_passive == nullptr;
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

namespace {

// The wrench on the floating base per frame (constraints off: the whole
// ground wrench the motion needs) and the robot's weight.
struct BaseWrenches {
  std::vector<BaseWrench> frames;
  double weight = 0;
};
BaseWrenches base_wrenches(const mjModel* m_in, const JointTrajectory& tr) {
  const int fj = free_joint_of(m_in);
  if (fj < 0) throw tga::InputError("", 0, "the ZMP needs a floating base (free joint)");
  const ModelPtr m = inverse_model(m_in);
  DataPtr d = make_data(m.get());
  BaseWrenches out;
  for (int b = 1; b < m->nbody; ++b) out.weight += m->body_mass[b] * -m->opt.gravity[2];
  const bool newton_euler = newton_euler_suffices(m.get(), fj);
  for (int f = 0; f < tr.frames; ++f) {
    base_inverse_dynamics(m.get(), d.get(), tr, f, newton_euler);
    out.frames.push_back(base_wrench(m.get(), d.get(), fj));
  }
  return out;
}

}  // namespace

namespace {

std::vector<Eigen::Vector2d> zmps_of(const BaseWrenches& w, double floor_z) {
  std::vector<Eigen::Vector2d> out;
  for (const BaseWrench& f : w.frames) out.push_back(zmp_of(f, floor_z, 0.01 * w.weight));
  return out;
}

// The soles on the floor for (21y): points on each (a grid), their hulls,
// and the friction coefficient the plan counts on. sole_friction gives both
// in the stand pose; on_footprints a frame's stance soles where its steps
// put them.
struct SoleFriction {
  std::vector<std::vector<Eigen::Vector2d>> points, hulls;  // one per sole, in the same order
  double mu = 0;
};
SoleFriction sole_friction(const RobotModel& model, double share) {
  const mjModel* m = model.m;
  SoleFriction out;
  double mu = INFINITY;
  const auto soles = foot_soles(model);
  for (size_t s = 0; s < 2; ++s) {
    for (int b : soles[s].bodies)
      for (int g = m->body_geomadr[b]; g >= 0 && g < m->body_geomadr[b] + m->body_geomnum[b]; ++g)
        if (collides_with_floor(m, g)) mu = std::min(mu, static_cast<double>(m->geom_friction[3 * g]));
    const auto& hull = soles[s].hull;
    out.hulls.push_back(hull);
    out.points.emplace_back();
    Eigen::Vector2d lo = hull.front(), hi = lo;
    for (const auto& c : hull) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
    constexpr int kGrid = 12;
    for (int i = 0; i < kGrid; ++i)
      for (int j = 0; j < kGrid; ++j) {
        const Eigen::Vector2d p =
            lo + Eigen::Vector2d((i + 0.5) / kGrid * (hi - lo).x(), (j + 0.5) / kGrid * (hi - lo).y());
        if (hull.size() >= 3 && polygon_margin(hull, p) >= 0) out.points.back().push_back(p);
      }
  }
  out.mu = std::isfinite(mu) ? share * mu : 0;
  return out;
}

// The stance soles of one frame of a foot track, the stand's soles turned
// and moved onto their footprints as frame_polygons places them.
SoleFriction on_footprints(const SoleFriction& stand, const RobotModel& model, const std::array<FootPose, 2>& poses) {
  SoleFriction out;
  out.mu = stand.mu;
  for (size_t side = 0; side < 2; ++side) {
    if (!poses[side].stance) continue;
    const Eigen::Vector2d ankle = model.morphology.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>();
    const Eigen::Rotation2Dd turn(poses[side].footprint.yaw_rad);
    const auto place = [&](std::vector<Eigen::Vector2d> v) {
      for (auto& p : v) p = poses[side].footprint.at + turn * (p - ankle);
      return v;
    };
    out.hulls.push_back(place(stand.hulls[side]));
    out.points.push_back(place(stand.points[side]));
  }
  return out;
}

// The torsional friction radius about the ZMP (21y): the wrench split
// between the soles as the feed-forward splits it (s.8a: a share and a CoP
// per sole), each sole's share pressing uniformly on its points whose
// mirror image through its CoP is on it too (their centre: the CoP), all
// turning about the ZMP. 0 where no split gives the wrench.
double torsion_radius(const SoleFriction& soles, const GroundWrench& wrench) {
  const ContactWrenchSplit split = split_ground_wrench(wrench, soles.hulls);
  if (split.status != WrenchSplitStatus::split) return 0;
  double rho = 0;
  for (size_t s = 0; s < soles.hulls.size(); ++s) {
    const SoleLoad& load = split.soles[s];
    double sum = 0;
    int count = 0;
    for (const auto& p : soles.points[s])
      if (polygon_margin(soles.hulls[s], 2 * load.cop - p) >= 0) sum += (p - wrench.zmp).norm(), ++count;
    if (count) rho += load.share * sum / count;
  }
  return rho;
}

// (21y) per frame: on the stand's soles, or with a foot track on each
// frame's stance soles.
std::vector<double> friction_use_of(const SoleFriction& soles, const BaseWrenches& w, double floor_z,
                                    const RobotModel& model, const FootTrack* track) {
  const auto use_on = [&](const SoleFriction& on, const BaseWrench& f) {
    const GroundWrench g = ground_wrench(f.force, f.torque, f.origin, floor_z);
    const double rho = g.zmp_defined() && g.force.z() > 0.01 * w.weight ? torsion_radius(on, g) : 0;
    const double carried = on.mu * g.force.z();
    return carried > 0 && rho > 0 ? (g.force.head<2>().norm() + std::abs(g.yaw_moment) / rho) / carried : INFINITY;
  };
  std::vector<double> out;
  for (size_t f = 0; f < w.frames.size(); ++f)
    out.push_back(track ? use_on(on_footprints(soles, model, (*track)[f]), w.frames[f]) : use_on(soles, w.frames[f]));
  return out;
}

}  // namespace

std::vector<Eigen::Vector2d> zero_moment_points(const mjModel* m, const JointTrajectory& tr, double floor_z) {
  return zmps_of(base_wrenches(m, tr), floor_z);
}

double turn_acceleration_limit(const RobotModel& model, double friction_share) {
  const mjModel* m = model.m;
  Configuration config(model);
  config.update(model.morphology.stand_qpos.data());
  mjData* d = config.data();
  mj_comPos(m, d);
  const Vec3 com(d->subtree_com[0], d->subtree_com[1], d->subtree_com[2]);  // the world's subtree: the robot
  double inertia = 0, weight = 0;                                           // about the COM's vertical
  for (int b = 1; b < m->nbody; ++b) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rot(d->ximat + 9 * b);
    const Vec3 i(m->body_inertia[3 * b], m->body_inertia[3 * b + 1], m->body_inertia[3 * b + 2]);
    const Vec3 at = Vec3(d->xipos[3 * b], d->xipos[3 * b + 1], d->xipos[3 * b + 2]) - com;
    inertia += (rot * i.asDiagonal() * rot.transpose())(2, 2) + m->body_mass[b] * at.head<2>().squaredNorm();
    weight += m->body_mass[b] * -m->opt.gravity[2];
  }
  const SoleFriction soles = sole_friction(model, friction_share);
  if (!(soles.mu > 0))
    throw tga::InputError(model.morphology.path, 0,
                          "a foot geom that collides with the floor has no sliding friction (the soles' friction "
                          "is taken as their least geom's): planted feet could carry no turn (docs/method.md (21y))");
  GroundWrench still;
  still.force = Vec3(0, 0, weight), still.zmp = com.head<2>();
  const double rho = torsion_radius(soles, still);
  return inertia > 0 && rho > 0 ? soles.mu * weight * rho / inertia : INFINITY;
}

std::vector<double> friction_use(const RobotModel& model, const JointTrajectory& tr, double friction_share,
                                 const FootTrack* steps) {
  Configuration config(model);
  const double floor_z = lowest_geom_z(model.m, config.data(), model.morphology.stand_qpos.data());
  return friction_use_of(sole_friction(model, friction_share), base_wrenches(model.m, tr), floor_z, model, steps);
}

namespace {

// A sole as points (its centre first, then its corners, on the floor in the
// stand pose) of the body that carries its floor-colliding geoms: the floor
// pushes on that body, so its wrench passes every joint above it (the ankle
// roll between an ankle body and a foot body too).
struct SoleFrame {
  int body = -1;
  std::vector<Vec3> points;
};
SoleFrame sole_frame(const mjModel* m, const mjData* d, const FootSole& sole, double floor_z) {
  SoleFrame out;
  for (int b : sole.bodies)
    for (int g = m->body_geomadr[b]; out.body < 0 && g >= 0 && g < m->body_geomadr[b] + m->body_geomnum[b]; ++g)
      if (collides_with_floor(m, g)) out.body = b;
  if (out.body < 0) out.body = sole.bodies.front();
  const int b = out.body;
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(d->xmat + 9 * b);
  const Vec3 origin(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]);
  out.points.push_back(r.transpose() * (Vec3(sole.centre.x(), sole.centre.y(), floor_z) - origin));
  for (const auto& c : sole.hull) out.points.push_back(r.transpose() * (Vec3(c.x(), c.y(), floor_z) - origin));
  return out;
}

// The soles on the floor in this frame (centre within 5 mm of it): their
// corners in world x, y, and which sole each is.
struct PlantedSoles {
  std::vector<std::vector<Eigen::Vector2d>> polygons;
  std::vector<int> bodies;
};
PlantedSoles planted_soles(const mjData* d, const std::array<SoleFrame, 2>& soles, double floor_z) {
  PlantedSoles out;
  for (const SoleFrame& sole : soles) {
    const int b = sole.body;
    if (body_point(d, b, sole.points.front()).z() >= floor_z + 0.005) continue;
    std::vector<Eigen::Vector2d> corners;
    for (size_t i = 1; i < sole.points.size(); ++i) corners.push_back(body_point(d, b, sole.points[i]).head<2>());
    out.polygons.push_back(convex_hull(corners));
    out.bodies.push_back(b);
  }
  return out;
}

// qfrc minus each planted sole's share of the ground wrench, applied at its
// centre of pressure (split_ground_wrench, docs/method.md s.8a). A ZMP
// outside the soles is moved to the nearest point they can reach: the floor
// gives no more. No ZMP (the floor carries nothing): no ground wrench.
void subtract_sole_loads(const mjModel* m, mjData* d, const std::array<SoleFrame, 2>& soles, const GroundWrench& wrench,
                         double floor_z, std::vector<double>& qfrc) {
  const PlantedSoles planted = planted_soles(d, soles, floor_z);
  // No minimum load on the lesser-loaded sole: the floor's soft contacts give
  // a flat sole the load its depth gives (both soles at the reference's
  // depth: each CoP at its centre, the share by where the ZMP lies between
  // them); a feed-forward that asks another share fights them, and its PD
  // error walks the base off the reference (docs/method.md s.8a, measured).
  ContactWrenchOptions o;
  o.outside = OutsideZmp::nearest;
  const ContactWrenchSplit split = split_ground_wrench(wrench, planted.polygons, o);
  if (split.status != WrenchSplitStatus::split) return;
  const int nv = m->nv;
  std::vector<double> jacp(static_cast<size_t>(3 * nv)), jacr(static_cast<size_t>(3 * nv)),
      tmp(static_cast<size_t>(nv));
  for (size_t s = 0; s < split.soles.size(); ++s) {
    const SoleLoad& load = split.soles[s];
    if (load.share == 0) continue;
    const Vec3 at(load.cop.x(), load.cop.y(), floor_z), moment(0, 0, load.yaw_moment);
    mj_jac(m, d, jacp.data(), jacr.data(), at.data(), planted.bodies[s]);
    mju_mulMatTVec(tmp.data(), jacp.data(), load.force.data(), 3, nv);
    for (int i = 0; i < nv; ++i) qfrc[static_cast<size_t>(i)] -= tmp[static_cast<size_t>(i)];
    mju_mulMatTVec(tmp.data(), jacr.data(), moment.data(), 3, nv);
    for (int i = 0; i < nv; ++i) qfrc[static_cast<size_t>(i)] -= tmp[static_cast<size_t>(i)];
  }
}

}  // namespace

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
  mj_kinematics(m.get(), d.get());
  const std::array<SoleFrame, 2> frames{sole_frame(m.get(), d.get(), soles[0], floor_z),
                                        sole_frame(m.get(), d.get(), soles[1], floor_z)};
  std::vector<double> qfrc(static_cast<size_t>(nv));
  for (int f = 0; f < tr.frames; ++f) {
    set_frame(m.get(), d.get(), tr, f);
    mj_inverse(m.get(), d.get());
    const BaseWrench w = base_wrench(m.get(), d.get(), robot.free_joint);
    mju_copy(qfrc.data(), d->qfrc_inverse, nv);
    subtract_sole_loads(m.get(), d.get(), frames, ground_wrench(w.force, w.torque, w.origin, floor_z), floor_z, qfrc);
    for (int a = 0; a < nu; ++a)
      if (m->actuator_trntype[a] == mjTRN_JOINT)
        tau[static_cast<size_t>(f * nu + a)] =
            qfrc[static_cast<size_t>(m->jnt_dofadr[m->actuator_trnid[2 * a]])] / m->actuator_gear[6 * a];
  }
  return tau;
}

ArmsAndHead arms_and_head_apart(const Morphology& robot, bool stepping) {
  return {stepping ? arm_and_head_qpos(robot) : std::vector<int>{}, {}};
}

void scale_amplitude(const mjModel* m, JointTrajectory& tr, const std::vector<double>& gain, const FootTrack* steps,
                     const ArmsAndHead* arms_and_head) {
  const int nq = m->nq, n = tr.frames;
  if (n == 0) return;
  const RootPath pelvis = steps ? root_path(m, tr) : RootPath{};
  Eigen::MatrixXd rows =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(tr.qpos.data(), n, nq);
  static const std::vector<int> kNone;
  const std::vector<int>& apart = arms_and_head ? arms_and_head->qpos : kNone;
  const bool arms_own = !apart.empty() && !arms_and_head->gain.empty();
  // Only the arms' own gain below 1 (the torque limit's, its body within
  // the limit): the body left exactly as it is.
  const bool body = !arms_own || *std::min_element(gain.begin(), gain.end()) < 1;
  if (body) scale_about_mean(m, rows, Eigen::Map<const Eigen::VectorXd>(gain.data(), n), apart);
  if (arms_own) {
    std::vector<int> body_qpos;
    for (int c = 0; c < nq; ++c)
      if (!std::binary_search(apart.begin(), apart.end(), c)) body_qpos.push_back(c);
    scale_about_mean(m, rows, Eigen::Map<const Eigen::VectorXd>(arms_and_head->gain.data(), n), body_qpos);
  }
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(tr.qpos.data(), n, nq) = rows;
  if (steps && body) pelvis_about_feet(m, pelvis, gain, *steps, tr);
  fill_derivatives(m, tr);
}

namespace {

int free_joint_qpos(const mjModel* m) {
  const int j = free_joint_of(m);
  return j < 0 ? -1 : m->jnt_qposadr[j];
}

}  // namespace

RootPath root_path(const mjModel* m, const JointTrajectory& tr) {
  RootPath out;
  const int qa = free_joint_qpos(m);
  if (qa < 0) return out;
  for (int f = 0; f < tr.frames; ++f)
    out.xy.emplace_back(tr.qpos[static_cast<size_t>(f * m->nq + qa)], tr.qpos[static_cast<size_t>(f * m->nq + qa + 1)]);
  out.yaw_rad = pelvis_yaw(m, tr).yaw;
  return out;
}

double mean_com_height(const mjModel* m, mjData* d, const JointTrajectory& tr, double floor_z) {
  const int free_joint = free_joint_of(m), root = free_joint >= 0 ? m->jnt_bodyid[free_joint] : 0;
  double z = 0;
  for (int f = 0; f < tr.frames; ++f) {
    mju_copy(d->qpos, &tr.qpos[static_cast<size_t>(f * m->nq)], m->nq);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    z += (d->subtree_com[3 * root + 2] - floor_z) / tr.frames;
  }
  return z;
}

std::vector<Eigen::Vector2d> support_path(const mjModel* m, const FootTrack& steps, const JointTrajectory& tr) {
  const size_t n = std::min(steps.size(), static_cast<size_t>(tr.frames));
  std::vector<Eigen::Vector2d> out(n);
  if (n == 0) return out;
  for (size_t f = 0; f < n; ++f) {
    // Both down (or, never in a schedule, both up): between them. The ankle
    // stands for the sole: their offset is what the mean offset takes up.
    const auto& [left, right] = steps[f];
    out[f] = left.stance == right.stance ? Eigen::Vector2d(0.5 * (left.footprint.at + right.footprint.at))
                                         : (left.stance ? left.footprint : right.footprint).at;
  }
  const Eigen::Vector2d first = out.front(), last = out.back();
  const auto line = [&](size_t f) {
    return Eigen::Vector2d(first +
                           (last - first) * (n > 1 ? static_cast<double>(f) / static_cast<double>(n - 1) : 0.0));
  };
  // The cart-table's z as the filter's (21), the floor under the first
  // frame (the stand's is not known here; the dance starts on the floor).
  const DataPtr d = make_data(m);
  const double z_com = std::max(1e-3, mean_com_height(m, d.get(), tr, lowest_geom_z(m, d.get(), tr.qpos.data())));
  // (21) about the line between the ends (c = s there; a straight travel is its own path).
  const double k = z_com / 9.81 * tr.rate_hz * tr.rate_hz;
  std::vector<double> x(n), y(n);
  for (size_t f = 0; f < n; ++f) x[f] = out[f].x() - line(f).x(), y[f] = out[f].y() - line(f).y();
  x = solve_cart_table(x, k), y = solve_cart_table(y, k);
  for (size_t f = 0; f < n; ++f) out[f] = line(f) + Eigen::Vector2d(x[f], y[f]);
  return out;
}

void pelvis_about_feet(const mjModel* m, const RootPath& pelvis, const std::vector<double>& gain,
                       const FootTrack& steps, JointTrajectory& tr) {
  const int qa = free_joint_qpos(m);
  const size_t n = std::min({pelvis.xy.size(), gain.size(), steps.size(), static_cast<size_t>(tr.frames)});
  if (qa < 0 || n == 0) return;
  const std::vector<Eigen::Vector2d> support = support_path(m, steps, tr);
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  for (size_t f = 0; f < n; ++f) offset += (pelvis.xy[f] - support[f]) / static_cast<double>(n);
  for (size_t f = 0; f < n; ++f) {
    const Eigen::Vector2d centre = support[f] + offset, p = centre + gain[f] * (pelvis.xy[f] - centre);
    for (int c = 0; c < 2; ++c) tr.qpos[f * static_cast<size_t>(m->nq) + static_cast<size_t>(qa + c)] = p(c);
  }
  // The yaw about the feet's mean yaw (unwrapped along the frames), the
  // swinging foot's too: both hips must reach their feet (Turns).
  Eigen::VectorXd feet_yaw(static_cast<Eigen::Index>(n));
  for (size_t f = 0; f < n; ++f) {
    const double left = steps[f][0].footprint.yaw_rad,
                 mid = 0.5 * (left + yaw_near(steps[f][1].footprint.yaw_rad, left));
    feet_yaw(static_cast<Eigen::Index>(f)) = f == 0 ? mid : yaw_near(mid, feet_yaw(static_cast<Eigen::Index>(f - 1)));
  }
  const Eigen::Index k = static_cast<Eigen::Index>(n);
  const double twist_mean = (pelvis.yaw_rad.head(k) - feet_yaw).mean();
  const PelvisYaw now = pelvis_yaw(m, tr);
  Eigen::VectorXd yaw = now.yaw;
  for (Eigen::Index f = 0; f < k; ++f) {
    const double centre = feet_yaw(f) + twist_mean;
    yaw(f) = yaw_near(centre + gain[static_cast<size_t>(f)] * (pelvis.yaw_rad(f) - centre), now.yaw(f));
  }
  set_pelvis_yaw(m, now, yaw, tr);
}

namespace {

using Vec2 = Eigen::Vector2d;

// Stepping: each frame's support polygon (the hull of the soles in stance
// at their footprints), its ZMP margin target, each sole's centre at its
// pose, and the one sole in stance (0 left, 1 right; -1 in double support).
struct FramePolygons {
  std::vector<std::vector<Vec2>> hull;
  std::vector<double> margin;
  std::vector<std::array<Vec2, 2>> centre;
  std::vector<int> single;
};
FramePolygons frame_polygons(const RobotModel& model, const FootTrack& track, double share) {
  const auto soles = foot_soles(model);
  FramePolygons out;
  for (const auto& poses : track) {
    std::vector<Vec2> pts;
    std::array<Vec2, 2> centre;
    for (size_t side = 0; side < 2; ++side) {
      const Vec2 ankle = model.morphology.stand_landmarks[side ? tga::kRightAnkle : tga::kLeftAnkle].head<2>();
      const Eigen::Rotation2Dd turn(poses[side].footprint.yaw_rad);
      const auto place = [&](const Vec2& p) { return Vec2(poses[side].footprint.at + turn * (p - ankle)); };
      centre[side] = place(soles[side].centre);
      if (poses[side].stance)
        for (const auto& p : soles[side].hull) pts.push_back(place(p));
    }
    out.hull.push_back(convex_hull(pts));
    out.margin.push_back(share * polygon_inner_radius(out.hull.back()));
    out.centre.push_back(centre);
    out.single.push_back(poses[0].stance == poses[1].stance ? -1 : poses[0].stance ? 0 : 1);
  }
  return out;
}

// Double support beside single support (docs/method.md (21c)): the
// single-support frames before and after a frame (-1: none) and the weights
// by which its ZMP target moves onto theirs, 1 next to them and 0 transfer_s
// away (smooth step), their sum at most 1. Zero in single support.
struct Transfer {
  int prev = -1, next = -1;
  double w_prev = 0, w_next = 0;
};
std::vector<Transfer> transfers(const std::vector<int>& single, double dt, double transfer_s) {
  const int n = static_cast<int>(single.size());
  std::vector<Transfer> out(static_cast<size_t>(n));
  for (int f = 0, last = -1; f < n; ++f)
    last = single[static_cast<size_t>(f)] >= 0 ? f : last, out[static_cast<size_t>(f)].prev = last;
  for (int f = n - 1, next = -1; f >= 0; --f)
    next = single[static_cast<size_t>(f)] >= 0 ? f : next, out[static_cast<size_t>(f)].next = next;
  for (int f = 0; f < n; ++f) {
    Transfer& t = out[static_cast<size_t>(f)];
    if (single[static_cast<size_t>(f)] >= 0) continue;
    if (t.prev >= 0) t.w_prev = smooth_step(1 - (f - t.prev) * dt / transfer_s);
    if (t.next >= 0) t.w_next = smooth_step(1 - (t.next - f) * dt / transfer_s);
    const double sum = t.w_prev + t.w_next;
    if (sum > 1) t.w_prev /= sum, t.w_next /= sum;
  }
  return out;
}

// A frame's point moved onto the single-support frames' points as its transfer asks.
Vec2 blend(const Transfer& t, const Vec2& own, const std::vector<Vec2>& at) {
  Vec2 q = own;
  if (t.w_prev > 0) q += t.w_prev * (at[static_cast<size_t>(t.prev)] - own);
  if (t.w_next > 0) q += t.w_next * (at[static_cast<size_t>(t.next)] - own);
  return q;
}

// Stepping's ZMP reference (21c): in single support the point of the stance
// sole shrunk by its margin nearest the motion's ZMP (the sole's centre
// where there is no ZMP); in double support the nearest point of both
// soles' shrunk hull, moved onto the single-support references beside it.
// NaN where neither is defined (no ZMP in double support, no sole down).
std::vector<Vec2> step_reference(const FramePolygons& fp, const std::vector<Transfer>& tr,
                                 const std::vector<Vec2>& zmp) {
  const size_t n = zmp.size();
  std::vector<Vec2> own(n), out(n);
  for (size_t f = 0; f < n; ++f) {
    const int s = fp.single[f];
    if (zmp[f].allFinite() && fp.hull[f].size() >= 3)
      own[f] = clamp_into(fp.hull[f], fp.margin[f], zmp[f]);
    else
      own[f] = s >= 0 ? fp.centre[f][static_cast<size_t>(s)] : Vec2(NAN, NAN);
  }
  for (size_t f = 0; f < n; ++f) out[f] = blend(tr[f], own[f], own);
  return out;
}

// The steps' nominal ZMP reference per frame: the stance sole's centre,
// the feet's midpoint in double support, blended there as (21c). Where the
// ZMP of a body standing still over the steps would be.
std::vector<Vec2> step_nominal(const FramePolygons& fp, const std::vector<Transfer>& tr) {
  const size_t n = fp.single.size();
  std::vector<Vec2> nominal(n), out(n);
  for (size_t f = 0; f < n; ++f)
    nominal[f] = fp.single[f] >= 0 ? fp.centre[f][static_cast<size_t>(fp.single[f])]
                                   : Vec2(0.5 * (fp.centre[f][0] + fp.centre[f][1]));
  for (size_t f = 0; f < n; ++f) out[f] = blend(tr[f], nominal[f], nominal);
  return out;
}

// The pelvis shift the steps themselves ask (21d): the nominal reference
// from the feet's midpoint, per frame.
std::vector<double> step_shifts(const FramePolygons& fp, const std::vector<Vec2>& nominal) {
  std::vector<double> out(nominal.size());
  for (size_t f = 0; f < out.size(); ++f) out[f] = (nominal[f] - 0.5 * (fp.centre[f][0] + fp.centre[f][1])).norm();
  return out;
}

// Stepping (21e): where the floor would carry under min_share of the weight
// (the dancer's hop: no ZMP, or hardly one), the pelvis height is smoothed
// (its mean over window_s, blended in and out over window_s) and the legs
// re-solved, up to `passes` times: the height's downward acceleration
// lowered until the floor carries that share. The time under it before and after.
struct Hops {
  double before_s = 0, left_s = 0;
};
Hops soften_hops(const RobotModel& model, JointTrajectory& tr, const FootTrack& steps, double min_share,
                 double window_s, int passes) {
  const mjModel* m = model.m;
  const int nq = m->nq, qz = m->jnt_qposadr[model.morphology.free_joint] + 2, n = tr.frames;
  const int half = std::max(1, static_cast<int>(std::lround(0.5 * window_s * tr.rate_hz)));
  Hops out;
  for (int pass = 0;; ++pass) {
    const BaseWrenches w = base_wrenches(m, tr);
    std::vector<double> weight(static_cast<size_t>(n), 0.0);
    double under_s = 0;
    for (int f = 0; f < n; ++f) {
      if (w.frames[static_cast<size_t>(f)].force.z() >= min_share * w.weight) continue;
      under_s += 1 / tr.rate_hz;
      for (int g = std::max(0, f - 2 * half); g < std::min(n, f + 2 * half + 1); ++g)
        weight[static_cast<size_t>(g)] = std::max(weight[static_cast<size_t>(g)],
                                                  smooth_step(1 - std::max(0, std::abs(g - f) - half) / double(half)));
    }
    if (pass == 0) out.before_s = under_s;
    out.left_s = under_s;
    if (under_s == 0 || pass == passes) return out;
    std::vector<double> z(static_cast<size_t>(n));
    for (int f = 0; f < n; ++f) z[static_cast<size_t>(f)] = tr.qpos[static_cast<size_t>(f * nq + qz)];
    for (int f = 0; f < n; ++f) {
      if (weight[static_cast<size_t>(f)] == 0) continue;
      const int a = std::max(0, f - half), b = std::min(n - 1, f + half);
      double mean = 0;
      for (int g = a; g <= b; ++g) mean += z[static_cast<size_t>(g)] / (b - a + 1);
      tr.qpos[static_cast<size_t>(f * nq + qz)] += weight[static_cast<size_t>(f)] * (mean - z[static_cast<size_t>(f)]);
    }
    plant_feet(model, tr, &steps);
  }
}

// Stepping (21f): the COM's sensitivity to the pelvis shift with the feet
// held where the track puts them, per frame: G(t), column c the COM's
// horizontal move per metre of pelvis shift along axis c, by finite
// differences over delta_m with the legs re-solved as the filter re-solves
// them (plant_feet). The legs' mass does not follow the pelvis all the way:
// ginga_mini's G is 0.80 I (the cart-table model takes I).
using ComSensitivity = std::vector<Eigen::Matrix2d>;
ComSensitivity com_sensitivity(const RobotModel& model, const JointTrajectory& tr, const FootTrack& steps,
                               double delta_m) {
  const mjModel* m = model.m;
  const int nq = m->nq, qa = m->jnt_qposadr[model.morphology.free_joint];
  Configuration config(model);
  const auto com_xy = [&](const JointTrajectory& t, int f) {
    config.update(&t.qpos[static_cast<size_t>(f * nq)]);
    mj_comPos(m, config.data());
    const double* c = config.data()->subtree_com + 3 * model.morphology.root_body;
    return Vec2(c[0], c[1]);
  };
  std::vector<Vec2> com(static_cast<size_t>(tr.frames));  // unshifted: the same for both axes
  for (int f = 0; f < tr.frames; ++f) com[static_cast<size_t>(f)] = com_xy(tr, f);
  ComSensitivity out(static_cast<size_t>(tr.frames));
  for (int axis = 0; axis < 2; ++axis) {
    JointTrajectory moved = tr;
    for (int f = 0; f < tr.frames; ++f) moved.qpos[static_cast<size_t>(f * nq + qa + axis)] += delta_m;
    plant_feet(model, moved, &steps);
    for (int f = 0; f < tr.frames; ++f)
      out[static_cast<size_t>(f)].col(axis) = (com_xy(moved, f) - com[static_cast<size_t>(f)]) / delta_m;
  }
  return out;
}

// G(t) averaged over +-half frames, twice (a triangle): the legs' solves
// differ from frame to frame by their tolerance and knots, and the shift's
// second difference would carry that jitter into the ZMP (C_2 on
// ginga_mini: metres off) while the true G changes with the pose, slowly.
void smooth_sensitivity(ComSensitivity& g, int half) {
  const int n = static_cast<int>(g.size());
  for (int round = 0; round < 2; ++round) {
    std::vector<Eigen::Matrix2d> sum(static_cast<size_t>(n + 1), Eigen::Matrix2d::Zero());
    for (int f = 0; f < n; ++f)
      sum[static_cast<size_t>(f + 1)] = sum[static_cast<size_t>(f)] + g[static_cast<size_t>(f)];
    for (int f = 0; f < n; ++f) {
      const int a = std::max(0, f - half), b = std::min(n, f + half + 1);
      g[static_cast<size_t>(f)] = (sum[static_cast<size_t>(b)] - sum[static_cast<size_t>(a)]) / (b - a);
    }
  }
}

// The pelvis shift s = G^-1 dc that moves the COM by the cart-table's
// correction dc (21f), in place; G's singular values taken at least
// min_gain (a leg near its reach: the COM hardly follows, and the shift
// would run away).
void pelvis_shift_of(const ComSensitivity& gain, double min_gain, std::vector<double>& dx, std::vector<double>& dy) {
  for (size_t f = 0; f < dx.size(); ++f) {
    const Eigen::JacobiSVD<Eigen::Matrix2d> svd(gain[f], Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Vector2d sigma = svd.singularValues().cwiseMax(min_gain);
    const Vec2 s = svd.matrixV() * sigma.cwiseInverse().asDiagonal() * svd.matrixU().transpose() * Vec2(dx[f], dy[f]);
    dx[f] = s.x(), dy[f] = s.y();
  }
}

// What a rung measured per frame, against what the feet allow (21z).
struct Misses {
  const std::vector<Eigen::Vector2d>& zmp;
  const std::vector<Eigen::Vector2d>& beyond;  // the ZMP's excess over its margin target (zero inside)
  // Where the ZMP would be with the body still: the support polygon's
  // centre; stepping, the steps' nominal reference (step_nominal).
  const std::vector<Eigen::Vector2d>& still;
  const std::vector<double>& shift;          // the pelvis shift
  const std::vector<double>& allowed_shift;  // (21d)
  const std::vector<double>& use;            // of the soles' friction (21y; empty: not measured)
};

// The gain per frame for the next rung (21z): where a frame misses, the
// share that would meet it if the miss scales with the motion (the ZMP's
// offset from where it would be still, the shift, the friction used),
// between max_step_down and amplitude_step of the gain it had, eased by
// smooth_gain (never above the ask where it asked), at least min_gain.
// Whether any frame was lowered.
bool lower_gain(const Misses& miss, const BalanceFilterOptions& opt, int ease, std::vector<double>& gain) {
  const size_t n = gain.size();
  Eigen::VectorXd ask = Eigen::Map<const Eigen::VectorXd>(gain.data(), static_cast<Eigen::Index>(n));
  bool asked = false;
  for (size_t f = 0; f < n; ++f) {
    double share = 1;
    if (!miss.zmp[f].allFinite()) {
      share = 0;  // no ZMP: as far down as a rung goes
    } else if (miss.beyond[f].norm() > kZmpMarginTolerance_m) {
      const double offset = (miss.zmp[f] - miss.still[f]).norm();
      share = offset > 0 ? (offset - miss.beyond[f].norm()) / offset : 0;
    }
    if (miss.shift[f] > miss.allowed_shift[f]) share = std::min(share, miss.allowed_shift[f] / miss.shift[f]);
    if (opt.friction_ladder && !miss.use.empty() && miss.use[f] > 1) share = std::min(share, 1 / miss.use[f]);
    if (share >= 1 || gain[f] <= opt.min_gain) continue;
    ask(static_cast<Eigen::Index>(f)) = gain[f] * std::clamp(share, opt.max_step_down, opt.amplitude_step);
    asked = true;
  }
  if (!asked) return false;
  const Eigen::VectorXd eased = smooth_gain(ask, ease);
  bool lowered = false;
  for (size_t f = 0; f < n; ++f) {
    // (Rounding in the box filters' sums leaves far frames untouched, bit for bit.)
    if (eased(static_cast<Eigen::Index>(f)) > gain[f] - 1e-9) continue;
    const double g = std::max(opt.min_gain, eased(static_cast<Eigen::Index>(f)));
    lowered = lowered || g < gain[f];
    gain[f] = std::min(gain[f], g);
  }
  return lowered;
}

// What a rung's balance is judged by (21z, stepping): the filter's result
// and the largest pelvis shift over its bound (21d; 0 within).
struct RungBalance {
  BalanceFilterResult res;
  double shift_over_m = 0;
};
// Whether a rung's balance is better than the last kept one's, in this
// order: the target met where it was not; less time without a ZMP (by two
// frames or more: the times are sums of dt); the least margin, counted up
// to its target, raised by more than the tolerance; with that within the
// tolerance either way, the shift's excess lowered by more than a
// millimetre too (the legs' solve moves both by tenths of one).
bool buys_balance(const RungBalance& rung, const RungBalance& last, double dt) {
  const BalanceFilterResult &a = rung.res, &b = last.res;
  if (a.reached != b.reached) return a.reached;
  if (std::abs(a.zmp_undefined_s - b.zmp_undefined_s) > 1.5 * dt) return a.zmp_undefined_s < b.zmp_undefined_s;
  const double margin_a = std::min(a.zmp_margin_after_m, a.zmp_margin_target_m),
               margin_b = std::min(b.zmp_margin_after_m, b.zmp_margin_target_m);
  if (std::abs(margin_a - margin_b) > kZmpMarginTolerance_m) return margin_a > margin_b;
  return rung.shift_over_m < last.shift_over_m - kZmpMarginTolerance_m;
}

// The ladders' options (BalanceFilterOptions): a rung must step down, by
// no less than the predicted share allows (21z), and keep something.
void check_ladder_options(const BalanceFilterOptions& opt) {
  if (!(opt.max_step_down > 0 && opt.max_step_down <= opt.amplitude_step && opt.amplitude_step < 1))
    throw std::invalid_argument("balance filter: expected 0 < max_step_down <= amplitude_step < 1");
  if (!(opt.min_gain > 0 && opt.min_gain <= 1))
    throw std::invalid_argument("balance filter: expected min_gain in (0, 1]");
  if (!(opt.friction_share > 0)) throw std::invalid_argument("balance filter: expected friction_share over 0");
}

// Planted: the soles' friction still overused (21y), said in the trajectory's notes.
void note_friction(const std::vector<double>& use, double share, JointTrajectory& tr) {
  double peak = 0;  // over the frames where it is bounded
  for (const double u : use)
    if (std::isfinite(u)) peak = std::max(peak, u);
  const auto over = std::count_if(use.begin(), use.end(), [](double u) { return u > 1; });
  const auto unbounded = std::count_if(use.begin(), use.end(), [](double u) { return !std::isfinite(u); });
  char note[300];
  std::snprintf(note, sizeof note,
                "soles' friction: the ground wrench uses up to %.0f %% of %.0f %% of the soles' friction where it is "
                "bounded, over it for %.2f s (%.2f s of which unbounded: the ZMP outside the soles or undefined; the "
                "feet may slip there)",
                100 * peak, 100 * share, static_cast<double>(over) / tr.rate_hz,
                static_cast<double>(unbounded) / tr.rate_hz);
  tr.scaled.emplace_back(note);
}

}  // namespace

BalanceFilterResult balance_filter(const RobotModel& model, JointTrajectory& tr, const BalanceFilterOptions& opt,
                                   const FootTrack* steps) {
  const mjModel* m = model.m;
  const Morphology& robot = model.morphology;
  check_ladder_options(opt);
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
  const double z_com = mean_com_height(m, config.data(), tr, floor_z);
  const double k = z_com / 9.81 / (dt * dt);
  std::vector<Transfer> transfer;
  // Where the ZMP would be with the body still; the pelvis shift allowed (21d).
  std::vector<Eigen::Vector2d> still(static_cast<size_t>(tr.frames), polygon_centre(hull));
  std::vector<double> allowed_shift(static_cast<size_t>(tr.frames), max_shift);
  if (steps) {
    transfer = transfers(frames.single, dt, opt.transfer_time_constants * std::sqrt(z_com / 9.81));
    still = step_nominal(frames, transfer);
    const auto asked = step_shifts(frames, still);
    for (size_t f = 0; f < asked.size(); ++f) allowed_shift[f] += asked[f];
  }
  // The soles' friction (21y): planted, its use per frame as last measured (stepping's: below, measured only).
  const SoleFriction soles = sole_friction(model, opt.friction_share);
  std::vector<double> use;
  // beyond: the ZMP's excess over each frame's margin target, the error
  // planted's passes correct; error: stepping's, (21c) and (21g).
  std::vector<Eigen::Vector2d> zmp, beyond, error;
  // An undefined ZMP counts as outside (no shift of the pelvis brings it in).
  auto measure = [&](const JointTrajectory& t, double& min_margin, double& outside) {
    const BaseWrenches wrenches = base_wrenches(m, t);
    zmp = zmps_of(wrenches, floor_z);
    if (!steps) use = friction_use_of(soles, wrenches, floor_z, model, nullptr);
    min_margin = INFINITY, outside = 0, res.zmp_undefined_s = 0, res.worst_at_s = res.worst_load_share = NAN;
    const auto worst = [&](size_t f, double margin_m) {
      if (margin_m >= min_margin) return;
      min_margin = margin_m, res.worst_at_s = static_cast<double>(f) * dt;
      res.worst_load_share = wrenches.frames[f].force.z() / wrenches.weight;
    };
    beyond.assign(zmp.size(), Eigen::Vector2d::Zero());
    for (size_t f = 0; f < zmp.size(); ++f) {
      if (!zmp[f].allFinite()) {
        outside += dt, res.zmp_undefined_s += dt;
        continue;
      }
      const auto& h = steps ? frames.hull[f] : hull;
      // No sole in stance (a gap in the schedule): nothing holds the ZMP, no amplitude brings it in.
      if (steps && h.size() < 3) {
        outside += dt, worst(f, -INFINITY);
        continue;
      }
      const double mg = polygon_margin(h, zmp[f]);
      // Stepping: each frame against its own target, reported on the stand's scale.
      worst(f, steps ? mg - frames.margin[f] + margin : mg);
      if (mg < 0) outside += dt;
      beyond[f] = clamp_into(h, steps ? frames.margin[f] : margin, zmp[f]) - zmp[f];
    }
    if (!steps) return;
    const auto ref = step_reference(frames, transfer, zmp);  // (21c): not only the excess
    // (21g): the moment to correct is f_z e; the COM's weight m g makes it.
    error.resize(zmp.size());
    for (size_t f = 0; f < zmp.size(); ++f)
      error[f] =
          ref[f].allFinite() && zmp[f].allFinite()
              ? Eigen::Vector2d((ref[f] - zmp[f]) * std::min(1.0, wrenches.frames[f].force.z() / wrenches.weight))
              : Eigen::Vector2d::Zero();
  };
  measure(tr, res.zmp_margin_before_m, res.outside_before_s);
  if (!steps) res.friction_use_before = *std::max_element(use.begin(), use.end());
  const JointTrajectory original = tr;
  const ArmsAndHead arms_and_head = arms_and_head_apart(robot, steps != nullptr);  // at the amplitude asked
  // The share of the amplitude kept per frame (21z), eased over the
  // cart-table's time constant (a ZMP, a shift, answers the motion within it).
  std::vector<double> gain(static_cast<size_t>(tr.frames), 1.0);
  const int ease = std::max(1, static_cast<int>(std::lround(std::sqrt(z_com / 9.81) * tr.rate_hz)));
  // Stepping: a rung is kept only for the balance it buys (21z): with the
  // steps, the swings and the arms as asked, the ZMP's miss does not shrink
  // with the body's amplitude as it does planted.
  struct Rung {
    JointTrajectory tr;
    RungBalance balance;
    std::vector<double> gain;
    Hops hops;
  };
  std::optional<Rung> kept_rung;
  for (int rungs = 0;;) {  // rungs: the gain lowered this many times
    tr = original;
    if (*std::min_element(gain.begin(), gain.end()) < 1) {
      // Stepping: the sway about the steps scaled, their travel kept.
      scale_amplitude(m, tr, gain, steps, &arms_and_head);
      plant_feet(model, tr, steps);
    }
    Hops hops;
    if (steps) hops = soften_hops(model, tr, *steps, opt.min_load_share, opt.hop_window_s, opt.hop_passes);
    res.hops_left_s = hops.left_s;
    res.amplitude = *std::min_element(gain.begin(), gain.end());
    res.mean_amplitude = std::accumulate(gain.begin(), gain.end(), 0.0) / tr.frames;
    res.passes = 0;
    measure(tr, res.zmp_margin_after_m, res.outside_after_s);
    ComSensitivity com_gain;  // stepping (21f), when a pass will use it
    if (steps && opt.passes > 0 && res.zmp_margin_after_m < margin - 1e-4) {
      com_gain = com_sensitivity(model, tr, *steps, opt.sensitivity_delta_m);
      smooth_sensitivity(com_gain, static_cast<int>(std::lround(std::sqrt(z_com / 9.81) * tr.rate_hz / 2)));
    }
    std::vector<double> total_x(static_cast<size_t>(tr.frames), 0.0), total_y = total_x;
    // A pass's state: stepping, the best pass's (the one danced); planted,
    // the last's (a pass made worse is undone).
    struct PassState {
      JointTrajectory tr;
      BalanceFilterResult res;
      std::vector<double> x, y;
      std::vector<Eigen::Vector2d> zmp, beyond;  // what the ladder reads of the pass
      std::vector<double> use;
    };
    std::optional<PassState> best;
    if (steps) best = PassState{tr, res, total_x, total_y, zmp, beyond, {}};
    for (int pass = 0; pass < opt.passes && res.zmp_margin_after_m < margin - 1e-4; ++pass) {
      const std::vector<Eigen::Vector2d>& e = steps ? error : beyond;
      std::vector<double> ex(e.size()), ey(e.size());
      for (size_t f = 0; f < e.size(); ++f) ex[f] = e[f].x(), ey[f] = e[f].y();
      auto dx = solve_cart_table(ex, k), dy = solve_cart_table(ey, k);
      if (steps) pelvis_shift_of(com_gain, opt.min_com_gain, dx, dy);  // (21f): the COM's correction, not the pelvis's
      std::optional<PassState> last;
      if (!steps) last = PassState{tr, res, {}, {}, zmp, beyond, use};
      for (int f = 0; f < tr.frames; ++f) {
        tr.qpos[static_cast<size_t>(f * nq + qa)] += dx[static_cast<size_t>(f)];
        tr.qpos[static_cast<size_t>(f * nq + qa + 1)] += dy[static_cast<size_t>(f)];
        total_x[static_cast<size_t>(f)] += dx[static_cast<size_t>(f)],
            total_y[static_cast<size_t>(f)] += dy[static_cast<size_t>(f)];
      }
      plant_feet(model, tr, steps);  // also refreshes qvel and qacc
      measure(tr, res.zmp_margin_after_m, res.outside_after_s);
      if (steps && res.zmp_margin_after_m > best->res.zmp_margin_after_m)
        best = PassState{tr, res, total_x, total_y, zmp, beyond, {}};
      if (steps) {  // the reference moves with the ZMP: a worse pass is gone on from, the best kept
        res.passes = pass + 1;
        continue;
      }
      // The legs' re-solve made it worse (an IK branch change): keep the last.
      if (res.zmp_margin_after_m < last->res.zmp_margin_after_m) {
        tr = std::move(last->tr), res = last->res;
        beyond = std::move(last->beyond), zmp = std::move(last->zmp), use = std::move(last->use);
        for (int f = 0; f < tr.frames; ++f)
          total_x[static_cast<size_t>(f)] -= dx[static_cast<size_t>(f)],
              total_y[static_cast<size_t>(f)] -= dy[static_cast<size_t>(f)];
        break;
      }
      res.passes = pass + 1;
    }
    if (steps && best->res.zmp_margin_after_m > res.zmp_margin_after_m) {
      const int passes = res.passes;
      tr = std::move(best->tr), res = best->res, total_x = std::move(best->x), total_y = std::move(best->y);
      zmp = std::move(best->zmp), beyond = std::move(best->beyond);
      res.passes = passes;
    }
    // The pelvis shift, against what the feet allow (21d): beyond it the dance is too big for the feet.
    std::vector<double> shift(static_cast<size_t>(tr.frames));
    double shift_over = 0;
    for (size_t f = 0; f < shift.size(); ++f) {
      shift[f] = std::hypot(total_x[f], total_y[f]);
      shift_over = std::max(shift_over, shift[f] - allowed_shift[f]);
    }
    res.max_shift_m = *std::max_element(shift.begin(), shift.end());
    res.reached = res.zmp_margin_after_m >= margin - kZmpMarginTolerance_m && res.zmp_undefined_s == 0;
    if (!steps) res.friction_use_after = *std::max_element(use.begin(), use.end());
    bool lowered = false;
    if (kept_rung && !buys_balance({res, shift_over}, kept_rung->balance, dt)) {  // the last kept rung danced
      tr = std::move(kept_rung->tr), res = kept_rung->balance.res, gain = std::move(kept_rung->gain);
      hops = kept_rung->hops;
    } else {
      if (steps && opt.amplitude_ladder) kept_rung = Rung{tr, {res, shift_over}, gain, hops};
      const std::vector<double> danced = gain;
      lowered =
          opt.amplitude_ladder && lower_gain(Misses{zmp, beyond, still, shift, allowed_shift, use}, opt, ease, gain);
      if (lowered && ++rungs == kMaxRungs) {  // the cap: this rung's dance is the one kept
        gain = danced, lowered = false;
        char note[200];
        std::snprintf(note, sizeof note,
                      "amplitude ladder: stopped at its cap of %d rungs, frames still missing (least gain %.2f)",
                      kMaxRungs, res.amplitude);
        tr.scaled.emplace_back(note);
      }
    }
    if (!lowered) {
      if (!steps && res.friction_use_after > 1) note_friction(use, opt.friction_share, tr);
      if (hops.before_s > 0) {
        char note[200];
        std::snprintf(note, sizeof note,
                      "hops: the floor would carry under %.0f %% of the weight for %.3f s; the pelvis height smoothed "
                      "there, %.3f s left",
                      100 * opt.min_load_share, hops.before_s, hops.left_s);
        tr.scaled.emplace_back(note);
      }
      break;
    }
  }
  // Stepping: measured on each frame's stance soles, not acted on (the
  // passes move the pelvis for the ZMP only).
  if (steps) {
    const auto most = [&](const JointTrajectory& t) {
      const auto u = friction_use_of(soles, base_wrenches(m, t), floor_z, model, steps);
      return *std::max_element(u.begin(), u.end());
    };
    res.friction_use_before = most(original), res.friction_use_after = most(tr);
  }
  if (res.amplitude < 1) res.gain = std::move(gain);
  return res;
}

}  // namespace retarget
