// Simulation (MuJoCo): a trajectory tracked by the PD controller the
// hardware runs, and the checks that certify it before a robot dances it
// (docs/method.md s.9).
// One mjModel (the scene) is shared; each run owns its mjData.
#pragma once
#include <cmath>
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "retarget/hardware.h"
#include "retarget/retarget.h"
#include "retarget/trajectory_io.h"

namespace sim {

using retarget::Vec3;

struct CheckThresholds {
  double min_root_height_share = 0.6;  // fall: root below this share of its starting height
  double max_torso_tilt_rad = 0.7;     // fall: pelvis tilt from upright
  double max_foot_slip_m = 0.01;       // feet: a flat foot's drift, added up over the dance
  double max_penetration_m = 0.005;    // feet: depth into the floor
  double min_cop_margin_m = 0.002;  // balance: centre of pressure this close to the support's edge = a foot tipping ...
  double max_tipping_s = 0.1;       // ... for longer than this (without a break); also no foot on the floor
  double min_com_margin_m = -0.005;         // balance: COM projection vs the support polygon ...
  double max_outside_s = 0.3;               // ... outside for longer than this (without a break)
  double max_base_position_error_m = 0.05;  // the simulated floating base against the reference's
  double max_base_orientation_error_rad = 0.25;
  double max_reference_airborne_s = 0.1;  // the reference's lowest point off the floor (by the tolerance) this long
  double reference_floor_tolerance_m = 0.01;
  double max_joint_excess_rad = 0.02;  // beyond the joint range
  double max_saturation_s = 0.2;  // an actuator held at its torque limit (or past its torque-speed envelope) this long
  double max_tracking_rms_rad = 0.15;  // per joint
  double max_beat_lag_s = 0.05;        // the robot's key-poses against the beat grid
};

struct PdGain {
  std::string name;       // the actuator's
  double kp = 0, kd = 0;  // N m / rad, N m s / rad
  bool stance = false;    // raised above gravity's toppling stiffness: the joint carries the robot
  bool from_job = false;
};

// What a robustness rollout does to the controller and the run (the
// model's own perturbations are applied to a copy of the scene).
struct Disturbance {
  double kp_scale = 1, kd_scale = 1;  // the PD gains (motor actuators; servos are scaled in the model copy)
  int extra_latency_periods = 0;
  double position_noise_rad = 0, velocity_noise_rad_s = 0;  // Gaussian, on what the controller measures
  uint64_t noise_seed = 0;
  double push_at_s = -1;  // dance time; < 0: no push
  double push_duration_s = 0.1;
  double push_force_n[3] = {0, 0, 0};  // on the floating base
};

struct SimOptions {
  double control_rate_hz = 500;     // zero-order hold between control updates
  double settle_s = 0.5;            // hold the first pose before the dance starts
  double natural_frequency_hz = 8;  // default PD gains (motor actuators): kp = I w^2, kd = 2 zeta I w
  double damping_ratio = 1.0;
  // Stance joints (a standing foot below them) are at least this many times
  // stiffer than gravity's toppling stiffness of what they carry.
  double stance_stiffness_factor = 3.0;
  std::optional<retarget::HardwareLimits> hardware;  // velocity (and torque) limits checked; hardware.yaml
  std::map<std::string, PdGain> gains;               // per joint or actuator name (a job's `gains:`), over the defaults
  bool feedforward = true;  // add the trajectory's inverse-dynamics torques (tau_ff) when it has them
  retarget::CommandKind command = retarget::CommandKind::full;  // what the hardware's controller is sent
  int latency_periods = 0;  // commands applied this many control periods after the state they were computed from
  // The default gains stay stable up to this latency (the robust check's
  // worst: the hardware's latency plus 2 periods).
  int design_latency_periods = 2;
  Disturbance disturbance;  // a robustness rollout's (none by default)
  CheckThresholds thresholds;
};

// The hardware's controller from hardware.yaml over the defaults: latency
// (and the latency the default gains are designed for), feed-forward,
// command kind. The control rate stays the job's or the command line's.
void apply_controller(const retarget::HardwareLimits& hardware, SimOptions& options);
// The check's options for a robot file: its hardware.yaml (limits and
// controller; beside the robot or its map), when it has one, over the defaults.
SimOptions options_for_robot(const std::string& robot_path, const std::string& map_path = "");

// One certified quantity: the check passes when its value is within its
// threshold, read one way for every check (at most / at least), so a
// report's verdict can be recomputed from its values.
enum class Bound { at_most, at_least };
struct Check {
  Check() = default;
  // The starting value is the best one: 0 for at most, +inf for at least.
  Check(std::string name_, Bound bound_, double threshold_, std::string unit_)
      : name(std::move(name_)),
        bound(bound_),
        threshold(threshold_),
        unit(std::move(unit_)),
        value(bound_ == Bound::at_most ? 0 : INFINITY) {}
  std::string name;
  Bound bound = Bound::at_most;
  double threshold = 0;
  std::string unit;             // m, s, rad, share, count
  double value = 0;             // the worst over the run
  bool pass = true;             // set by finish()
  double first_failure_s = -1;  // when the value first passed the threshold
  std::string detail;           // bodies, joints, reasons
  bool within(double v) const { return bound == Bound::at_most ? v <= threshold : v >= threshold; }
  // Worsens the value to v (at time t, with why) if v is worse.
  void observe(double v, double t, const std::string& why = "");
  void observe(double v, double t, const char* why) {
    observe(v, t, [why] { return std::string(why); });
  }
  // The same with why() made only when it is kept (the first failure): the
  // checks run every control period, their messages almost never.
  template <class Why>
  requires std::is_invocable_r_v<std::string, Why>
  void observe(double v, double t, Why&& why) {
    if (bound == Bound::at_most ? v > value : v < value) {
      value = v;
      if (!within(v) && first_failure_s < 0) first_failure_s = t, detail = why();
    }
  }
  void finish() { pass = !std::isnan(value) && within(value); }
};

struct JointTracking {
  std::string actuator;
  double rms_rad = 0, max_rad = 0;
};

enum class CheckKind {
  robust,
  dynamic,
  kinematic
};  // robust: perturbed rollouts (robustness.h); dynamic: one nominal run

// One rollout of a robust check.
struct RolloutSummary {
  int index = 0;
  std::string perturbation;
  bool pass = true;
  std::string failed;  // the checks it failed
};

struct CheckReport {
  static constexpr int kSchemaVersion = 2;
  std::string job;  // the job file, when the run came from one
  CheckKind kind = CheckKind::dynamic;
  bool pass = true;
  double simulated_s = 0;
  std::vector<Check> checks;
  bool feedforward = false;
  double control_rate_hz = 0;  // the controller simulated
  int latency_periods = 0;
  retarget::CommandKind command = retarget::CommandKind::full;
  bool self_collision_detection_copy = false;  // the scene switches some robot pairs off: checked on a copy
  std::string designed_overlaps;               // body pairs touching in the rest / stand poses (not failed)
  // Over the dance; NaN where undefined (no foot ever on the floor).
  double min_cop_margin_m = NAN, min_com_margin_m = NAN, com_outside_s = 0, tipping_s = 0, max_penetration_m = 0;
  double peak_torque_share = 0, time_at_torque_limit_s = 0;
  std::vector<JointTracking> joints;
  std::vector<PdGain> gains;  // what the motor actuators ran with
  CheckThresholds thresholds;
  std::vector<RolloutSummary> rollouts;  // robust: every rollout, the nominal first
  uint64_t robustness_seed = 0;
  // The hardware.yaml the check held the robot to (empty: none, the
  // defaults) and its SHA-256 when the check read it: export refuses other limits.
  std::string hardware_file, hardware_sha256;
  // The scene's digest when it was loaded (retarget::load_model_with_digest),
  // not when the report is written: a scene edited during the check differs.
  std::string scene_sha256;
};

// PD gains per actuator (docs/method.md (23)-(24); motor actuators use them; position actuators have
// their own kp): kp = I w^2, kd = 2 zeta I w with I the joint's apparent
// inertia (what a torque there moves, the rest of the robot free); a stance
// joint at least stance_stiffness_factor x gravity's toppling stiffness of
// the robot it carries (shared by the legs on the floor), critically damped
// for its own inertia; kd capped at half the stable damping of an explicit
// PD at the control rate with design_latency_periods of latency; the
// options' named gains override. `standing`: per geom, what the robot
// stands on; d: the start state.
std::vector<PdGain> pd_gains(const mjModel* m, mjData* d, const std::vector<char>& standing, double control_dt,
                             const SimOptions& options);
// kd T / I below which an explicit PD with this latency (control periods) is stable.
double max_stable_damping(int latency_periods);
// The inertia a torque at this joint meets with every other joint and the
// floating base free, 1 / (M^-1)_ii (armature included): at most the mass
// matrix diagonal (the joint's subtree with the rest locked), far less next
// to a light floating pelvis. Needs qM factorised (mj_factorM) in d.
double apparent_inertia(const mjModel* m, mjData* d, int dof);

// Tracks the trajectory in the scene (which must hold the trajectory's
// robot: same joints). motor actuators get tau = kp (q* - q) + kd (dq* - dq)
// clamped to their ctrlrange; position actuators get q*.
CheckReport track_and_check(const mjModel* scene, const retarget::TrajectoryFile& trajectory,
                            const SimOptions& options);

// The checks of the reference itself (on the floor, tilt, root height) and
// of its hardware limits: the same for every rollout of one trajectory.
struct ReferenceChecks {
  std::vector<Check> reference;
  Check hardware;
};
ReferenceChecks check_reference(const mjModel* scene, const retarget::TrajectoryFile& trajectory,
                                const SimOptions& options);
// track_and_check with the reference checks already made (robust rollouts).
CheckReport track_and_check(const mjModel* scene, const retarget::TrajectoryFile& trajectory, const SimOptions& options,
                            const ReferenceChecks& reference);

// No dynamics: replays the reference and checks joint limits, self-collision
// and non-foot floor contact along it (a fast pre-check).
CheckReport kinematic_check(const mjModel* scene, const retarget::TrajectoryFile& trajectory,
                            const SimOptions& options);

// The trajectory file written by ginga retarget.
retarget::TrajectoryFile read_trajectory_json(const std::string& path);

// The report as JSON (ginga-check-report v2): every check with its bound,
// value (null where undefined), threshold and unit; the scene named with the
// digest of all its files; the report's own digest over everything else.
std::string format_report_json(const CheckReport& report, const retarget::TrajectoryFile& trajectory,
                               const std::string& scene_path);
const char* bound_name(Bound bound);          // "at most", "at least"
const char* check_kind_name(CheckKind kind);  // "robust", "dynamic", "kinematic"
// SHA-256 of a report's JSON without its "digest" field.
std::string report_digest(const nlohmann::json& report);

}  // namespace sim
