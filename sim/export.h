// Export of checked trajectories for hardware: what leaves ginga is exactly
// what was checked (the report's pass and hashes are verified), resampled
// to the controller's rate, its limits verified again with the hardware
// margins, in formats deployment pipelines read, with a metadata sidecar.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "retarget/hardware.h"
#include "retarget/trajectory_io.h"
#include "sim/sim.h"

namespace sim {

// What export needs from a check report (ginga-check-report v1).
// The controller a report certified (what the check simulated).
struct CertifiedController {
  double rate_hz = 0;
  int latency_periods = 0;
  bool feedforward = false;
  std::string command;  // retarget::command_kind_name
};

// Read as written; export decides (validation_problem) from what was
// measured, not from the report's own word.
struct CheckReportSummary {
  std::string path;
  bool pass = false;       // as the report says
  bool digest_ok = false;  // the report is as ginga wrote it
  std::string kind;        // robust, dynamic (one nominal rollout) or kinematic
  int rollouts = 0;        // robust: how many
  std::vector<std::string>
      inconsistent;  // checks (or "pass") whose verdict does not follow from value, bound and threshold
  std::string robot_sha256, trajectory_sha256, scene, scene_sha256, job;
  // The hardware.yaml the check used ("": none); false for a report that does not say.
  bool hardware_recorded = false;
  std::string hardware_file, hardware_sha256;
  CertifiedController controller;
  double simulated_s = 0;
  std::vector<std::string> failed;  // checks whose value is past the threshold
  std::vector<PdGain> gains;
};
CheckReportSummary read_check_report(const std::string& path);

// The fewest robust rollouts export accepts (the check's default).
inline constexpr int kMinExportRollouts = 16;

// Why the report does not validate this trajectory on this robot and scene
// (empty: it does): edited, inconsistent, kinematic only, a failed check,
// or a trajectory, robot or scene (any file it includes) that changed.
std::string validation_problem(const CheckReportSummary& report, const retarget::TrajectoryFile& trajectory);
// Why the hardware limits export is held to (as read: their path, empty for
// the defaults, and the digest of the bytes read) are not the ones the check
// used (empty: they are): another hardware.yaml, the same one changed since,
// or a report that records none.
std::string hardware_problem(const CheckReportSummary& report, const retarget::HardwareLimits& limits);

enum class ExportFormat { ginga_csv, unitree_csv, npz, ros_yaml, ros_json };
// Unitree CSV and NPZ carry positions only; the others velocities and torques too.
bool position_only(ExportFormat format);
// Why the report's controller is not the one this format drives (empty: it is).
std::string controller_problem(const CheckReportSummary& report, ExportFormat format);
std::optional<ExportFormat> parse_export_format(
    const std::string& name);  // ginga-csv unitree-csv npz ros-yaml ros-json

// The trajectory on the hardware's time grid: qpos splined per coordinate
// (exact at the source's samples; quaternions renormalised), velocities
// and accelerations re-derived, feed-forward torques splined; the
// actuated joints in actuator order.
struct HardwareTrajectory {
  double rate_hz = 0;
  int frames = 0, nq = 0;
  std::vector<std::string> joint_names;                            // actuator order
  std::vector<double> time;                                        // s, from the dance's start
  std::vector<double> qpos;                                        // frames * nq (the floating base included)
  std::vector<double> joint_pos, joint_vel, joint_acc, joint_tau;  // frames * joints
};
HardwareTrajectory resample_for_hardware(const mjModel* m, const retarget::TrajectoryFile& t, double rate_hz);

// The data finite with a continuous floating base; position within range
// minus the margin, velocity within the share of the
// limit, feed-forward torque within the share of the torque limit; every
// violation named (first frame, joint, value, limit). Empty: within.
std::vector<std::string> verify_hardware_limits(const mjModel* m, const HardwareTrajectory& h,
                                                const retarget::HardwareLimits& limits);

struct ExportMetadata {
  bool validated = true;
  std::string unvalidated_reason;
  std::string ginga_version, robot_file, robot_sha256, trajectory_sha256, report_path;
  uint64_t seed = 0;
  std::vector<double> beat_times;
  double tempo_bpm = 0;
  retarget::HardwareLimits limits;
  std::vector<PdGain> gains;
  CertifiedController controller;
  std::vector<std::string> failed_checks;
  std::vector<std::string> body_names;  // npz body order
};

// The exported bytes of each format, and the JSON sidecar (`FILE.meta.json`)
// with the data's checksum. Quaternion order and body order are stated in
// every file or its sidecar.
std::string format_export(const mjModel* m, const HardwareTrajectory& h, ExportFormat format, ExportMetadata& meta,
                          bool with_velocity, bool with_torque);
std::string format_export_metadata(const ExportMetadata& meta, const HardwareTrajectory& h, ExportFormat format,
                                   const std::string& data_sha256);

// Reads ginga's own CSV export back (the round trip).
HardwareTrajectory read_ginga_csv(const std::string& path);

}  // namespace sim
