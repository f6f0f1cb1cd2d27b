// export: a checked trajectory for a robot controller, refused unless the
// check report is a pass for this very trajectory and robot.
#include <cstdio>
#include <filesystem>

#include "sim/export.h"
#include "tga/output.h"
#include "tools/commands.h"

namespace ginga_cli {

namespace fs = std::filesystem;

namespace {

// The hardware limits the export is held to: --limits, else hardware.yaml
// beside the robot, else the defaults.
retarget::HardwareLimits export_limits(const ExportRequest& q, const retarget::TrajectoryFile& t) {
  const std::optional<retarget::HardwareLimits> beside =
      q.limits.empty() ? retarget::hardware_limits_beside(t.robot_path, t.map_path)
                       : retarget::load_hardware_limits(q.limits);
  return beside.value_or(retarget::HardwareLimits{});
}

// The sidecar's provenance: the robot, the trajectory, its report and beats.
void describe_source(const ExportRequest& q, const retarget::TrajectoryFile& t, const sim::CheckReportSummary& report,
                     const retarget::HardwareLimits& limits, sim::ExportMetadata& meta) {
  meta.ginga_version = GINGA_VERSION;
  meta.robot_file = t.robot_path, meta.robot_sha256 = t.robot_sha256;
  meta.trajectory_sha256 = retarget::trajectory_digest(t);
  meta.report_path = q.report;
  meta.failed_checks = report.failed;
  meta.seed = t.seed;
  meta.beat_times = t.beat_times;
  if (t.beat_times.size() > 1)
    meta.tempo_bpm = 60.0 * static_cast<double>(t.beat_times.size() - 1) / (t.beat_times.back() - t.beat_times.front());
  meta.limits = limits;
  meta.gains = report.gains;
  meta.controller = report.controller;
}

// The hardware limits the resampled trajectory violates, printed; false
// (refused) unless --force, which marks the export UNVALIDATED.
bool within_limits_or_forced(const ExportRequest& q, const std::vector<std::string>& violations, double rate,
                             const retarget::HardwareLimits& limits, sim::ExportMetadata& meta) {
  if (violations.empty()) return true;
  for (const auto& v : violations) std::fprintf(stderr, "  limit: %s\n", v.c_str());
  if (!q.force) {
    std::fprintf(stderr,
                 "ginga: export refused: %zu hardware limits violated at %.0f Hz (margins from %s); nothing written\n",
                 violations.size(), rate, limits.path.empty() ? "defaults" : limits.path.c_str());
    return false;
  }
  meta.validated = false;
  meta.unvalidated_reason +=
      (meta.unvalidated_reason.empty() ? "" : "; ") + std::to_string(violations.size()) + " hardware limits violated";
  return true;
}

}  // namespace

int run_export(const ExportRequest& q) {
  const retarget::TrajectoryFile t = sim::read_trajectory_json(q.trajectory);
  const sim::CheckReportSummary report = sim::read_check_report(q.report);
  const auto format = sim::parse_export_format(q.format);
  if (!format) throw tga::InputError(q.format, 0, "unknown format (ginga-csv, unitree-csv, npz, ros-yaml, ros-json)");
  sim::ExportMetadata meta;
  const retarget::HardwareLimits limits = export_limits(q, t);
  std::string problem = sim::validation_problem(report, t);
  if (problem.empty()) problem = sim::controller_problem(report, *format);
  if (problem.empty()) problem = sim::hardware_problem(report, limits);
  if (!problem.empty()) {
    if (!q.force) {
      std::fprintf(stderr, "ginga: export refused: %s; nothing written (--force writes it marked UNVALIDATED)\n",
                   problem.c_str());
      return kExitCheckFailed;
    }
    meta.validated = false, meta.unvalidated_reason = problem;
  }
  tga::require_writable_output(q.output, q.overwrite);
  tga::require_writable_output(q.output + ".meta.json", q.overwrite);
  const retarget::ModelPtr m = retarget::load_model(t.robot_path);
  const double rate = q.rate_hz > 0 ? q.rate_hz : limits.control_rate_hz;
  if (rate < 25 || rate > 1000)
    throw tga::InputError(q.output, 0, "export rate " + std::to_string(rate) + " Hz: expected 25-1000 Hz");
  const sim::HardwareTrajectory h = sim::resample_for_hardware(m.get(), t, rate);
  if (!within_limits_or_forced(q, sim::verify_hardware_limits(m.get(), h, limits), rate, limits, meta))
    return kExitCheckFailed;
  describe_source(q, t, report, limits, meta);
  const std::string data = sim::format_export(m.get(), h, *format, meta, q.velocity, q.torque);
  const std::string sha = retarget::sha256_hex(data);
  // Data and sidecar together: the sidecar renamed first, so a kill never leaves data without it.
  tga::write_files_atomic(
      {{q.output + ".meta.json", sim::format_export_metadata(meta, h, *format, sha)}, {q.output, data}});
  std::printf(
      "export: %s, %d frames at %.0f Hz, %zu joints%s\n-> %s (sha256 %.16s...), %s.meta.json\n", q.format.c_str(),
      h.frames, rate, h.joint_names.size(),
      (meta.validated ? ", validated by " + q.report : " UNVALIDATED (" + meta.unvalidated_reason + ")").c_str(),
      q.output.c_str(), sha.c_str(), q.output.c_str());
  return kExitOk;
}

void add_export_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "export", "Write a checked trajectory for a robot controller (refused unless its check report passed)");
  auto q = std::make_shared<ExportRequest>();
  cmd->add_option("TRAJECTORY", q->trajectory, "Trajectory (.json) from ginga retarget")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--report", q->report, "Check report (.json) of this trajectory from ginga check")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--rate", q->rate_hz, "Output rate, 25-1000 Hz (default: hardware.yaml's control rate)")
      ->check(CLI::Range(25.0, 1000.0));
  cmd->add_option("--format", q->format,
                  "ginga-csv, unitree-csv (LAFAN1-style), npz (BeyondMimic-style), ros-yaml, ros-json")
      ->capture_default_str()
      ->check(CLI::IsMember({"ginga-csv", "unitree-csv", "npz", "ros-yaml", "ros-json"}));
  cmd->add_option("--limits", q->limits, "Hardware limits (default: hardware.yaml beside the robot)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-velocity{false}", q->velocity, "ginga-csv: no velocity columns");
  cmd->add_flag("--no-torque{false}", q->torque, "ginga-csv: no feed-forward torque columns");
  cmd->add_flag("--force", q->force, "Write even without a passing report or within limits, marked UNVALIDATED");
  cmd->add_flag("--overwrite", q->overwrite, "Replace an existing output file");
  cmd->add_option("-o,--output", q->output, "Output file (its metadata goes to FILE.meta.json)")->required();
  cmd->callback([=, &action] { action = [=] { return run_export(*q); }; });
}

}  // namespace ginga_cli
