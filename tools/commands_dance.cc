// dance: a recording and its song to a checked robot trajectory in one
// command (tools/app/dance.h), then a video, an export or the window.
#include <cstdio>
#include <filesystem>
#include <set>

#include "sim/sim.h"
#include "tools/app/dance.h"
#include "tools/beat_input.h"
#include "tools/commands.h"
#include "tools/progress.h"
#include "tools/view/window.h"

namespace ginga_cli {

namespace {

struct DanceOptions {
  ginga_app::DanceRequest request;
  BeatInput beats;
  double amplitude = 0;  // 0: searched
  std::string job, render, export_file, export_format = "ginga-csv";
  bool overwrite = false, view = false;
  VideoRequest video;
  retarget::FootMode mode = retarget::FootMode::planted;
  bool mode_given = false;  // else the job's (planted)
};

void print_attempt(const ginga_app::DanceAttempt& a) {
  if (!a.targets_met()) {
    std::printf("   amplitude %.2f: the retargeting missed its target (%s): not checked\n", a.amplitude,
                a.missed.c_str());
    return;
  }
  std::string failed;
  for (const auto& c : a.report.checks)
    if (!c.pass) failed += (failed.empty() ? "" : ", ") + c.name;
  std::printf("   amplitude %.2f: %s%s%s\n", a.amplitude, a.report.pass ? "PASS" : "FAIL",
              a.report.kind == sim::CheckKind::dynamic ? " (the unperturbed rollout)" : " (16 perturbed rollouts)",
              failed.empty() ? "" : (": " + failed).c_str());
}

std::vector<ginga_app::DanceAttempt> run_attempts(const ginga_app::Job& job, bool search) {
  std::unique_ptr<Progress> bar;
  ginga_app::DanceProgress progress;
  progress.attempt = [&](double amplitude, int i) {
    std::printf("== retarget and check at amplitude %.2f%s\n", amplitude, i ? " (the one above did not pass)" : "");
    std::fflush(stdout);
  };
  progress.rollouts = [&](int done, int total) {
    if (!bar) bar = std::make_unique<Progress>("check", total, " rollouts");
    bar->update(done);
  };
  progress.analysed = [](const std::vector<std::string>& notes) {
    for (const auto& n : notes) std::printf("beats: %s\n", n.c_str());
  };
  progress.attempted = [&](const ginga_app::DanceAttempt& a) {
    if (bar) bar->finish();
    bar.reset();
    print_attempt(a);
  };
  return ginga_app::run_dance(job, search, progress);
}

// Job, trajectory and report of the kept attempt; returns the report's path.
std::string write_run(ginga_app::Job job, const std::string& job_path, const ginga_app::DanceAttempt& kept) {
  job.amplitude = kept.amplitude, job.mode = kept.run.mode;  // replayed as danced
  tga::write_file_atomic(job_path, ginga_app::format_job(job, job_path));
  const ginga_app::DanceFiles files = ginga_app::dance_files(job_path);
  write_trajectory(kept.run, files.trajectory);
  sim::CheckReport report = kept.report;
  report.job = job_path;
  if (kept.targets_met())
    tga::write_file_atomic(files.report, sim::format_report_json(report, kept.run.file, job.scene));
  std::printf("-> %s (replay: ginga dance --job %s)\n%s", job_path.c_str(), job_path.c_str(),
              kept.targets_met() ? ("-> " + files.report + "\n").c_str() : "");
  return files.report;
}

int finish(const DanceOptions& o, const ginga_app::Job& job, const std::string& job_path,
           const ginga_app::DanceAttempt& kept) {
  const ginga_app::DanceFiles files = ginga_app::dance_files(job_path);
  const std::string song = tga::is_audio_file(job.beats) ? job.beats : "";
  const bool passed = kept.targets_met() && kept.report.pass;
  if (!o.render.empty()) {
    VideoRequest v = o.video;
    v.trajectory = files.trajectory, v.scene = job.scene, v.song = song, v.output = o.render, v.overwrite = o.overwrite;
    if (render_video(v) != kExitOk) return kExitCheckFailed;
  }
  if (o.view) view_window(files.trajectory, job.scene, song);
  if (!passed) {
    std::printf("\nno amplitude passed the check: nothing exported. Watch why: ginga view %s --robot %s --simulate\n",
                files.trajectory.c_str(), job.scene.c_str());
    return kExitCheckFailed;
  }
  if (!o.export_file.empty()) {
    ExportRequest ex;
    ex.trajectory = files.trajectory, ex.report = files.report, ex.output = o.export_file, ex.format = o.export_format,
    ex.overwrite = o.overwrite;
    if (const int code = run_export(ex); code != kExitOk) return code;
  }
  std::printf("\nwatch it: ginga view %s --robot %s%s\n", files.trajectory.c_str(), job.scene.c_str(),
              song.empty() ? "" : (" --audio " + song).c_str());
  return kExitOk;
}

int run_dance_command(const DanceOptions& o) {
  // Before minutes of work: a window needs a display.
  if (!o.render.empty() || o.view) ginga_view::require_display("dance");
  ginga_app::Job job;
  std::string job_path;
  bool search = false;
  if (!o.job.empty()) {
    job = ginga_app::load_job(o.job), job_path = o.job;
  } else {
    ginga_app::DanceRequest q = o.request;
    if (!o.beats.file.empty() || !o.beats.audio.empty() || o.beats.bpm > 0 || o.beats.estimate)
      q.beats = o.beats.source(false);
    if (o.amplitude > 0) q.amplitude = o.amplitude;
    if (o.mode_given) q.mode = o.mode;
    const ginga_app::DancePlan plan = ginga_app::plan_dance(q, models_dir(), scenes_dir());
    for (const auto& n : plan.notes) std::printf("%s\n", n.c_str());
    if (std::filesystem::exists(plan.job_path) && !o.overwrite)
      throw tga::InputError(plan.job_path, 0, "exists (give --overwrite to replace this run)");
    job = plan.job, job_path = plan.job_path, search = !q.amplitude;
  }
  std::printf("dance: %s onto %s, %.0f s%s\n", job.recording.c_str(), job.robot.c_str(), job.seconds,
              search ? ", amplitude searched down from 1" : "");
  const auto attempts = run_attempts(job, search);
  const ginga_app::DanceAttempt& kept = attempts.back();
  std::printf("%s\n", ginga_app::feet_line(kept).c_str());
  std::printf("\n");
  print_retarget_summary(kept.run);
  if (kept.targets_met()) print_check_report(job_path, kept.report);
  write_run(job, job_path, kept);
  return finish(o, job, job_path, kept);
}

// A replay dances what its job file says: an option that would change the
// dance is refused, not silently ignored.
void refuse_dance_options_with_job(const CLI::App* cmd) {
  static const std::set<std::string> kept_with_job = {"--job",    "--render", "--view",   "--width",
                                                      "--height", "--export", "--format", "--overwrite"};
  for (const CLI::Option* opt : cmd->get_options()) {
    const std::string name = opt->get_name();
    if (opt->count() == 0 || name.empty() || kept_with_job.count(name)) continue;
    if (name == "--output-dir")
      throw CLI::ValidationError(name, "a replay writes beside its job file (--job), not in another folder");
    throw CLI::ValidationError(
        name,
        "--job replays the run its job file describes: edit the job file (or dance from the RECORDING) to change it");
  }
}

}  // namespace

void add_dance_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "dance",
      "A recording and its song onto a robot in one command: beats, model, synthesis, retargeting, the check, export");
  auto o = std::make_shared<DanceOptions>();
  auto* rec = cmd->add_option("RECORDING", o->request.recording,
                              "Motion (.bvh, .csv, .json) or a music-to-dance folder (its audio.mp3 is the song)")
                  ->check(CLI::ExistingPath);
  auto* job =
      cmd->add_option("--job", o->job, "Replay a job written by an earlier ginga dance")->check(CLI::ExistingFile);
  rec->excludes(job);
  o->beats.add(cmd, false);
  cmd->add_option("--robot", o->request.robot,
                  "Robot: a name (ginga_mini, ginga_h, unitree_g1, ...), a folder with a tga_map.yaml, or an MJCF file")
      ->capture_default_str();
  add_ranged_option(cmd, "--beats-per-bar", o->request.beats_per_bar, "Beats per bar of the music (waltz 3)", 1, 32);
  add_ranged_option(cmd, "--seconds", o->request.seconds, "Length of the robot's dance", 2.0, 3600.0);
  cmd->add_option(
         "--amplitude", o->amplitude,
         "Scale the dance about its mean pose (default: the largest of 1, 0.8, 0.65, 0.5, 0.4, 0.3 that passes)")
      ->check(CLI::Range(0.01, 10.0));
  cmd->add_option("--resolution", o->request.resolution, "Beat subdivisions of the model: 1, 2, 4 or 8")
      ->capture_default_str()
      ->check(CLI::IsMember({1, 2, 4, 8}));
  cmd->add_flag("--variability", o->request.variability, "Key-poses drawn inside the model's spheres");
  cmd->add_option("--seed", o->request.seed, "Seed of the variability draws")->capture_default_str();
  cmd->add_option("-o,--output-dir", o->request.output_dir, "Folder for the job, trajectory, report and proposed map")
      ->capture_default_str();
  cmd->add_option("--export", o->export_file, "Export the checked trajectory here (only when the check passes)");
  cmd->add_option("--format", o->export_format, "Export format: ginga-csv, unitree-csv, npz, ros-yaml, ros-json")
      ->capture_default_str();
  auto* render =
      cmd->add_option("--render", o->render,
                      "Render the dance with its song to this video (.mp4; under xvfb-run -a without a display)");
  auto* view = cmd->add_flag("--view", o->view, "Open the window on the dance when done");
  render->excludes(view);
  add_ranged_option(cmd, "--width", o->video.width, "Video width (pixels, even)", 64, 8192);
  add_ranged_option(cmd, "--height", o->video.height, "Video height (pixels, even)", 64, 8192);
  cmd->add_flag("--overwrite", o->overwrite, "Replace an earlier run's files and the export");
  auto* mode = add_enum_option(
      cmd, "--mode", o->mode, retarget::kFootModeNames,
      "Feet: planted (default), follow, or stepping (the dancer's steps; experimental: docs/method.md s.8.4)");
  cmd->callback([=, &action] {
    o->mode_given = mode->count() > 0;
    if (!o->job.empty()) refuse_dance_options_with_job(cmd);
    if (o->job.empty() && o->request.recording.empty())
      throw CLI::ValidationError("dance", "give a RECORDING, or --job FILE to replay one");
    if (o->video.width % 2 || o->video.height % 2)
      throw CLI::ValidationError("--width/--height", "H.264 needs even frame sizes");
    action = [=] { return run_dance_command(*o); };
  });
}

}  // namespace ginga_cli
