// Joint velocity limits that keep the dance's timing (docs/method.md s.7):
// a joint too fast is scaled about its mean only where it is too fast, by a
// gain that eases in and out over about a beat, so one fast arm swing does
// not shrink the whole dance. Free of MuJoCo: one joint's samples in.
#pragma once
#include <Eigen/Core>

namespace retarget {

struct VelocityLimitResult {
  double peak_before = 0, peak_after = 0;  // rad/s (or m/s for a slide)
  double min_gain = 1;                     // smallest share of the motion kept at any sample
  double scaled_share = 0;                 // share of the samples with less than 99 % kept
};

// Samples q at rate_hz, scaled about their mean by a smooth gain g(t) in
// (0, 1] so that |dq/dt| (backward differences) stays within limit. The gain
// is C1 (a minimum filter, then two box filters of half_width_s), so the
// acceleration stays bounded; if the eased passes do not get there, the
// remainder is scaled uniformly, so the limit always holds.
VelocityLimitResult limit_velocity(Eigen::Ref<Eigen::VectorXd> q, double rate_hz, double limit,
                                   double half_width_s = 0.15);

// The same for the acceleration (|d2q/dt2|, central differences, rad/s^2),
// the motion scaled where it accelerates too hard about its heading, not
// its mean (docs/method.md (21w)): the motion low-passed by two means over
// +-half_width_s (wider, up to the mean, while that heading itself
// accelerates over half the limit). A turn is kept; the twist about it is
// scaled. The limit always holds.
VelocityLimitResult limit_acceleration(Eigen::Ref<Eigen::VectorXd> q, double rate_hz, double limit,
                                       double half_width_s = 0.15);

// A smooth gain (C1: a minimum over [f - 2h, f + 2h], then two means over
// [f - h, f + h]) from a per-sample ask in (0, 1]: never above the ask at
// the sample that asked, easing in and out over about 4h samples.
Eigen::VectorXd smooth_gain(const Eigen::VectorXd& ask, int half_width);

// For a motion that travels (a turn: the yaw ramps from one heading to the
// next), scaling about the mean would shrink the turn: a too-fast stretch is
// stretched in time instead, centred where it was (slew-limited forwards
// and backwards, averaged), smoothed (bounded acceleration) and blended in
// over half_width_s around the stretch; the limit holds exactly and the
// headings before and after the turn are kept. Samples away from a fast
// stretch are kept; scaled_share counts the samples changed.
VelocityLimitResult limit_slew(Eigen::Ref<Eigen::VectorXd> q, double rate_hz, double limit, double half_width_s = 0.05);

struct RangeLimitResult {
  double overshoot_before = 0;  // furthest a sample was beyond an end
  double min_gain = 1, scaled_share = 0;
};
// A joint's range kept the velocity limit's way (docs/method.md s.7): where
// the samples pass an end, the motion is scaled about its mean (held inside
// the range) by the smooth gain of smooth_gain, each sample that passed
// asking for the gain that puts it on the end. Timing kept, the range held
// exactly, the acceleration bounded by the motion's own and the gain's
// rate: an end met at speed v is not turned at v^2 / band, as a pointwise
// easing into the range turns it. Untouched within the range.
RangeLimitResult limit_range(Eigen::Ref<Eigen::VectorXd> q, double lower, double upper, double rate_hz,
                             double half_width_s = 0.15);

}  // namespace retarget
