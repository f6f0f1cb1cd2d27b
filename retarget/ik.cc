#include "retarget/ik.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "tga/random.h"

namespace retarget {

namespace {

// A weighted point target at the current kinematics.
struct PointError {
  int body;
  Vec3 now, target;
  double weight;
};

// The least-squares problem of one solve (docs/method.md s.7): weighted
// point targets plus a pull towards the posture, over the dofs that may
// move only (a legs-only solve factors 12 dofs, not the whole body's).
struct Problem {
  Configuration& config;
  const mjModel* m;
  mjData* d;
  const IkTargets& targets;
  const std::vector<double>& posture;
  const IkOptions& opt;
  std::vector<int> dofs;
  std::vector<PointError> errors;
  Eigen::VectorXd qerr;
  std::vector<double> jacp;

  // Every weighted target where it is now (after mj_kinematics).
  void measure() {
    errors.clear();
    for (int j = 0; j < tga::kTga20JointCount; ++j) {
      const double w = targets.weight[static_cast<size_t>(j)];
      if (w <= 0) continue;
      const Landmark& l = config.robot().landmark(j);
      errors.push_back({landmark_body(m, l), landmark_position(m, d, l), targets.position[static_cast<size_t>(j)], w});
    }
    for (const auto& pt : targets.points)
      errors.push_back({pt.body, body_point(d, pt.body, pt.offset), pt.position, pt.weight});
  }

  double posture_cost(const std::vector<double>& q) {
    mj_differentiatePos(m, qerr.data(), 1.0, q.data(), posture.data());
    double c = 0;
    for (int v : dofs) c += opt.posture_weight * qerr(v) * qerr(v);
    return c;
  }

  double cost(const std::vector<double>& q) {
    config.update(q);
    measure();
    double c = posture_cost(q);
    for (const auto& e : errors) c += e.weight * (e.target - e.now).squaredNorm();
    return c;
  }

