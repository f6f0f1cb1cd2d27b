// The pelvis's turn (its yaw about the vertical) kept to what the legs can
// follow: planted feet turn no faster than the hips; stepping feet turn the
// body no further than the hips' yaw reaches from each foot.
#pragma once
#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "retarget/retarget.h"

namespace retarget {

// The angle a (rad) whole turns away, put within half a turn of `to`.
inline double yaw_near(double a, double to) { return to + std::remainder(a - to, 2 * M_PI); }

// The root's orientation per frame as q = yaw(psi) * rest: the yaw
// unwrapped over the dance, the rest (tilt) kept apart. A free joint required.
struct PelvisYaw {
  Eigen::VectorXd yaw;
  std::vector<Eigen::Quaterniond> rest;
};
PelvisYaw pelvis_yaw(const mjModel* m, const JointTrajectory& trajectory);
// The frames whose yaw differs from `given`'s set to yaw(f) over their rest
// (the others untouched, bit for bit; each on the given quaternion's
// hemisphere); false if none changed. qvel and qacc are left to the caller.
bool set_pelvis_yaw(const mjModel* m, const PelvisYaw& given, const Eigen::VectorXd& yaw, JointTrajectory& trajectory);

// Planted mode: feet that stay where they stand cannot follow a turn, so
// the pelvis turns no faster than the hips can follow: its yaw stretched
// in time where it is faster (limit_slew) than `limit` rad/s, then its
// twist about its heading scaled where it accelerates harder
// (limit_acceleration, docs/method.md (21w)) than acceleration_limit
// rad/s^2 (what the soles' friction carries, turn_acceleration_limit; the
// heading kept), its tilt kept; noted in trajectory.scaled. A turn the
// dancer steps through is danced on the spot.
void limit_pelvis_turn(const mjModel* m, const Morphology& robot, JointTrajectory& trajectory, double limit,
                       double acceleration_limit = INFINITY);

// Per leg (left, right): how far the foot turns about the vertical from
// its stand yaw relative to the pelvis, lower and upper (rad): the sums of
// the ranges, less their stand angles, of the leg's hinges whose axis is
// within 30 deg of the vertical in the stand pose (the hip's yaw; signed by
// the axis' direction).
std::array<Eigen::Vector2d, 2> leg_yaw_ranges(const RobotModel& robot);

// How far inside each leg's yaw range keep_turn_within_legs keeps the
// pelvis by default (rad), and, with that margin, the pelvis's room
// between two feet turned alike: the narrower leg's range less its margin
// at both ends (a margin at most 0.35 of a range). Feet splayed by more
// than that pin the pelvis between them.
constexpr double kLegYawMarginRad = 0.55;
double hips_yaw_room(const RobotModel& robot, double margin_rad = kLegYawMarginRad);

// Stepping (docs/method.md s.8.4, Turns): the pelvis's yaw per frame kept
// where both hips reach their foot's yaw in the track (stance or swing),
// margin_rad inside each leg's yaw range (at most 0.35 of it): a dancer's
// spin on one foot, which a flat footprint cannot pivot through, is danced
// as far as the hips turn, a spin past a bound by half a turn coming in
// from the other bound through the range. Then the whole yaw no faster
// than max_rate_rad_s (limit_slew): the stance hip carries it. The margin
// is wide because the legs' solve meets the hip yaw's range end before the
// foot's yaw does (bent knees turn the foot with the rolls too); measured
// in s.8.4. Its tilt kept; noted in trajectory.scaled; qvel and qacc
// recomputed when anything changed.
void keep_turn_within_legs(const RobotModel& robot, JointTrajectory& trajectory, const FootTrack& track,
                           double max_rate_rad_s, double margin_rad = kLegYawMarginRad);

}  // namespace retarget
