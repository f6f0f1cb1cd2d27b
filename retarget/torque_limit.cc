#include "retarget/torque_limit.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "retarget/actuator.h"
#include "retarget/balance.h"
#include "retarget/velocity_limit.h"

namespace retarget {

std::vector<double> torque_shares(const mjModel* m, const HardwareLimits& hw, const JointTrajectory& tr,
                                  std::string* worst) {
  const int nu = m->nu, nv = m->nv;
  std::vector<double> share(static_cast<size_t>(tr.frames), 0.0);
  if (static_cast<int>(tr.tau_ff.size()) != tr.frames * nu) return share;
  double peak = 0;
  for (int a = 0; a < nu; ++a) {
    if (m->actuator_trntype[a] != mjTRN_JOINT) continue;
    const double stall = joint_torque_limit_nm(m, a, hw.torque_limit_nm), gear = m->actuator_gear[6 * a];
    const int dof = m->jnt_dofadr[m->actuator_trnid[2 * a]];
    for (int f = 0; f < tr.frames; ++f) {
      const double tau = gear * tr.tau_ff[static_cast<size_t>(f * nu + a)];
      const double allowed = hw.allowed_torque_nm(stall, tau, tr.qvel[static_cast<size_t>(f * nv + dof)]);
      const double s = allowed > 0 ? std::abs(tau) / allowed : (tau != 0 ? INFINITY : 0);
      share[static_cast<size_t>(f)] = std::max(share[static_cast<size_t>(f)], s);
      if (worst && s > peak) peak = s, *worst = actuator_name(m, a);
    }
  }
  return share;
}

namespace {

double peak_of(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

}  // namespace

TorqueLimitResult limit_torque(const mjModel* m, const HardwareLimits& hw, const JointTrajectory& shaped,
                               const std::function<JointTrajectory(const JointTrajectory&)>& balance,
                               JointTrajectory& balanced, const FootTrack* steps, double target_share, int max_passes,
                               double min_gain) {
  TorqueLimitResult r;
  std::vector<double> share = torque_shares(m, hw, balanced, &r.worst_joint);
  r.peak_share_before = r.peak_share_after = peak_of(share);
  // Asked for target_share, done within 2 % of it (the passes' gains barely move closer).
  const double done = target_share + 0.02;
  if (r.peak_share_before <= done || shaped.frames < 2) return r;
  // Eased over about a beat, as the velocity limit's gain.
  const int h = std::max(1, static_cast<int>(std::lround(0.15 * shaped.rate_hz)));
  Eigen::VectorXd gain = Eigen::VectorXd::Ones(shaped.frames);
  for (; r.passes < max_passes && r.peak_share_after > done; ++r.passes) {
    // Squared: the mean pose's gravity load does not scale with the motion,
    // so the share falls more slowly than the gain (docs/method.md s.7).
    Eigen::VectorXd ask = gain;
    for (int f = 0; f < shaped.frames; ++f)
      if (share[static_cast<size_t>(f)] > target_share)
        ask(f) *= std::pow(target_share / share[static_cast<size_t>(f)], 2);
    gain = gain.cwiseMin(smooth_gain(ask, h)).cwiseMax(min_gain);
    JointTrajectory scaled = shaped;
    scale_amplitude(m, scaled, std::vector<double>(gain.data(), gain.data() + gain.size()), steps);
    balanced = balance(scaled);
    share = torque_shares(m, hw, balanced);
    r.peak_share_after = peak_of(share);
  }
  r.gain.assign(gain.data(), gain.data() + gain.size());
  r.min_gain = gain.minCoeff();
  r.scaled_share = static_cast<double>((gain.array() < 0.99).count()) / static_cast<double>(gain.size());
  return r;
}

}  // namespace retarget
