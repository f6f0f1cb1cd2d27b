#include "retarget/torque_limit.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

#include "retarget/actuator.h"
#include "retarget/balance.h"
#include "retarget/velocity_limit.h"

namespace retarget {

namespace {

// Per frame, the largest share over the actuators of the body (out[0]) and
// over those of the joints at `apart` qpos addresses, ascending (out[1]).
std::array<std::vector<double>, 2> shares_by_part(const mjModel* m, const HardwareLimits& hw, const JointTrajectory& tr,
                                                  const std::vector<int>& apart, std::string* worst) {
  const int nu = m->nu, nv = m->nv;
  std::array<std::vector<double>, 2> share;
  share.fill(std::vector<double>(static_cast<size_t>(tr.frames), 0.0));
  if (static_cast<int>(tr.tau_ff.size()) != tr.frames * nu) return share;
  double peak = 0;
  for (int a = 0; a < nu; ++a) {
    if (m->actuator_trntype[a] != mjTRN_JOINT) continue;
    const double stall = joint_torque_limit_nm(m, a, hw.torque_limit_nm), gear = m->actuator_gear[6 * a];
    const int joint = m->actuator_trnid[2 * a], dof = m->jnt_dofadr[joint];
    auto& part = share[std::binary_search(apart.begin(), apart.end(), m->jnt_qposadr[joint]) ? 1 : 0];
    for (int f = 0; f < tr.frames; ++f) {
      const double tau = gear * tr.tau_ff[static_cast<size_t>(f * nu + a)];
      const double allowed = hw.allowed_torque_nm(stall, tau, tr.qvel[static_cast<size_t>(f * nv + dof)]);
      const double s = allowed > 0 ? std::abs(tau) / allowed : (tau != 0 ? INFINITY : 0);
      part[static_cast<size_t>(f)] = std::max(part[static_cast<size_t>(f)], s);
      if (worst && s > peak) peak = s, *worst = actuator_name(m, a);
    }
  }
  return share;
}

double peak_of(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

// Where a frame needs more than target_share, its gain lowered in
// proportion, squared: the mean pose's gravity load does not scale with
// the motion, so the share falls more slowly than the gain (docs/method.md
// s.7); eased over h frames.
void lower_where_over(const std::vector<double>& share, double target_share, int h, double min_gain,
                      Eigen::VectorXd& gain) {
  Eigen::VectorXd ask = gain;
  for (Eigen::Index f = 0; f < gain.size(); ++f)
    if (share[static_cast<size_t>(f)] > target_share)
      ask(f) *= std::pow(target_share / share[static_cast<size_t>(f)], 2);
  gain = gain.cwiseMin(smooth_gain(ask, h)).cwiseMax(min_gain);
}

std::vector<double> values(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

std::vector<double> torque_shares(const mjModel* m, const HardwareLimits& hw, const JointTrajectory& tr,
                                  std::string* worst) {
  return shares_by_part(m, hw, tr, {}, worst)[0];
}

TorqueLimitResult limit_torque(const mjModel* m, const HardwareLimits& hw, const JointTrajectory& shaped,
                               const std::function<Balanced(const JointTrajectory&)>& balance, Balanced& balanced,
                               const FootTrack* steps, const std::vector<int>& apart_qpos, double target_share,
                               int max_passes, double min_gain) {
  TorqueLimitResult r;
  auto share = shares_by_part(m, hw, balanced.trajectory, apart_qpos, &r.worst_joint);
  r.peak_share_before = r.peak_share_after = r.lowest_tried_share = std::max(peak_of(share[0]), peak_of(share[1]));
  // Asked for target_share, done within 2 % of it (the passes' gains barely move closer).
  const double done = target_share + 0.02;
  if (r.peak_share_before <= done || shaped.frames < 2) return r;
  // Eased over about a beat, as the velocity limit's gain.
  const int h = std::max(1, static_cast<int>(std::lround(0.15 * shaped.rate_hz)));
  Eigen::VectorXd gain = Eigen::VectorXd::Ones(shaped.frames), apart_gain = gain;
  // A pass is kept only within what is allowed (a share of 1: the check's
  // hardware limits fail any feed-forward over it), the lowest such: a
  // lower amplitude still over it buys neither the hardware nor the check,
  // and where the peak is not the motion's a lower gain need not lower it
  // (docs/method.md s.7). The lowest peak a pass reached is reported
  // either way.
  struct Pass {
    Balanced balanced;
    Eigen::VectorXd gain, apart_gain;
    double peak = 0;
    int pass = 0;
  } kept{{}, gain, apart_gain, r.peak_share_before, 0};  // pass 0: the dance as given, in `balanced`
  for (double peak = r.peak_share_before; r.passes < max_passes && peak > done;) {
    const Eigen::VectorXd last = gain, last_apart = apart_gain;
    lower_where_over(share[0], target_share, h, min_gain, gain);
    lower_where_over(share[1], target_share, h, min_gain, apart_gain);
    if (gain == last && apart_gain == last_apart) break;  // at the floor where over: the same pass again
    JointTrajectory scaled = shaped;
    // An all-1 gain: left exactly as they are.
    const ArmsAndHead arms_and_head{apart_qpos, apart_gain.minCoeff() < 1 ? values(apart_gain) : std::vector<double>{}};
    scale_amplitude(m, scaled, values(gain), steps, &arms_and_head);
    Balanced tried = balance(scaled);
    ++r.passes;
    share = shares_by_part(m, hw, tried.trajectory, apart_qpos, nullptr);
    peak = std::max(peak_of(share[0]), peak_of(share[1]));
    r.lowest_tried_share = std::min(r.lowest_tried_share, peak);
    if (peak <= 1 && (kept.pass == 0 || peak < kept.peak)) kept = {std::move(tried), gain, apart_gain, peak, r.passes};
  }
  r.kept_pass = kept.pass, r.peak_share_after = kept.peak;
  if (kept.pass == 0) return r;  // no pass within the limit: the dance as given
  balanced = std::move(kept.balanced);
  r.gain = values(kept.gain), r.min_gain = kept.gain.minCoeff();
  if (kept.apart_gain.minCoeff() < 1) r.arms_and_head_gain = values(kept.apart_gain);
  r.scaled_share = static_cast<double>((kept.gain.array() < 0.99).count()) / static_cast<double>(kept.gain.size());
  return r;
}

}  // namespace retarget
