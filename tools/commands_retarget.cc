// retarget.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "retarget/trajectory_io.h"
#include "tools/app/robot_choice.h"
#include "tools/commands.h"

namespace ginga_cli {

namespace fs = std::filesystem;

// The amplitude kept (docs/formats.md: per frame the asked x the ZMP
// filter's share x the torque limit's gain): its mean beside the least
// where they differ, and the ZMP filter's own share where it lowered the
// dance (the torque limit's is on its `limits:` line; follow mode and
// --no-zmp-filter have no share). A trajectory written before the figure
// existed reads it as unknown.
void print_amplitude_kept(const retarget::TrajectoryFile& f) {
  std::printf("amplitude:  asked %.2f, ", f.amplitude_asked);
  if (!std::isfinite(f.amplitude_kept)) {
    std::printf("kept unknown (the trajectory was written before ginga recorded it)\n");
    return;
  }
  std::printf("kept %.2f", f.amplitude_kept);
  if (f.amplitude_kept_mean - f.amplitude_kept >= 0.005)
    std::printf(" at the least, %.2f on average", f.amplitude_kept_mean);
  if (f.zmp.amplitude < 1)
    std::printf(" (per frame the asked x the ZMP filter's share, %.2f at the least, x the torque limit's gain)",
                f.zmp.amplitude);
  std::printf("\n");
}

namespace {

// A margin just under its target that counts as reached says so.
std::string within_tolerance() {
  char buf[80];
  std::snprintf(buf, sizeof buf, " (target met within its %.1f mm tolerance)", 1000 * retarget::kZmpMarginTolerance_m);
  return buf;
}

// A share of the soles' friction; unbounded where some frame's ZMP is
// outside both soles or undefined (no split of the wrench carries it).
std::string friction_share(double use) {
  if (!std::isfinite(use)) return "unbounded";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f %%", 100 * use);
  return buf;
}

// Where the least ZMP margin is, and how much the floor carries there: a
// margin of metres at a frame the floor hardly loads is a hop, not a lean.
std::string worst_frame(const retarget::BalanceFilterResult& z) {
  if (!std::isfinite(z.worst_at_s)) return "";
  char buf[96];
  std::snprintf(buf, sizeof buf, "; least %.2f s into the trajectory, the floor carrying %.0f %% of the weight",
                z.worst_at_s, 100 * z.worst_load_share);
  return buf;
}

void print_zmp_summary(const retarget::TrajectoryFile& f) {
  const auto& z = f.zmp;
  std::printf(
      "dynamics:   ZMP at least %s inside the feet (target %s%s; %s, %.2f s outside before the filter); "
      "pelvis shifted up to %.1f mm, %d passes%s\n",
      quantity(z.zmp_margin_after_m, "m").c_str(), quantity(z.zmp_margin_target_m, "m").c_str(), worst_frame(z).c_str(),
      quantity(z.zmp_margin_before_m, "m").c_str(), z.outside_before_s, 1000 * z.max_shift_m, z.passes,
      !z.reached                                     ? " (TARGET NOT MET: the dance is too fast for these feet)"
      : z.zmp_margin_after_m < z.zmp_margin_target_m ? within_tolerance().c_str()
                                                     : "");
  if (z.friction_use_before > 0)
    std::printf("            soles' friction used up to %s (%s before the filter; 100 %%: the feet slip%s)\n",
                friction_share(z.friction_use_after).c_str(), friction_share(z.friction_use_before).c_str(),
                std::isfinite(z.friction_use_after) && std::isfinite(z.friction_use_before)
                    ? ""
                    : "; unbounded: a frame's ZMP outside the soles or undefined");
  if (z.zmp_undefined_s > 0)
    std::printf(
        "            no ZMP for %.2f s: the motion asks the floor to carry almost nothing (it would lift the robot)\n",
        z.zmp_undefined_s);
}

}  // namespace

namespace {

void print_dance_fidelity(const RetargetRun& run) {
  const auto& fi = run.fidelity;
  if (fi.samples == 0) return;
  std::printf(
      "fidelity:   %s; robot landmark paths against the scaled human's (%d samples at 50 Hz): path r, amplitude kept\n",
      run.choreography ? "a choreography" : "a TGA cycle or a recording", fi.samples);
  for (int j = 0; j < tga::kTga20JointCount; ++j)
    std::printf("  %-15s %6.2f %6.2f%s", std::string(tga::tga20_name(j)).c_str(), fi.path_r[static_cast<size_t>(j)],
                fi.amplitude_kept[static_cast<size_t>(j)], j % 2 == 1 ? "\n" : "");
}

}  // namespace

void print_retarget_summary(const RetargetRun& run) {
  const auto& f = run.file;
  std::printf("robot:      %s (%s), sha256 %.16s...\n", f.robot_name.c_str(), f.robot_path.c_str(),
              f.robot_sha256.c_str());
  std::printf("key-poses:  %d solved, %.2f ms each; mode %s; %s, seed %llu%s\n", run.key_poses,
              1000 * run.seconds_per_key_pose, f.mode.c_str(), f.variability ? "variability" : "fixed",
              static_cast<unsigned long long>(f.seed),
              f.variability ? (", " + std::to_string(run.forced) + " forced joints").c_str() : "");
  if (std::isnan(f.min_com_margin_mm))
    std::printf("balance:    COM projection not measured: the feet move (mode %s), the stand's polygon is not theirs\n",
                f.mode.c_str());
  else
    std::printf("balance:    COM projection at least %.1f mm inside the support polygon%s\n", f.min_com_margin_mm,
                f.min_com_margin_mm < 0 ? " (OUTSIDE: the dance leans beyond the feet)" : "");
  if (f.mode != "follow") print_zmp_summary(f);
  print_amplitude_kept(f);
  if (run.mode == retarget::FootMode::stepping)
    std::printf(
        "steps:      %d (the dancer's feet: stances low with the contact point settled, swings lifted %.0f mm)\n",
        run.steps.steps(), 1000 * run.step_lift_m);
  if (f.feet && f.feet->reached())  // else its limits line says how far off (follow mode: no feet targets)
    std::printf("feet:       on their targets within %.2g mm (the legs re-solved onto them)\n", 1000 * f.feet->worst_m);
  std::printf("self-contact: %d key-poses still touching after avoidance; pelvis tilt at most %.1f deg\n",
              f.self_contact_key_poses, f.max_pelvis_tilt_deg);
  std::printf("residual per landmark (mm, mean / max):\n");
  for (int j = 0; j < tga::kTga20JointCount; ++j) {
    const bool foot = j == tga::kLeftAnkle || j == tga::kLeftToe || j == tga::kRightAnkle || j == tga::kRightToe;
    if (foot && f.mode == "planted")
      std::printf("  %-15s planted: flat and fixed where it stands\n", std::string(tga::tga20_name(j)).c_str());
    else
      std::printf("  %-15s %7.1f %7.1f\n", std::string(tga::tga20_name(j)).c_str(),
                  f.residual_mean_mm[static_cast<size_t>(j)], f.residual_max_mm[static_cast<size_t>(j)]);
  }
  print_dance_fidelity(run);
  for (const auto& s : f.scaled) std::printf("limits: %s\n", s.c_str());
  std::printf("trajectory: %d frames at %.0f Hz (%.2f s), %zu beats\n", f.trajectory.frames, f.trajectory.rate_hz,
              (f.trajectory.frames - 1) / f.trajectory.rate_hz, f.beat_times.size());
}

namespace {
std::string trajectory_csv_path(const std::string& json_path) {
  return fs::path(json_path).replace_extension(".csv").string();
}
}  // namespace

void write_trajectory(const RetargetRun& run, const std::string& json_path) {
  const std::string csv = trajectory_csv_path(json_path);
  // The CSV first: the JSON (what check reads) never appears without it.
  tga::write_files_atomic(
      {{csv, retarget::format_trajectory_csv(run.file)}, {json_path, retarget::format_trajectory_json(run.file)}});
  std::printf("-> %s, %s\n", json_path.c_str(), csv.c_str());
}

namespace {

// ginga retarget's own options beside the request they fill.
struct RetargetFlags {
  std::string out, job;
  bool no_zmp = false, write_unbalanced = false, overwrite = false;
  // The shaping options given on the command line, each copying its value
  // from the command line's request over the job's.
  std::vector<std::function<void(RetargetRequest& job, const RetargetRequest& given)>> over_job;
};

// `o`, when given, sets the request's `field` over a job's (the way
// --seconds does: the job sets what the command line does not).
template <class T>
CLI::Option* over_job(RetargetFlags& flags, CLI::Option* o, T RetargetRequest::*field) {
  flags.over_job.push_back([o, field](RetargetRequest& job, const RetargetRequest& given) {
    if (o->count()) job.*field = given.*field;
  });
  return o;
}

// What is retargeted onto what: the model or recording (or a job), the robot, its map, the beats and the feet.
void add_source_options(CLI::App* cmd, RetargetRequest& q, RetargetFlags& flags) {
  auto* model_opt = cmd->add_option("MODEL", q.model_path,
                                    "TGA model (.yaml) from ginga analyze, or a recording (retargeted frame by frame)")
                        ->check(CLI::ExistingPath);
  auto* job_opt = cmd->add_option("--job", flags.job,
                                  "Job file (scenes/*.yaml): dance, robot and parameters in one (the shaping options "
                                  "and --mode given here override the job's; MODEL, --robot, --map, --bpm, --beats "
                                  "and --frame-rate are the job's own)")
                      ->check(CLI::ExistingFile);
  // What the job names itself: refused beside --job rather than ignored.
  const auto not_with_job = [&](CLI::Option* o) { o->excludes(job_opt); };
  not_with_job(model_opt);
  not_with_job(
      add_ranged_option(cmd, "--frame-rate", q.frame_rate_hz, "Recording input: key-poses per second", 1.0, 500.0));
  not_with_job(cmd->add_option("--robot", q.robot,
                               "Robot: a name (ginga_mini, ginga_h, unitree_g1), a folder with a tga_map.yaml, or "
                               "an MJCF file"));
  not_with_job(cmd->add_option("--map", q.map, "TGA-20 landmark map (default: tga_map.yaml beside the robot)")
                   ->check(CLI::ExistingFile));
  auto* b = cmd->add_option("--bpm", q.bpm, "Tempo (default: the model's)")->check(CLI::Range(10.0, 400.0));
  auto* f = cmd->add_option("--beats,--audio", q.beats,
                            "Beat list, or a song (.wav .flac .ogg .mp3: beats tracked with aubio), to dance to")
                ->check(CLI::ExistingFile);
  b->excludes(f);
  not_with_job(b), not_with_job(f);
  over_job(
      flags,
      add_enum_option(
          cmd, "--mode", q.mode, retarget::kFootModeNames,
          "planted: feet flat and fixed, balance kept; follow: feet follow the dance; stepping: the dancer's steps, "
          "balance kept"),
      &RetargetRequest::mode);
}

// A number option of the request in [lo, hi], its default shown, over a job's.
void ranged_over_job(CLI::App* cmd, RetargetRequest& q, RetargetFlags& flags, const char* name,
                     double RetargetRequest::*field, const char* what, double lo, double hi) {
  over_job(flags, add_ranged_option(cmd, name, q.*field, what, lo, hi), field);
}

// How it is danced: length, amplitude, balance, fades, variability, control rate and velocity limit.
void add_shaping_options(CLI::App* cmd, RetargetRequest& q, RetargetFlags& flags) {
  using R = RetargetRequest;
  ranged_over_job(cmd, q, flags, "--seconds", &R::seconds, "Length (with --bpm or the model's tempo)", 0.5, 3600.0);
  ranged_over_job(cmd, q, flags, "--amplitude", &R::amplitude,
                  "Scale the dance about its mean pose (joint space) before balancing", 0.01, 10.0);
  cmd->add_flag("--no-zmp-filter", flags.no_zmp, "Planted mode without the ZMP filter (the ZMP is only measured)");
  cmd->add_flag(
      "--write-unbalanced", flags.write_unbalanced,
      "Write the trajectory even when its ZMP, joint speed or feet target is not met (marked reached: false in "
      "report.zmp, report.speed or report.feet; exit 1 all the same)");
  ranged_over_job(cmd, q, flags, "--fade", &R::fade_s, "Seconds to fade the dance in from rest and out to rest", 0.0,
                  10.0);
  over_job(flags,
           cmd->add_flag("--variability,!--no-variability", q.variability,
                         "Key-poses with variability (--no-variability: fixed, over a job's variability: true)"),
           &R::variability);
  over_job(flags, cmd->add_option("--seed", q.seed, "Seed of the variability draws")->capture_default_str(), &R::seed);
  ranged_over_job(cmd, q, flags, "--rate", &R::rate_hz, "Control rate (Hz)", 50.0, 2000.0);
  ranged_over_job(cmd, q, flags, "--velocity-limit", &R::velocity_limit,
                  "Joint velocity limit (rad/s); faster joints are scaled", 0.1, 100.0);
}

// --robot as ginga dance takes it: a name or a folder becomes its MJCF, and
// its landmark map unless --map gives one. An MJCF file is taken as it is
// (retargeting needs no floor scene, which resolve_robot would ask for).
RetargetRequest robot_resolved(RetargetRequest q) {
  if (fs::is_regular_file(q.robot)) return q;
  const ginga_app::RobotChoice choice = ginga_app::resolve_robot(q.robot, models_dir(), scenes_dir());
  q.robot = choice.robot;
  if (q.map.empty()) q.map = choice.map;
  return q;
}

// The request (the job's, with the shaping options and --mode given on
// the command line over it) retargeted; written unless the ZMP target was missed.
int run_retarget(const RetargetRequest& q, const RetargetFlags& flags) {
  if (trajectory_csv_path(flags.out) == flags.out)  // x.csv: the JSON and its CSV would be one file
    throw tga::InputError(flags.out, 0, "the trajectory is a .json (its qpos .csv is written beside it)");
  tga::require_writable_output(flags.out, flags.overwrite);
  tga::require_writable_output(trajectory_csv_path(flags.out), flags.overwrite);
  const bool by_job = !flags.job.empty();
  if (!by_job && (q.model_path.empty() || q.robot.empty()))
    throw CLI::ValidationError("retarget", "give MODEL and --robot, or --job FILE");
  RetargetRequest request = by_job ? request_of_job(ginga_app::load_job(flags.job)) : robot_resolved(q);
  if (by_job)
    for (const auto& over : flags.over_job) over(request, q);
  if (flags.no_zmp) request.zmp_filter = false;
  const RetargetRun run = retarget_dance(request);
  print_retarget_summary(run);
  const std::string targets = run.targets_missed(request.zmp_filter);
  if (!targets.empty() && !flags.write_unbalanced) {
    std::fprintf(stderr,
                 "ginga: retarget: target not met (%s); nothing written (--write-unbalanced writes it anyway, "
                 "marked)\n",
                 targets.c_str());
    return kExitCheckFailed;
  }
  write_trajectory(run, flags.out);
  if (!targets.empty())
    std::fprintf(stderr, "ginga: retarget: target not met (%s); written anyway, marked (--write-unbalanced)\n",
                 targets.c_str());
  return targets.empty() ? kExitOk : kExitCheckFailed;
}

}  // namespace

void add_retarget_commands(CLI::App& app, Action& action) {
  auto* cmd =
      app.add_subcommand("retarget", "Retarget a TGA model onto an MJCF humanoid: joint trajectory on the music grid");
  auto q = std::make_shared<RetargetRequest>();
  auto flags = std::make_shared<RetargetFlags>();
  add_source_options(cmd, *q, *flags);
  add_shaping_options(cmd, *q, *flags);
  cmd->add_option("-o,--output", flags->out, "Trajectory (.json; a .csv of qpos is written beside it)")->required();
  add_overwrite_flag(cmd, flags->overwrite);
  cmd->callback([=, &action] { action = [=] { return run_retarget(*q, *flags); }; });
}

}  // namespace ginga_cli