  // Gauss-Newton normal equations at q: h = J'WJ + posture, g = J'We + posture.
  // The kinematics and the errors are the last cost()'s, which was at q:
  // running them again would give the same numbers, bit for bit.
  void normal_equations(const std::vector<double>& q, Eigen::MatrixXd& h, Eigen::VectorXd& g) {
    mj_comPos(m, d);  // mj_jac reads cdof and the subtree COMs
    const int nv = m->nv, na = static_cast<int>(dofs.size());
    Eigen::MatrixXd jac(3 * static_cast<int>(errors.size()), na);
    Eigen::VectorXd e(jac.rows());
    for (size_t i = 0; i < errors.size(); ++i) {
      const double root_w = std::sqrt(errors[i].weight);
      mj_jac(m, d, jacp.data(), nullptr, errors[i].now.data(), errors[i].body);
      for (int r = 0; r < 3; ++r)
        for (int a = 0; a < na; ++a)
          jac(static_cast<Eigen::Index>(3 * i) + r, a) =
              root_w * jacp[static_cast<size_t>(r * nv + dofs[static_cast<size_t>(a)])];
      e.segment<3>(static_cast<Eigen::Index>(3 * i)) = root_w * (errors[i].target - errors[i].now);
    }
    h.setZero(na, na);
    h.selfadjointView<Eigen::Lower>().rankUpdate(jac.transpose());
    g.noalias() = jac.transpose() * e;
    mj_differentiatePos(m, qerr.data(), 1.0, q.data(), posture.data());
    for (int a = 0; a < na; ++a) {
      h(a, a) += opt.posture_weight;
      g(a) += opt.posture_weight * qerr(dofs[static_cast<size_t>(a)]);
    }
  }
};

std::vector<int> active_dofs(const mjModel* m, const Morphology& morph, const IkOptions& opt) {
  std::vector<bool> active(static_cast<size_t>(m->nv), false);
  for (size_t i = 0; i < morph.joints.size(); ++i) {
    if (!opt.only_joints.empty() &&
        std::find(opt.only_joints.begin(), opt.only_joints.end(), static_cast<int>(i)) == opt.only_joints.end())
      continue;
    const auto& j = morph.joints[i];
    for (int k = 0; k < (j.type == mjJNT_BALL ? 3 : 1); ++k) active[static_cast<size_t>(j.dof + k)] = true;
  }
  if (opt.move_root && opt.only_joints.empty() && morph.free_joint >= 0)
    for (int k = 0; k < 6; ++k) active[static_cast<size_t>(m->jnt_dofadr[morph.free_joint] + k)] = true;
  std::vector<int> dofs;
  for (int v = 0; v < m->nv; ++v)
    if (active[static_cast<size_t>(v)]) dofs.push_back(v);
  return dofs;
}

void project_into_limits(const Morphology& morph, std::vector<double>& q) {
  for (const auto& jt : morph.joints)
    if (jt.type == mjJNT_HINGE || jt.type == mjJNT_SLIDE)
      q[static_cast<size_t>(jt.qpos)] = std::clamp(q[static_cast<size_t>(jt.qpos)], jt.lower, jt.upper);
}

// Levenberg-Marquardt: the damping shrinks after a step that lowers the cost
// and grows (the step retried) after one that does not. Hard limits: every
// limited hinge and slide is projected back into its range after each step.
IkResult descend(Configuration& config, const IkTargets& t, const std::vector<double>& q_init,
                 const std::vector<double>& posture, const IkOptions& opt) {
  const mjModel* m = config.model();
  const Morphology& morph = config.robot().morphology;
  Problem pb{config,
             m,
             config.data(),
             t,
             posture,
             opt,
             active_dofs(m, morph, opt),
             {},
             Eigen::VectorXd(m->nv),
             std::vector<double>(static_cast<size_t>(3 * m->nv))};
  IkResult out;
  out.qpos = q_init;
  Eigen::MatrixXd h, hl;
  Eigen::VectorXd g, step;
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(m->nv);
  double lambda = opt.damping, current = pb.cost(out.qpos);
  std::vector<double> trial;
  bool at_result = true;  // config (and pb.errors) at out.qpos: the last cost() was there
  for (out.iterations = 0; out.iterations < opt.max_iterations && !pb.dofs.empty(); ++out.iterations) {
    pb.normal_equations(out.qpos, h, g);
    bool accepted = false;
    const double before = current;
    for (int tries = 0; tries < 12 && !accepted; ++tries) {
      hl = h;
      hl.diagonal().array() += lambda;
      step = hl.ldlt().solve(g);
      for (size_t a = 0; a < pb.dofs.size(); ++a) dq(pb.dofs[a]) = step(static_cast<Eigen::Index>(a));
      trial = out.qpos;
      mj_integratePos(m, trial.data(), dq.data(), 1.0);
      project_into_limits(morph, trial);
      const double c = pb.cost(trial);
      accepted = c <= current;
      at_result = accepted;
      if (accepted)
        out.qpos = trial, current = c, lambda = std::max(lambda / 3, 1e-9);
      else
        lambda *= 4;
    }
    if (!accepted || step.lpNorm<Eigen::Infinity>() < opt.tolerance || before - current <= opt.cost_tolerance * before)
      break;
  }
  if (!at_result) config.update(out.qpos);
  for (int j = 0; j < tga::kTga20JointCount; ++j)
    if (t.weight[static_cast<size_t>(j)] > 0)
      out.residual_m[static_cast<size_t>(j)] = (t.position[static_cast<size_t>(j)] - config.landmark(j)).norm();
  return out;
}

double worst(const IkResult& r) { return *std::max_element(r.residual_m.begin(), r.residual_m.end()); }

}  // namespace

IkResult solve_ik(Configuration& config, const IkTargets& t, const std::vector<double>& q_init,
                  const std::vector<double>& posture, const IkOptions& opt) {
  const Morphology& morph = config.robot().morphology;
  IkResult best = descend(config, t, q_init, posture, opt);
  best.attempts = 1;
  tga::Rng rng(0x9e3779b97f4a7c15ULL);
  bool state_at_best = true;  // each descent leaves config at its own result
  for (int k = 0; k < opt.restarts && worst(best) > opt.restart_above_m; ++k) {
    std::vector<double> start = q_init;
    for (const auto& jt : morph.joints)
      if (jt.type == mjJNT_HINGE || jt.type == mjJNT_SLIDE) {
        const double span = jt.upper - jt.lower;
        const double x = start[static_cast<size_t>(jt.qpos)] + (rng.uniform() - 0.5) * std::min(2.0, span);
        start[static_cast<size_t>(jt.qpos)] = std::clamp(x, jt.lower + 0.05 * span, jt.upper - 0.05 * span);
      }
    IkResult r = descend(config, t, start, posture, opt);
    state_at_best = worst(r) < worst(best);
    if (state_at_best) r.attempts = best.attempts, best = std::move(r);
    ++best.attempts;
  }
  if (!state_at_best) config.update(best.qpos);
  return best;
}

}  // namespace retarget
