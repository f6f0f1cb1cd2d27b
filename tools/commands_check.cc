// check: the balance / self-collision certificate of a trajectory.
#include <cstdio>
#include <filesystem>

#include "retarget/job.h"
#include "sim/sim.h"
#include "sim/sweep.h"
#include "tools/commands.h"

namespace ginga_cli {

void print_check_report(const std::string& label, const sim::BalanceReport& r) {
  std::printf("%s: %s after %.2f simulated s%s\n", label.c_str(), r.pass ? "PASS" : "FAIL", r.simulated_s,
              r.simulated_s > 0 ? (r.feedforward ? " (PD + inverse-dynamics feed-forward)" : " (PD only)") : " (kinematic)");
  for (const auto& c : r.checks)
    std::printf("  %-17s %s  value %.4g (threshold %.4g)%s%s\n", c.name.c_str(), c.pass ? "pass" : "FAIL", c.value, c.threshold,
                c.first_failure_s >= 0 ? (", first at " + std::to_string(c.first_failure_s) + " s").c_str() : "",
                c.detail.empty() ? "" : (": " + c.detail).c_str());
  if (r.simulated_s > 0)
    std::printf("  centre of pressure >= %.1f mm inside the feet, COM >= %.1f mm (%.2f s outside); peak torque %.0f %% of the limit\n",
                1000 * r.min_cop_margin_m, 1000 * r.min_com_margin_m, r.com_outside_s, 100 * r.peak_torque_share);
  if (!r.designed_overlaps.empty()) std::printf("  designed overlaps (touching in the rest/stand poses, not failed): %s\n", r.designed_overlaps.c_str());
  if (r.self_collision_detection_copy) std::printf("  self-collision checked on a detection copy: the scene switches some robot pairs off\n");
}

void add_check_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("check", "Track a trajectory with PD control in MuJoCo and check balance, contacts, limits (exit 1 on failure)");
  auto traj = std::make_shared<std::string>(), scene = std::make_shared<std::string>(), report = std::make_shared<std::string>();
  auto opt = std::make_shared<sim::SimOptions>();
  auto kinematic = std::make_shared<bool>(false);
  cmd->add_option("INPUT", *traj, "Trajectory (.json) from ginga retarget, or a job (.yaml, scenes/*.yaml) retargeted first")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--robot", *scene, "Scene MJCF holding the robot (default for a job: its scene)")->check(CLI::ExistingFile);
  cmd->add_flag("--kinematic-only", *kinematic, "No dynamics: replay the reference, check limits, self-collision and floor contact");
  auto no_ff = std::make_shared<bool>(false);
  cmd->add_flag("--no-feedforward", *no_ff, "PD feedback only: ignore the trajectory's inverse-dynamics torques");
  cmd->add_option("--report", *report, "Write the JSON report here");
  cmd->add_option("--control-rate", opt->control_rate_hz, "Control rate (Hz), zero-order hold")->capture_default_str()->check(CLI::Range(10.0, 5000.0));
  cmd->add_option("--settle", opt->settle_s, "Seconds holding the first pose before the dance")->capture_default_str()->check(CLI::Range(0.0, 10.0));
  cmd->callback([=, &action] {
    action = [=] {
      sim::SimOptions o = *opt;
      retarget::TrajectoryFile t;
      retarget::ModelPtr m;
      std::string scene_path = *scene;
      const std::string ext = std::filesystem::path(*traj).extension().string();
      if (ext == ".yaml" || ext == ".yml") {
        retarget::Job job = retarget::load_job(*traj);
        if (!scene_path.empty()) job.scene = scene_path;
        scene_path = job.scene;
        m = sim::load_scene(job);  // with the job's physics
        const double rate = o.control_rate_hz, settle = o.settle_s;
        o = sim::options_of_job(job);  // the job's gains and control rate ...
        if (rate != sim::SimOptions{}.control_rate_hz) o.control_rate_hz = rate;  // ... unless given here
        o.settle_s = settle;
        t = retarget_dance(request_of_job(job)).file;
      } else {
        if (scene_path.empty()) throw CLI::ValidationError("--robot", "give the scene holding the robot");
        t = sim::read_trajectory_json(*traj);
        m = retarget::load_model(scene_path);
        o.hardware = retarget::hardware_limits_beside(t.robot_path);
      }
      if (*no_ff) o.feedforward = false;
      sim::BalanceReport r = *kinematic ? sim::kinematic_check(m.get(), t, o) : sim::track_and_check(m.get(), t, o);
      if (ext == ".yaml" || ext == ".yml") r.job = *traj;
      print_check_report(*traj, r);
      if (!report->empty()) tga::write_file_atomic(*report, sim::format_report_json(r, t, scene_path));
      return r.pass ? kExitOk : kExitCheckFailed;
    };
  });
}

}  // namespace ginga_cli
