// The ginga subcommands: each registers its options on the app and runs
// through the libraries. Exit codes: 0 ok, 1 a check failed, 2 usage or
// input error.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <optional>

#include "retarget/pipeline.h"
#include "retarget/trajectory_io.h"
#include "sim/robustness.h"
#include "sim/sim.h"
#include "tga/enum_names.h"
#include "tga/experiment.h"
#include "tga/output.h"
#include "tga/tga.h"
#include "tools/app/job_run.h"

namespace ginga_cli {

inline constexpr int kExitOk = 0, kExitCheckFailed = 1, kExitUsage = 2, kExitInternal = 3;

// The selected subcommand's action; returns the exit code.
using Action = std::function<int()>;

void add_motion_commands(CLI::App& app, Action& action);    // info, convert, reference
void add_tga_commands(CLI::App& app, Action& action);       // beats, analyze
void add_synth_commands(CLI::App& app, Action& action);     // synth, eval, experiment
void add_retarget_commands(CLI::App& app, Action& action);  // retarget
void add_check_command(CLI::App& app, Action& action);      // check
void add_sweep_command(CLI::App& app, Action& action);      // sweep
void add_export_command(CLI::App& app, Action& action);     // export
void add_view_command(CLI::App& app, Action& action);       // view
void add_render_command(CLI::App& app, Action& action);     // render
void add_demo_command(CLI::App& app, Action& action);       // demo
void add_bench_command(CLI::App& app, Action& action);      // bench io, bench analysis
void add_robot_commands(CLI::App& app, Action& action);     // robot inspect, robot map
void add_dance_command(CLI::App& app, Action& action);      // dance

// The built-in robots' folder: models/ of the source tree (the demo and
// the viewer run from a checkout); the GINGA_MODELS_DIR environment
// variable overrides it.
std::string models_dir();
std::string scenes_dir();  // scenes/ beside it

// Reports shared by several commands.
void print_import_summary(const tga::ImportedMotion& m, bool show_map);
void print_model_summary(const tga::TgaModel& model);
// The experiment with its table and figures written to dir (also run by the demo).
int run_experiment_command(const tga::Recording& tga20, const tga::BeatList& beats, int beats_per_bar,
                           const tga::ExperimentSpec& spec, const std::string& dir);
// Retargeting a model onto a robot (ginga retarget, check, and the demo).
using ginga_app::request_of_job;
using retarget::retarget_dance;
using retarget::RetargetRequest;
using retarget::RetargetRun;
void print_retarget_summary(const RetargetRun& run);
void print_check_report(const std::string& label, const sim::CheckReport& report);
void print_amplitude_kept(const retarget::TrajectoryFile& f);  // the amplitude: line
// A value for people: m as mm, share as %, "undefined" where not finite.
std::string quantity(double value, const std::string& unit);
// The robust check with a progress bar; the worst of the rollouts.
sim::CheckReport robust_check_with_progress(const mjModel* scene, const retarget::TrajectoryFile& trajectory,
                                            const sim::SimOptions& options, const sim::RobustnessOptions& robustness);
void write_trajectory(const RetargetRun& run, const std::string& json_path);

// Export of a checked trajectory (ginga export, and the demo).
struct ExportRequest {
  std::string trajectory, report, output, limits, format = "ginga-csv";
  double rate_hz = 0;  // 0: the hardware's control rate
  bool velocity = true, torque = true, force = false, overwrite = false;
};
int run_export(const ExportRequest& request);

// A trajectory on its scene, with its song (empty: none; the trajectory's
// clock is the song's): a video (ginga render), or the window (ginga view).
struct VideoRequest {
  std::string trajectory, scene, song, output;
  int width = 1280, height = 720;
  bool overwrite = false;
};
int render_video(const VideoRequest& request);
int view_window(const std::string& trajectory, const std::string& scene, const std::string& song);

// A number option that must lie in [lo, hi], its default shown in --help.
template <class T, class Bound>
CLI::Option* add_ranged_option(CLI::App* cmd, const std::string& flags, T& value, const std::string& description,
                               Bound lo, Bound hi) {
  return cmd->add_option(flags, value, description)->capture_default_str()->check(CLI::Range(lo, hi));
}

// An enum option taking its names only (CLI11's transformers also accept
// the enum's numbers, "--mode 1"); the default is shown by name. `names`
// is a table with static storage.
template <class E, size_t N>
CLI::Option* add_enum_option(CLI::App* cmd, const std::string& flags, E& out, const tga::EnumNames<E, N>& names,
                             const std::string& description) {
  return cmd
      ->add_option_function<std::string>(
          flags,
          [&out, &names, flags](const std::string& name) {
            const auto value = names.parse(name);
            if (!value) throw CLI::ValidationError(flags, name + " not in {" + names.list() + "}");
            out = *value;
          },
          description)
      ->check(CLI::IsMember(names.names()))
      ->default_str(names.name(out));
}

// --overwrite on a command that writes files: existing outputs are
// refused (exit 2) unless it is given (tga::require_writable_output).
inline void add_overwrite_flag(CLI::App* cmd, bool& overwrite) {
  cmd->add_flag("--overwrite", overwrite,
                "Replace existing output files (without it an existing output is refused, exit 2)");
}

// A recording as CSV or BVH (TGA-20 only), by the file's extension.
void write_motion(const tga::Recording& rec, const std::string& path, bool tga20 = true);

}  // namespace ginga_cli
