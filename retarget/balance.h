// Dynamic balance of a joint trajectory: its zero-moment point (ZMP) and a
// filter that moves the pelvis so the ZMP stays inside the feet (Kajita's
// cart-table model). Kinematic COM margins are not enough: a dance fast
// enough to be worth watching pushes the ZMP well beyond the COM. docs/method.md s.8.
#pragma once
#include <cmath>
#include <vector>

#include "retarget/floor.h"
#include "retarget/retarget.h"

namespace retarget {

// ZMP per frame (docs/method.md (20)) on the plane z = floor_z: where the ground wrench the motion
// needs (mj_inverse on the floating base, constraints off) has no horizontal
// moment. Includes the angular-momentum terms the cart-table model drops.
// Requires a free joint; qvel and qacc filled (fill_derivatives). NaN where
// the floor would carry under 1 % of the weight: there is no ZMP then.
std::vector<Eigen::Vector2d> zero_moment_points(const mjModel* m, const JointTrajectory& trajectory, double floor_z);
// Whether the base wrench is Newton-Euler's alone (mj_rne with the
// accelerations, O(bodies)): mj_inverse's on the free joint's dofs is
// M qacc + bias minus their passive force, so with no armature, damping,
// spring or friction loss on them, no fluid or gravity-compensation
// forces, no spring or damper tendon from the robot to anything off it
// (the world) and no mjcb_passive it is the same, without the mass
// matrix, tendons and second pass mj_inverse computes.
// zero_moment_points uses it then, mj_inverse else.
bool newton_euler_suffices(const mjModel* m, int free_joint);

// Feed-forward torques of the reference, frames * nu in actuator order
// (N m at the joint divided by the gear): inverse dynamics (mj_inverse)
// minus the ground wrench, shared between the soles on the floor by where
// the ZMP lies between them. Joint-transmission actuators; others get 0.
std::vector<double> feedforward_torques(const RobotModel& robot, const JointTrajectory& trajectory);

struct BalanceFilterOptions {
  // ZMP at least this share of the support polygon's inner radius (its
  // centre's distance to the nearest edge) inside: room for tracking error.
  double zmp_margin_share = 0.5;
  int passes = 5;  // ZMP -> pelvis shift -> legs re-planted, repeated
  // A pelvis shift beyond this share of the inner radius (stepping: plus
  // what the steps ask, (21d)) means the dance is too big for these feet:
  // its amplitude is reduced (stepping: the body's, the arms and the head
  // keep theirs, arms_and_head_apart) and the filter run again. Per frame
  // (docs/method.md (21z)): where the ZMP target, the shift or the soles'
  // friction (planted; friction_share of the soles' friction coefficient:
  // the robust check's lowest draw) is missed, by the share that would meet
  // it (between x max_step_down and x amplitude_step a rung), smoothed over
  // the cart-table's time constant, down to min_gain, at most kMaxRungs
  // rungs; stepping keeps a rung only for the balance it buys (docs/method.md
  // (21z): the ladder stops at the first that buys none, the last kept one
  // danced). amplitude_ladder false turns the ladder off. balance_filter
  // throws std::invalid_argument unless 0 < max_step_down <= amplitude_step
  // < 1, min_gain is in (0, 1] and friction_share is over 0.
  double max_shift_share = 0.5;
  bool amplitude_ladder = true;
  double amplitude_step = 0.8, min_gain = 0.2, max_step_down = 0.5, friction_share = 0.5;
  // Planted: whether a frame over the soles' friction (21y) lowers its gain
  // too (off: measured and reported only).
  bool friction_ladder = true;
  // Stepping (docs/method.md s.8.4): the ZMP moved onto the stance sole over
  // this many cart-table time constants sqrt(z_com / g) before a lift-off
  // (and off it after a touch-down); the shift allowed grows by what the
  // steps ask; where the floor would carry under min_load_share of the
  // weight (a hop) the pelvis height is smoothed over hop_window_s, up to
  // hop_passes times.
  double transfer_time_constants = 2;
  double min_load_share = 0.2, hop_window_s = 0.3;
  int hop_passes = 6;
  // Stepping: the cart-table's correction is the COM's; the pelvis shift
  // that makes it comes from the COM's sensitivity to the pelvis with the
  // feet held (finite differences over this shift), its gain taken at
  // least min_com_gain.
  double sensitivity_delta_m = 0.005, min_com_gain = 0.3;
};
// The margin target counts as reached this close below it (the legs' solve
// and the 500 Hz ZMP move it by tenths of a millimetre from pass to pass).
inline constexpr double kZmpMarginTolerance_m = 1e-3;
// The amplitude ladder's rungs at most (docs/method.md (21z)). At
// the default steps a frame goes from 1 to min_gain in 8 rungs
// (0.8^8 < 0.2); the frames that miss ask in turn as the misses move, so
// three times that. A ladder cut there keeps its last rung and says so.
inline constexpr int kMaxRungs = 24;
struct BalanceFilterResult {
  double zmp_margin_target_m = 0;
  double zmp_margin_before_m = 0,
         zmp_margin_after_m = 0;  // minimum over frames where defined, signed (negative: outside); +inf if none
  double outside_before_s = 0, outside_after_s = 0;  // time with the ZMP outside the polygon
  // Where zmp_margin_after_m is: the frame's time (s from the trajectory's
  // first frame) and the floor's load there, its vertical force over the
  // weight (a load near 0 is a hop: the ZMP moves far on a small moment).
  // NaN where no frame has a ZMP.
  double worst_at_s = NAN, worst_load_share = NAN;
  double max_shift_m = 0;      // largest horizontal pelvis correction
  double zmp_undefined_s = 0;  // after: frames where the floor carries (almost) nothing: no ZMP (counted outside)
  double hops_left_s = 0;      // stepping: time the floor still carries under min_load_share after the softening
  double amplitude = 1;        // share of the dance's amplitude kept: the least over the frames
  double mean_amplitude = 1;   // its mean over the frames
  std::vector<double> gain;    // the share kept per frame (empty: all 1)
  // The largest share of the soles' friction the ground wrench uses,
  // before and after (docs/method.md (21y)); stepping, on each frame's
  // stance soles, measured only; 0 when not measured.
  double friction_use_before = 0, friction_use_after = 0;
  int passes = 0;
  bool reached = false;  // the ZMP margin was met
};

// The arms' and head's joints (arm_and_head_qpos: qpos addresses,
// ascending, hinges and slides) and their own gain, one per frame (empty:
// left as they are), where the body has another.
struct ArmsAndHead {
  std::vector<int> qpos;
  std::vector<double> gain;
};
// Those the balance ladder and the torque limit give their own gain:
// stepping, the arms' and head's; planted, none (kept so there, ginga_h's
// arms pushed the per-frame ladder lower; docs/method.md s.7).
ArmsAndHead arms_and_head_apart(const Morphology& robot, bool stepping);
// The motion scaled about its mean pose (joint space: hinge and slide
// offsets, the root's position; the root's orientation towards its mean)
// by a gain per frame (frames values in (0, 1]: the motion kept where it
// is 1), timing kept; then qvel and qacc recomputed. Stepping (`steps`,
// the feet's targets per frame): the root's horizontal path and its yaw
// are scaled about the feet's instead (pelvis_about_feet): the steps'
// travel and turns kept, the sway and twist about them scaled.
// `arms_and_head` by their own gain.
void scale_amplitude(const mjModel* m, JointTrajectory& trajectory, const std::vector<double>& gain,
                     const FootTrack* steps = nullptr, const ArmsAndHead* arms_and_head = nullptr);
// The root's horizontal place and its yaw (unwrapped) per frame (empty
// for a fixed base).
struct RootPath {
  std::vector<Eigen::Vector2d> xy;
  Eigen::VectorXd yaw_rad;
};
RootPath root_path(const mjModel* m, const JointTrajectory& trajectory);
// Stepping (docs/method.md s.8.4, Foot targets): the support the pelvis
// is scaled about, per frame: s(t) the stance foot's footprint (both down:
// their midpoint), and returned the COM path whose cart-table ZMP is s,
// c - T^2 c'' = s with T = sqrt(z_c / g) (z_c mean_com_height above the
// first frame's lowest point), c = s at the ends: about the line between
// the ends, s convolved with exp(-|t| / T) / 2T. So a pelvis scaled towards
// it stands over the stance foot, not between it and the swinging one.
std::vector<Eigen::Vector2d> support_path(const mjModel* m, const FootTrack& steps, const JointTrajectory& trajectory);
// The cart-table's z (21): the COM's height above floor_z, mean over the
// trajectory's frames (d: scratch data of m; the whole model's COM for a
// fixed base).
double mean_com_height(const mjModel* m, mjData* d, const JointTrajectory& trajectory, double floor_z);
// Stepping (docs/method.md s.8.4, Foot targets): the trajectory's root
// placed at c(t) + gain(t) (pelvis(t) - c(t)), c(t) support_path's plus
// the mean over the frames of pelvis - that path (with the feet still, c
// is pelvis's mean: the scaling about the mean);
// its yaw likewise about the mean of the feet's yaws (Turns: a rung of the
// ladder would otherwise pull a pelvis that turned with the feet back
// towards the dance's mean facing, out of the hips' reach), its tilt as
// the trajectory has it. qvel and qacc are left to the caller.
void pelvis_about_feet(const mjModel* m, const RootPath& pelvis, const std::vector<double>& gain,
                       const FootTrack& steps, JointTrajectory& trajectory);

// Planted feet (docs/method.md (21y)): per frame, the share of the soles'
// friction the ground wrench uses, (|f_h| + |M_z| / rho) / (mu f_z): f_h
// the horizontal force, M_z the vertical moment about the ZMP, mu
// friction_share x the soles' friction coefficient, rho the torsional
// friction radius about the ZMP with the wrench split between the soles as
// the feed-forward splits it (each sole's share pressing uniformly on the
// part of it symmetric about its CoP): 0.12 m for ginga_h with the ZMP
// between the feet, 0.068 m over one sole's centre. Above 1 the soles slip
// (turn or slide). Infinite where there is no ZMP or no split.
// With a foot track (stepping) each frame's stance soles, where its steps put them.
std::vector<double> friction_use(const RobotModel& robot, const JointTrajectory& trajectory, double friction_share,
                                 const FootTrack* steps = nullptr);

// Planted feet: the yaw acceleration of the whole body standing that the
// soles' friction carries (docs/method.md (21y)), mu f_z rho / I_z in the
// stand pose (I_z about the COM's vertical): the pelvis turn's bound
// (limit_pelvis_turn). ginga_h: 37 N m over its I_z. tga::InputError
// naming the robot's file where the soles have no friction (no sole geom
// that collides with the floor has any): the bound would be 0, every turn
// frozen, and planted feet could carry no turn at all.
double turn_acceleration_limit(const RobotModel& robot, double friction_share);

// Planted mode (docs/method.md (21)): shifts the pelvis horizontally by the cart-table correction
// dc - (z_com / g) dc'' = e (e: the ZMP's excursion beyond the margin), a
// tridiagonal system solved in O(frames), the correction zero at both ends;
// the legs are re-solved so the feet stay planted; repeated until the ZMP
// is inside or the passes run out. When it takes more than a small pelvis
// shift, the dance's amplitude is reduced and the filter run again.
// Stepping (a foot track): the support polygon is each frame's (double
// support: the hull of both soles at their footprints; single support: the
// stance sole), its margin target that polygon's share; the margins are
// reported as the worst frame's excess over its target plus
// zmp_margin_target_m (the stand's), so `reached` means the same. The error
// e is then the ZMP's distance to a reference (21c) that moves onto each
// stance sole before its lift-off (not only the excess), weighed by the
// floor's load (21g); the cart-table's correction is the COM's, made by the
// pelvis shift G^-1 dc with G the COM's sensitivity to the pelvis (21f); the
// pelvis shift allowed grows by what the steps ask (21d), and hops are
// softened (21e).
BalanceFilterResult balance_filter(const RobotModel& robot, JointTrajectory& trajectory,
                                   const BalanceFilterOptions& options, const FootTrack* steps = nullptr);

}  // namespace retarget
