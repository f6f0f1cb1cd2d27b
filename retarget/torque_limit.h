// Feed-forward torque limits that keep the dance (docs/method.md s.7):
// where the torque the dance needs passes hardware.yaml's envelope (less
// its margin), the body's motion about its mean pose is scaled down there
// only, by a smooth gain (the arms' and head's by their own), and the
// balance made again; a quick squat
// or one arm flick does not shrink the whole dance, as the amplitude
// ladder would.
#pragma once
#include <mujoco/mujoco.h>

#include <functional>
#include <string>
#include <vector>

#include "retarget/balance.h"
#include "retarget/hardware.h"
#include "retarget/retarget.h"

namespace retarget {

// Per frame, the largest |feed-forward torque| / allowed torque over the
// joint actuators (1: at the limit); `worst` gets the joint of the peak.
// What the torque limit measures, for a caller to measure the same.
std::vector<double> torque_shares(const mjModel* m, const HardwareLimits& hardware, const JointTrajectory& trajectory,
                                  std::string* worst = nullptr);

struct TorqueLimitResult {
  double peak_share_before = 0, peak_share_after = 0;  // of the allowed torque
  std::string worst_joint;                             // the peak's, before
  // The body's (all but apart_qpos): its least share of the motion kept,
  // the share of frames under 99 %, the share kept per frame (empty: not
  // limited).
  double min_gain = 1, scaled_share = 0;
  std::vector<double> gain;
  std::vector<double> arms_and_head_gain;  // apart_qpos's own, per frame (empty: all 1)
  int passes = 0;
  // The pass kept, the lowest within what is allowed (a share of 1):
  // 1..passes, or 0 when none was (balanced left as given; gain empty,
  // min_gain 1, peak_share_after the dance's own).
  int kept_pass = 0;
  double lowest_tried_share = 0;  // the lowest peak a pass reached (the given's without passes)
};

// A trajectory balanced (feet planted, balance filtered, feed-forward
// torques filled in) and its balance filter's result, together.
struct Balanced {
  JointTrajectory trajectory;
  BalanceFilterResult zmp;
};

// `balanced` is balance(shaped). While a frame needs more than
// target_share (+ 0.02) of the allowed torque, the gain there is lowered in
// proportion, shaped is scaled by it (scale_amplitude) and balanced again,
// up to max_passes times, the gain never under min_gain (a dance that
// needs less is too hard for these motors, not one to freeze); the lowest
// pass within what is allowed (a share of 1) is kept (kept_pass), else the
// dance as given (a lower amplitude still over it is not a trade to
// make). Stepping
// (`steps`): the pelvis's sway is scaled about the feet's travel. The
// joints at apart_qpos (arms_and_head_apart; ascending) have a gain of
// their own, lowered only where their own actuators are over: the body's
// gain answers the body's actuators, whatever loads them. Not a guarantee:
// the check verifies the result.
TorqueLimitResult limit_torque(const mjModel* m, const HardwareLimits& hardware, const JointTrajectory& shaped,
                               const std::function<Balanced(const JointTrajectory&)>& balance, Balanced& balanced,
                               const FootTrack* steps = nullptr, const std::vector<int>& apart_qpos = {},
                               double target_share = 0.95, int max_passes = 4, double min_gain = 0.25);

}  // namespace retarget
