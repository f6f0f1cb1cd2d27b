// Simulation (MuJoCo): a trajectory tracked by the PD controller the
// hardware runs, and the checks that certify it before a robot dances it
// (docs/method.md s.9).
// One mjModel (the scene) is shared; each run owns its mjData.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "retarget/hardware.h"
#include "retarget/retarget.h"
#include "retarget/trajectory_io.h"

namespace sim {

using retarget::Vec3;

struct CheckThresholds {
  double min_root_height_share = 0.6;   // fall: root below this share of its starting height
  double max_torso_tilt_rad = 0.7;      // fall: pelvis tilt from upright
  double max_foot_slip_m = 0.01;        // feet: a flat foot's drift from where it was put down
  double max_penetration_m = 0.005;     // feet: depth into the floor
  double min_cop_margin_m = 0.002;      // balance: centre of pressure this close to the support's edge = a foot tipping ...
  double max_tipping_s = 0.1;           // ... for longer than this (without a break)
  double min_com_margin_m = -0.005;     // balance: COM projection vs the support polygon ...
  double max_outside_s = 0.3;           // ... outside for longer than this (without a break)
  double max_joint_excess_rad = 0.02;   // beyond the joint range
  double max_saturation_s = 0.2;        // an actuator held at its torque limit this long
  double max_tracking_rms_rad = 0.15;   // per joint
  double max_beat_lag_s = 0.05;         // the robot's key-poses against the beat grid
};

struct PdGain {
  std::string name;  // the actuator's
  double kp = 0, kd = 0;  // N m / rad, N m s / rad
  bool stance = false;    // raised above gravity's toppling stiffness: the joint carries the robot
  bool from_job = false;
};

struct SimOptions {
  double control_rate_hz = 500;  // zero-order hold between control updates
  double settle_s = 0.5;         // hold the first pose before the dance starts
  double natural_frequency_hz = 8;  // default PD gains (motor actuators): kp = I w^2, kd = 2 zeta I w
  double damping_ratio = 1.0;
  // Stance joints (a standing foot below them) are at least this many times
  // stiffer than gravity's toppling stiffness of what they carry.
  double stance_stiffness_factor = 3.0;
  std::optional<retarget::HardwareLimits> hardware;  // velocity (and torque) limits checked; hardware.yaml
  std::map<std::string, PdGain> gains;  // per joint or actuator name (a job's `gains:`), over the defaults
  bool feedforward = true;  // add the trajectory's inverse-dynamics torques (tau_ff) when it has them
  CheckThresholds thresholds;
};

struct Check {
  std::string name;
  bool pass = true;
  double value = 0, threshold = 0;
  double first_failure_s = -1;
  std::string detail;  // bodies, joints, reasons
};

struct JointTracking {
  std::string actuator;
  double rms_rad = 0, max_rad = 0;
};

struct BalanceReport {
  static constexpr int kSchemaVersion = 1;
  std::string job;  // the job file, when the run came from one
  bool pass = true;
  double simulated_s = 0;
  std::vector<Check> checks;
  bool feedforward = false;
  bool self_collision_detection_copy = false;  // the scene switches some robot pairs off: checked on a copy
  std::string designed_overlaps;               // body pairs touching in the rest / stand poses (not failed)
  double min_cop_margin_m = 0, min_com_margin_m = 0, com_outside_s = 0, tipping_s = 0, max_penetration_m = 0;
  double peak_torque_share = 0, time_at_torque_limit_s = 0;
  std::vector<JointTracking> joints;
  std::vector<PdGain> gains;  // what the motor actuators ran with
  CheckThresholds thresholds;
};

// PD gains per actuator (docs/method.md (23)-(24); motor actuators use them; position actuators have
// their own kp): kp = I w^2, kd = 2 zeta I w with I the reflected inertia of
// what the joint moves (mass matrix diagonal, armature included); a stance
// joint at least stance_stiffness_factor x gravity's toppling stiffness of
// the robot it carries (shared by the legs on the floor), critically damped
// for its own inertia; kd capped at I / control_dt for a stable explicit PD; the
// options' named gains override. `standing`: per geom, what the robot
// stands on; d: the start state.
std::vector<PdGain> pd_gains(const mjModel* m, mjData* d, const std::vector<char>& standing, double control_dt, const SimOptions& options);

// Tracks the trajectory in the scene (which must hold the trajectory's
// robot: same joints). motor actuators get tau = kp (q* - q) + kd (dq* - dq)
// clamped to their ctrlrange; position actuators get q*.
BalanceReport track_and_check(const mjModel* scene, const retarget::TrajectoryFile& trajectory, const SimOptions& options);

// No dynamics: replays the reference and checks joint limits, self-collision
// and non-foot floor contact along it (a fast pre-check).
BalanceReport kinematic_check(const mjModel* scene, const retarget::TrajectoryFile& trajectory, const SimOptions& options);

// The trajectory file written by ginga retarget.
retarget::TrajectoryFile read_trajectory_json(const std::string& path);

std::string format_report_json(const BalanceReport& report, const retarget::TrajectoryFile& trajectory, const std::string& scene_path);

}  // namespace sim
