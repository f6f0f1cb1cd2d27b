#include "tools/app/dance.h"

#include <filesystem>

#include "retarget/robot.h"
#include "retarget/robot_inspect.h"
#include "tga/audio_beats.h"
#include "tga/error.h"
#include "tools/app/job_run.h"

namespace ginga_app {

namespace fs = std::filesystem;

std::string song_of_recording(const std::string& recording) {
  const fs::path p(recording);
  const fs::path folder = fs::is_directory(p) ? p : p.parent_path();
  const std::string stem = fs::is_directory(p) ? "audio" : p.stem().string();
  std::error_code ec;
  for (const std::string& name : {stem, std::string("audio")})
    for (const char* ext : {".mp3", ".wav", ".flac", ".ogg"})
      if (fs::is_regular_file(folder / (name + ext), ec)) return (folder / (name + ext)).string();
  return "";
}

namespace {

std::string dance_name(const std::string& recording) {
  const fs::path p = fs::path(recording).lexically_normal();
  return (p.has_filename() ? p : p.parent_path()).stem().string();
}

// The robot's map, or one proposed from its kinematic tree (written beside
// the job for review).
std::string map_or_proposal(const RobotChoice& robot, const std::string& dir, std::vector<std::string>& notes) {
  if (!robot.map.empty()) return robot.map;
  const retarget::ModelPtr m = retarget::load_model(robot.robot);
  const retarget::ProposedMap proposed = retarget::propose_landmark_map(m.get());
  const std::string path = (fs::path(dir) / (robot.name + ".tga_map.yaml")).string();
  tga::write_file_atomic(path, retarget::format_landmark_map(m.get(), proposed.map, proposed.notes));
  notes.push_back("map: " + robot.robot + " has no tga_map.yaml; one proposed from its kinematic tree -> " + path +
                  " (review it)");
  return path;
}

void set_beats(const DanceRequest& q, ginga_app::Job& job, std::vector<std::string>& notes) {
  std::optional<tga::BeatSource> source = q.beats;
  if (!source) {
    if (const std::string song = song_of_recording(q.recording); !song.empty()) {
      source = tga::beat_source_of_path(song);
      notes.push_back("beats: from the song beside the recording, " + song);
    } else {
      source = tga::BeatSource{};
      notes.push_back(
          "beats: estimated from the motion (no song beside it; --audio SONG, --beats FILE or --bpm X give them)");
    }
  }
  job.beats = source->origin == tga::BeatOrigin::file || source->origin == tga::BeatOrigin::song ? source->path : "";
  job.estimate_beats = source->origin == tga::BeatOrigin::motion;
  job.bpm = source->origin == tga::BeatOrigin::tempo ? source->bpm : 0;
  job.downbeat_s = source->downbeat_s, job.audio_offset_s = source->audio_offset_s, job.sync_clock = source->sync_clock;
}

}  // namespace

DancePlan plan_dance(const DanceRequest& q, const std::string& models_dir, const std::string& scenes_dir) {
  if (!fs::exists(q.recording)) throw tga::InputError(q.recording, 0, "no such recording");
  DancePlan plan;
  const RobotChoice robot = resolve_robot(q.robot, models_dir, scenes_dir);
  fs::create_directories(q.output_dir);
  ginga_app::Job& job = plan.job;
  job.recording = fs::absolute(q.recording).lexically_normal().string();
  set_beats(q, job, plan.notes);
  job.beats_per_bar = q.beats_per_bar, job.seconds = q.seconds, job.resolution = q.resolution;
  job.variability = q.variability, job.seed = q.seed, job.amplitude = q.amplitude.value_or(1.0);
  if (q.mode) job.mode = *q.mode;
  job.robot = robot.robot, job.scene = robot.scene, job.map = map_or_proposal(robot, q.output_dir, plan.notes);
  plan.job_path = (fs::path(q.output_dir) / (dance_name(q.recording) + "." + robot.name + ".job.yaml")).string();
  job.path = plan.job_path;
  return plan;
}

namespace {

DanceAttempt attempt_at(const retarget::RetargetRequest& request, const mjModel* scene, const sim::SimOptions& options,
                        double amplitude, const DanceProgress& progress) {
  DanceAttempt a;
  a.amplitude = amplitude;
  retarget::RetargetRequest q = request;
  q.amplitude = amplitude;
  a.run = retarget::retarget_dance(q);
  a.missed = a.run.targets_missed(q.zmp_filter);
  if (!a.targets_met()) return a;  // the retargeting already failed: no check proves it
  // The nominal rollout first: a dance that falls unperturbed needs no 16.
  a.report = sim::track_and_check(scene, a.run.file, options);
  if (a.report.pass)
    a.report =
        sim::robust_check(scene, a.run.file, options, sim::RobustnessOptions{}, progress.rollouts, &a.report).worst;
  return a;
}

}  // namespace

std::vector<DanceAttempt> run_dance(const ginga_app::Job& job, bool search, const DanceProgress& progress) {
  const retarget::RetargetRequest request = ginga_app::request_of_job(job);
  if (progress.analysed) progress.analysed(request.beat_notes);
  std::string scene_sha256;
  const retarget::ModelPtr scene = ginga_app::load_scene(job, &scene_sha256);
  const sim::SimOptions options = ginga_app::options_of_job(job);
  std::vector<double> amplitudes{job.amplitude};
  if (search)
    for (double a : kAmplitudeSteps)
      if (a < job.amplitude - 1e-9) amplitudes.push_back(a);
  std::vector<DanceAttempt> attempts;
  for (size_t i = 0; i < amplitudes.size(); ++i) {
    if (progress.attempt) progress.attempt(amplitudes[i], static_cast<int>(i));
    attempts.push_back(attempt_at(request, scene.get(), options, amplitudes[i], progress));
    attempts.back().report.scene_sha256 = scene_sha256;
    if (progress.attempted) progress.attempted(attempts.back());
    if (attempts.back().targets_met() && attempts.back().report.pass) break;
  }
  return attempts;
}

std::string feet_line(const DanceAttempt& a) {
  const retarget::RetargetRun& run = a.run;
  if (run.mode == retarget::FootMode::stepping)
    return "feet: stepping, " + std::to_string(run.steps.steps()) +
           " steps where the dancer moves a foot (--mode planted dances it on the spot)";
  if (run.mode == retarget::FootMode::planted && run.choreography)
    return "feet: planted, the dance on the spot (--mode stepping makes the dancer's steps; no stepping dance passes "
           "the check yet, docs/method.md s.8.4)";
  return std::string("feet: ") + retarget::kFootModeNames.name(run.mode);
}

DanceFiles dance_files(const std::string& job_path) {
  std::string stem = job_path;
  if (const auto dot = stem.rfind(".job.yaml"); dot != std::string::npos) stem.resize(dot);
  return {stem + ".traj.json", stem + ".check.json"};
}

}  // namespace ginga_app
