// Steps (docs/method.md s.8.4): a dance in which the dancer moves a foot
// danced by the robot with steps. From the dancer's feet over the key-poses
// a contact schedule: per foot its stances (the foot low, its contact point
// within a small radius) and the swings between them, a long one cut where
// there is room (cap_swings), never both feet in the air, each stance's
// footprint where the dance puts it, kept within the robot's reach and
// beside the other foot. Free functions over plain data (axes: x forward,
// y left, z up).
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <string>
#include <vector>

namespace retarget {

// A foot flat on the floor: its ankle's place and its yaw about z (from
// the foot's yaw in the stand pose).
struct Footprint {
  Eigen::Vector2d at = Eigen::Vector2d::Zero();
  double yaw_rad = 0;
};

// One of the dancer's feet at one key-pose (scaled to the robot).
struct FootSample {
  Eigen::Vector3d ankle = Eigen::Vector3d::Zero(), toe = Eigen::Vector3d::Zero();
};

// A foot on the floor from start_s to end_s (key-pose times).
struct Stance {
  double start_s = 0, end_s = 0;
  Footprint footprint;
};

// Per foot (left, right) its stances in time order, the first from the
// dance's start, the last to its end; between two stances a swing.
struct ContactSchedule {
  std::array<std::vector<Stance>, 2> feet;
  int steps() const { return static_cast<int>(feet[0].size() + feet[1].size()) - 2; }
};

// Thresholds in metres and seconds (the defaults suit a leg of 1 m: the
// caller scales them to the robot's leg).
struct StepOptions {
  // Foot height (its lowest point above the lower foot's): a stance begins
  // below low_on_m and ends above low_off_m (hysteresis).
  double low_on_m = 0.06, low_off_m = 0.12;
  // A stance ends when the foot's contact point (of ankle and toe the one
  // that moved less) is this far from where it was when it came down.
  double still_radius_m = 0.1;
  double min_stance_s = 0.25;   // about half a beat: shorter touches are danced in the air
  double min_swing_s = 0.3;     // a swing the robot can make (and the check sees as a step)
  double max_swing_s = 0.8;     // about 1.6 beats: a longer swing is cut into a stance where the foot is lowest
  double min_lateral_m = 0.12;  // a foot's ankle at least this far beside the other's (no crossing)
  double max_stride_m = 0.7;    // ankle to ankle at most this far (the robot's reach)
  double max_splay_rad = 0.5;   // one foot turned from the other at most this much (the hips' yaw)
  // Passes that resolve overlapping swings by moving lift-off and landing;
  // what overlaps after them is resolved by keeping a foot down.
  int overlap_passes = 10000;
  // The robot's feet where it stands, each foot's first footprint: a foot
  // down at the start moves from it as the dancer's foot moves; a foot
  // first down later keeps its place beside those (docs/method.md s.8.4,
  // Footprints).
  std::array<Footprint, 2> stand;
};

// times: key-pose times; feet[side][i]: the dancer's foot at times[i].
ContactSchedule contact_schedule(const std::vector<double>& times, const std::array<std::vector<FootSample>, 2>& feet,
                                 const StepOptions& options);

// Empty when the schedule keeps what contact_schedule promises (which
// throws tga::InternalError when it does not): per foot at least one stance,
// the first from start_s, the last to end_s, in time order; never both feet
// in the air. Else what is wrong, in words.
std::string schedule_problem(const ContactSchedule& schedule, double start_s, double end_s);

// The quintic smooth step of u clamped to [0, 1]: 0 to 1 with zero
// velocity and acceleration at both ends (swings, fades, ZMP transfers).
inline double smooth_step(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}

// A foot's pose at a time: in a stance its footprint, on the floor; in a
// swing from footprint to footprint (quintic smooth step: zero velocity at
// lift-off and touch-down), yaw interpolated, lifted by a bump of height
// lift_m (64 u^3 (1 - u)^3: zero velocity at both ends too).
struct FootPose {
  Footprint footprint;
  double lift_m = 0;
  bool stance = true;
};
FootPose foot_pose(const std::vector<Stance>& stances, double t, double lift_m);

}  // namespace retarget
