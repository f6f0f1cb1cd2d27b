// check: the balance / self-collision certificate of a trajectory.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "retarget/model_files.h"
#include "sim/robustness.h"
#include "sim/sim.h"
#include "tools/app/input_kind.h"
#include "tools/app/job_run.h"
#include "tools/commands.h"
#include "tools/progress.h"

namespace ginga_cli {

std::string quantity(double v, const std::string& unit) {
  if (!std::isfinite(v)) return "undefined";
  char buf[48];
  if (unit == "m")
    std::snprintf(buf, sizeof buf, "%.1f mm", 1000 * v);
  else if (unit == "share")
    std::snprintf(buf, sizeof buf, "%.0f %%", 100 * v);
  else if (unit == "count")
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.3g %s", v, unit.c_str());
  return buf;
}

sim::CheckReport robust_check_with_progress(const mjModel* scene, const retarget::TrajectoryFile& t,
                                            const sim::SimOptions& o, const sim::RobustnessOptions& ro) {
  Progress progress("check", ro.rollouts, " rollouts");
  const sim::RobustReport robust = sim::robust_check(scene, t, o, ro, [&](int done, int) { progress.update(done); });
  progress.finish();
  return robust.worst;
}

namespace {

// When a failing check first failed, at ms precision; "undefined" where the
// check has no such time (negative or NaN: a whole-run check).
std::string first_failure_text(const sim::Check& c) {
  if (c.pass) return "";
  if (!(c.first_failure_s >= 0)) return ", first failure time undefined";
  char buf[48];
  std::snprintf(buf, sizeof buf, ", first at %.3f s", c.first_failure_s);
  return buf;
}

}  // namespace

void print_check_report(const std::string& label, const sim::CheckReport& r) {
  std::printf("%s: %s after %.2f simulated s%s\n", label.c_str(), r.pass ? "PASS" : "FAIL", r.simulated_s,
              r.kind == sim::CheckKind::kinematic ? " (kinematic: proves no balance)"
              : r.feedforward                     ? " (PD + inverse-dynamics feed-forward)"
                                                  : " (PD only)");
  if (r.kind != sim::CheckKind::kinematic)
    std::printf("  controller: %.0f Hz, latency %d periods, %s commands\n", r.control_rate_hz, r.latency_periods,
                retarget::command_kind_name(r.command));
  for (const auto& c : r.checks)
    std::printf("  %-24s %s  %s (%s %s)%s%s\n", c.name.c_str(), c.pass ? "pass" : "FAIL",
                quantity(c.value, c.unit).c_str(), sim::bound_name(c.bound), quantity(c.threshold, c.unit).c_str(),
                first_failure_text(c).c_str(), c.detail.empty() ? "" : (": " + c.detail).c_str());
  if (r.kind != sim::CheckKind::kinematic)
    std::printf(
        "  centre of pressure >= %s inside the feet, COM >= %s (%.2f s outside); peak torque %.0f %% of the limit\n",
        quantity(r.min_cop_margin_m, "m").c_str(), quantity(r.min_com_margin_m, "m").c_str(), r.com_outside_s,
        100 * r.peak_torque_share);
  if (!r.designed_overlaps.empty())
    std::printf("  designed overlaps (touching in the rest/stand poses, not failed): %s\n",
                r.designed_overlaps.c_str());
  if (r.self_collision_detection_copy)
    std::printf("  self-collision checked on a detection copy: the scene switches some robot pairs off\n");
}

namespace {

struct CheckRequest {
  std::string input, scene, report;
  sim::SimOptions options;
  sim::RobustnessOptions robustness;
  bool kinematic = false, nominal = false, no_feedforward = false, overwrite = false;
  std::string command;  // "", full or position: over hardware.yaml's
};

// The trajectory, its scene and the check's options: from a job
// (retargeted first, with the job's physics, gains and control rate unless
// given here) or a trajectory file with --robot.
struct CheckInput {
  retarget::TrajectoryFile trajectory;
  retarget::ModelPtr scene;
  std::string scene_path, scene_sha256, job;  // the digest as the scene was loaded
  sim::SimOptions options;
};

CheckInput load_check_input(const CheckRequest& q) {
  CheckInput in;
  in.scene_path = q.scene;
  const ginga_app::InputKind kind = ginga_app::kind_of_input(q.input);
  if (kind != ginga_app::InputKind::job && kind != ginga_app::InputKind::trajectory)
    throw tga::InputError(q.input, 0,
                          std::string("a ") + ginga_app::name_of(kind) + ", not a job or a trajectory to check");
  if (kind == ginga_app::InputKind::job) {
    ginga_app::Job job = ginga_app::load_job(q.input);
    if (!in.scene_path.empty()) job.scene = in.scene_path;
    in.scene_path = job.scene, in.job = q.input;
    in.scene = ginga_app::load_scene(job, &in.scene_sha256);
    in.options = ginga_app::options_of_job(job);
    in.trajectory = retarget_dance(request_of_job(job)).file;
  } else {
    if (in.scene_path.empty()) throw CLI::ValidationError("--robot", "give the scene holding the robot");
    in.trajectory = sim::read_trajectory_json(q.input);
    in.scene = retarget::load_model_with_digest(in.scene_path, in.scene_sha256);
    in.options = sim::options_for_robot(in.trajectory.robot_path, in.trajectory.map_path);
  }
  // The command line over the job's and the robot's.
  if (q.options.control_rate_hz != sim::SimOptions{}.control_rate_hz)
    in.options.control_rate_hz = q.options.control_rate_hz;
  in.options.settle_s = q.options.settle_s;
  if (q.no_feedforward) in.options.feedforward = false;
  if (!q.command.empty())
    in.options.command = q.command == "position" ? retarget::CommandKind::position_only : retarget::CommandKind::full;
  return in;
}

sim::CheckReport run_check(const CheckRequest& q, const CheckInput& in) {
  if (q.kinematic) return sim::kinematic_check(in.scene.get(), in.trajectory, in.options);
  if (q.nominal) return sim::track_and_check(in.scene.get(), in.trajectory, in.options);
  return robust_check_with_progress(in.scene.get(), in.trajectory, in.options, q.robustness);
}

void print_rollouts(const sim::CheckReport& r) {
  for (const auto& ro : r.rollouts)
    if (!ro.pass) std::printf("  rollout %2d FAIL (%s): %s\n", ro.index, ro.perturbation.c_str(), ro.failed.c_str());
  if (!r.rollouts.empty())
    std::printf("  robust: %zu rollouts (seed %llu), worst value of each check shown\n", r.rollouts.size(),
                static_cast<unsigned long long>(r.robustness_seed));
}

}  // namespace

void add_check_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("check",
                                 "Track a trajectory with PD control in MuJoCo over perturbed rollouts; check balance, "
                                 "contacts, limits (exit 1 on failure)");
  auto q = std::make_shared<CheckRequest>();
  cmd->add_option("INPUT", q->input,
                  "Trajectory (.json) from ginga retarget, or a job (.yaml, scenes/*.yaml) retargeted first")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--robot", q->scene, "Scene MJCF holding the robot (default for a job: its scene)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--kinematic-only", q->kinematic,
                "No dynamics: replay the reference, check limits, self-collision and floor contact");
  cmd->add_flag("--nominal", q->nominal, "One unperturbed rollout (export needs the robust check)");
  add_ranged_option(cmd, "--rollouts", q->robustness.rollouts, "Robust check: rollouts, the first nominal", 1, 1000);
  cmd->add_option("--seed", q->robustness.seed, "Robust check: seed of the perturbations")->capture_default_str();
  add_ranged_option(cmd, "--threads", q->robustness.threads, "Robust check: threads (0: all cores)", 0, 256);
  cmd->add_flag("--no-feedforward", q->no_feedforward,
                "PD feedback only: ignore the trajectory's inverse-dynamics torques");
  cmd->add_option("--command", q->command, "What the controller is sent (default: hardware.yaml's controller.command)")
      ->check(CLI::IsMember({"full", "position"}));
  cmd->add_option("--report", q->report, "Write the JSON report here");
  add_overwrite_flag(cmd, q->overwrite);  // the report
  add_ranged_option(cmd, "--control-rate", q->options.control_rate_hz, "Control rate (Hz), zero-order hold", 10.0,
                    5000.0);
  add_ranged_option(cmd, "--settle", q->options.settle_s, "Seconds holding the first pose before the dance", 0.0, 10.0);
  cmd->callback([=, &action] {
    action = [=] {
      if (!q->report.empty()) tga::require_writable_output(q->report, q->overwrite);
      const CheckInput in = load_check_input(*q);
      sim::CheckReport r = run_check(*q, in);
      r.job = in.job, r.scene_sha256 = in.scene_sha256;
      print_check_report(q->input, r);
      print_amplitude_kept(in.trajectory);
      print_rollouts(r);
      if (!q->report.empty())
        tga::write_file_atomic(q->report, sim::format_report_json(r, in.trajectory, in.scene_path));
      return r.pass ? kExitOk : kExitCheckFailed;
    };
  });
}

}  // namespace ginga_cli
