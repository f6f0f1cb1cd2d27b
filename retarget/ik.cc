#include "retarget/ik.h"

#include <Eigen/Cholesky>
#include <algorithm>

#include "tga/random.h"

namespace retarget {

namespace {

Vec3 point_position(const mjData* d, const PointTarget& pt) { return body_point(d, pt.body, pt.offset); }

IkResult descend(const mjModel* m, mjData* d, const Morphology& morph, const LandmarkMap& map, const IkTargets& t,
                 const std::vector<double>& q_init, const std::vector<double>& posture, const IkOptions& opt) {
  const int nv = m->nv;
  IkResult out;
  out.qpos = q_init;
  // Which dofs the solver may move.
  std::vector<bool> active(static_cast<size_t>(nv), false);
  for (size_t i = 0; i < morph.joints.size(); ++i) {
    if (!opt.only_joints.empty() && std::find(opt.only_joints.begin(), opt.only_joints.end(), static_cast<int>(i)) == opt.only_joints.end())
      continue;
    const auto& j = morph.joints[i];
    const int n = j.type == mjJNT_BALL ? 3 : 1;
    for (int k = 0; k < n; ++k) active[static_cast<size_t>(j.dof + k)] = true;
  }
  if (opt.move_root && opt.only_joints.empty() && morph.free_joint >= 0)
    for (int k = 0; k < 6; ++k) active[static_cast<size_t>(m->jnt_dofadr[morph.free_joint] + k)] = true;

  Eigen::MatrixXd jac_point(3, nv);
  Eigen::MatrixXd h(nv, nv);
  Eigen::VectorXd g(nv), dq(nv), qerr(nv);
  std::vector<double> jacp(static_cast<size_t>(3 * nv));
  // Weighted squared target error plus the posture term at q.
  auto cost = [&](const std::vector<double>& q) {
    mju_copy(d->qpos, q.data(), m->nq);
    mj_kinematics(m, d);
    double c = 0;
    for (int j = 0; j < tga::kTga20JointCount; ++j)
      if (t.weight[static_cast<size_t>(j)] > 0)
        c += t.weight[static_cast<size_t>(j)] *
             (t.position[static_cast<size_t>(j)] - landmark_position(m, d, map.landmarks[static_cast<size_t>(j)])).squaredNorm();
    for (const auto& pt : t.points) c += pt.weight * (pt.position - point_position(d, pt)).squaredNorm();
    mj_differentiatePos(m, qerr.data(), 1.0, q.data(), posture.data());
    for (int c2 = 0; c2 < nv; ++c2)
      if (active[static_cast<size_t>(c2)]) c += opt.posture_weight * qerr(c2) * qerr(c2);
    return c;
  };
  auto project = [&](std::vector<double>& q) {
    for (const auto& jt : morph.joints)
      if (jt.type == mjJNT_HINGE || jt.type == mjJNT_SLIDE)
        q[static_cast<size_t>(jt.qpos)] = std::clamp(q[static_cast<size_t>(jt.qpos)], jt.lower, jt.upper);
  };
  double lambda = opt.damping;
  double current = cost(out.qpos);
  std::vector<double> trial;
  for (out.iterations = 0; out.iterations < opt.max_iterations; ++out.iterations) {
    mju_copy(d->qpos, out.qpos.data(), m->nq);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    h.setZero();
    g.setZero();
    for (int j = 0; j < tga::kTga20JointCount; ++j) {
      const double w = t.weight[static_cast<size_t>(j)];
      if (w <= 0) continue;
      const Landmark& l = map.landmarks[static_cast<size_t>(j)];
      const Vec3 p = landmark_position(m, d, l);
      mj_jac(m, d, jacp.data(), nullptr, p.data(), landmark_body(m, l));
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < nv; ++c) jac_point(r, c) = active[static_cast<size_t>(c)] ? jacp[static_cast<size_t>(r * nv + c)] : 0.0;
      const Vec3 e = t.position[static_cast<size_t>(j)] - p;
      h.noalias() += w * jac_point.transpose() * jac_point;
      g.noalias() += w * jac_point.transpose() * e;
    }
    for (const auto& pt : t.points) {
      const Vec3 p = point_position(d, pt);
      mj_jac(m, d, jacp.data(), nullptr, p.data(), pt.body);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < nv; ++c) jac_point(r, c) = active[static_cast<size_t>(c)] ? jacp[static_cast<size_t>(r * nv + c)] : 0.0;
      h.noalias() += pt.weight * jac_point.transpose() * jac_point;
      g.noalias() += pt.weight * jac_point.transpose() * (pt.position - p);
    }
    // Posture: the difference to the posture qpos in velocity space.
    mj_differentiatePos(m, qerr.data(), 1.0, out.qpos.data(), posture.data());
    for (int c = 0; c < nv; ++c) {
      if (!active[static_cast<size_t>(c)]) {
        h(c, c) = 1;
        g(c) = 0;
        continue;
      }
      h(c, c) += opt.posture_weight;
      g(c) += opt.posture_weight * qerr(c);
    }
    // Levenberg-Marquardt: shrink the damping after a step that lowers the
    // cost, grow it (and retry) after one that does not. Hard limits: every
    // limited hinge and slide is projected back into its range.
    bool accepted = false;
    for (int tries = 0; tries < 12 && !accepted; ++tries) {
      Eigen::MatrixXd hl = h;
      hl.diagonal().array() += lambda;
      dq = hl.ldlt().solve(g);
      trial = out.qpos;
      mj_integratePos(m, trial.data(), dq.data(), 1.0);
      project(trial);
      const double c = cost(trial);
      if (c <= current) {
        accepted = true;
        out.qpos = trial;
        current = c;
        lambda = std::max(lambda / 3, 1e-9);
      } else {
        lambda *= 4;
      }
    }
    if (!accepted || dq.lpNorm<Eigen::Infinity>() < opt.tolerance) break;
  }
  mju_copy(d->qpos, out.qpos.data(), m->nq);
  mj_kinematics(m, d);
  for (int j = 0; j < tga::kTga20JointCount; ++j)
    if (t.weight[static_cast<size_t>(j)] > 0)
      out.residual_m[static_cast<size_t>(j)] = (t.position[static_cast<size_t>(j)] - landmark_position(m, d, map.landmarks[static_cast<size_t>(j)])).norm();
  return out;
}

double worst(const IkResult& r) { return *std::max_element(r.residual_m.begin(), r.residual_m.end()); }

}  // namespace

IkResult solve_ik(const mjModel* m, mjData* d, const Morphology& morph, const LandmarkMap& map, const IkTargets& t,
                  const std::vector<double>& q_init, const std::vector<double>& posture, const IkOptions& opt) {
  IkResult best = descend(m, d, morph, map, t, q_init, posture, opt);
  best.attempts = 1;
  tga::Rng rng(0x9e3779b97f4a7c15ULL);
  for (int k = 0; k < opt.restarts && worst(best) > opt.restart_above_m; ++k) {
    std::vector<double> start = q_init;
    for (const auto& jt : morph.joints)
      if (jt.type == mjJNT_HINGE || jt.type == mjJNT_SLIDE) {
        const double span = jt.upper - jt.lower;
        const double x = start[static_cast<size_t>(jt.qpos)] + (rng.uniform() - 0.5) * std::min(2.0, span);
        start[static_cast<size_t>(jt.qpos)] = std::clamp(x, jt.lower + 0.05 * span, jt.upper - 0.05 * span);
      }
    IkResult r = descend(m, d, morph, map, t, start, posture, opt);
    if (worst(r) < worst(best)) r.attempts = best.attempts, best = std::move(r);
    ++best.attempts;
  }
  return best;
}

}  // namespace retarget
