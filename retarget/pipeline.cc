#include "retarget/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>

#include "retarget/balance.h"
#include "retarget/hardware.h"
#include "retarget/model_files.h"
#include "tga/beat_source.h"
#include "tga/tga.h"

namespace retarget {

namespace fs = std::filesystem;

namespace {

// The joint ranges the key-poses are solved in, less the hardware's
// position margin (what the check and export require of the result).
Morphology within_margin(Morphology robot, double margin) {
  for (auto& j : robot.joints)
    if (j.upper - j.lower > 4 * margin) j.lower += margin, j.upper -= margin;
  return robot;
}

}  // namespace

RetargetRun retarget_dance(const RetargetRequest& q) {
  RetargetRun run;
  const auto t0 = std::chrono::steady_clock::now();
  const ModelPtr m = load_model(q.robot);
  std::string map_path = q.map;
  if (map_path.empty()) {
    map_path = (fs::path(q.robot).parent_path() / "tga_map.yaml").string();
    if (!fs::exists(map_path)) throw tga::InputError(q.robot, 0, "no tga_map.yaml beside the robot: give --map FILE");
  }
  const LandmarkMap map = load_landmark_map(map_path, m.get());
  const std::optional<HardwareLimits> hardware = hardware_limits_beside(q.robot, map_path);
  const Morphology robot = within_margin(describe_robot(m.get(), map, q.robot), hardware ? hardware->position_margin_rad : 0);
  tga::KeyPoses keys;
  std::vector<double> beat_times;
  const std::string ext = fs::path(q.model).extension().string();
  if (q.model_data || ext == ".yaml" || ext == ".yml") {
    const tga::TgaModel model = q.model_data ? *q.model_data : tga::load_tga_model(q.model);
    const tga::TgaModel scaled = rescale_model(model, robot);
    const int B = model.beats_per_bar;
    tga::BeatList beats;
    if (!q.beats.empty()) {
      beats = tga::is_audio_file(q.beats) ? tga::track_beats_from_audio(q.beats, NAN, B).beats : tga::read_beat_file(q.beats, std::nullopt);
      // --seconds honoured: the beats from the downbeat up to that length (whole bars, at least one).
      const auto first = beats.times.begin() + beats.downbeat;
      auto last = std::upper_bound(first, beats.times.end(), *first + q.seconds + 1e-9);
      last = std::min(beats.times.end(), std::max(last, first + B + 1));
      const auto kept = static_cast<size_t>(last - beats.times.begin());
      beats.times.resize(kept);
      if (beats.lines.size() > kept) beats.lines.resize(kept);
    } else {
      const double bpm = q.bpm > 0 ? q.bpm : model.source_bpm;
      beats = tga::beats_for_cycles(bpm, B, std::max(1, static_cast<int>(std::ceil(q.seconds * bpm / 60.0 / B - 1e-9))));
    }
    const tga::MetricGrid grid = tga::make_metric_grid(beats, B, model.resolution);
    tga::SynthesisOptions so;
    so.variability = q.variability;
    so.seed = q.seed;
    keys = tga::synthesize_key_poses(scaled, grid, so);
    beat_times = grid.beat_times;
    run.robot_model = scaled;
    run.file.beats_per_bar = B;
  } else {  // a recording: frame by frame, for comparison with the model
    tga::Recording rec = tga::import_motion(q.model, tga::ImportOptions{}).tga20;
    const int frames = std::min(rec.frames(), static_cast<int>(std::lround(q.seconds * rec.frame_rate_hz)) + 1);
    rec.positions.resize(static_cast<size_t>(frames) * tga::kTga20JointCount);
    keys = key_poses_of_recording(rec, robot, q.frame_rate_hz);
  }
  RetargetOptions ro;
  ro.mode = q.mode == "follow" ? FootMode::follow : FootMode::planted;
  const auto poses = retarget_key_poses(m.get(), robot, map, keys, ro);
  const double solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  TrajectoryFile& f = run.file;
  f.robot_path = q.robot;
  f.robot_sha256 = model_digest(q.robot);  // the file and every file it includes or loads
  f.robot_name = robot.name;
  f.qpos_names = qpos_names(m.get());
  f.actuator_names = actuator_names(m.get());
  f.nq = m->nq;
  f.nv = m->nv;
  f.mode = q.mode;
  f.seed = q.seed;
  f.amplitude_asked = q.amplitude;
  f.map_path = map_path;
  f.variability = q.variability;
  f.model_path = q.model;
  f.beat_times = beat_times;
  f.key_times = keys.times;
  // The velocity limit: the request's, within the hardware's (with its margin).
  double velocity_limit = q.velocity_limit;
  if (hardware && hardware->velocity_limit_rad_s > 0) velocity_limit = std::min(velocity_limit, hardware->velocity_share * hardware->velocity_limit_rad_s);
  f.trajectory = joint_trajectory(m.get(), robot, poses, q.rate_hz, velocity_limit);
  scale_amplitude(m.get(), f.trajectory, q.amplitude);
  fade_in_out(m.get(), f.trajectory, q.fade_s);
  if (ro.mode == FootMode::planted) {
    plant_feet(m.get(), robot, map, f.trajectory);
    BalanceFilterOptions bo;
    if (!q.zmp_filter) bo.passes = 0, bo.min_amplitude = 1;  // measure only
    f.zmp = balance_filter(m.get(), robot, map, f.trajectory, bo);
  }
  f.trajectory.tau_ff = feedforward_torques(m.get(), robot, map, f.trajectory);
  f.scaled = f.trajectory.scaled;
  f.min_com_margin_mm = 1e9;
  for (const auto& p : poses) {
    for (int j = 0; j < tga::kTga20JointCount; ++j) {
      f.residual_mean_mm[static_cast<size_t>(j)] += 1000 * p.residual_m[static_cast<size_t>(j)] / static_cast<double>(poses.size());
      f.residual_max_mm[static_cast<size_t>(j)] = std::max(f.residual_max_mm[static_cast<size_t>(j)], 1000 * p.residual_m[static_cast<size_t>(j)]);
    }
    f.min_com_margin_mm = std::min(f.min_com_margin_mm, 1000 * p.com_margin_m);
    f.self_contact_key_poses += p.self_contacts > 0;
    f.max_pelvis_tilt_deg = std::max(f.max_pelvis_tilt_deg, p.pelvis_tilt_rad * 180 / M_PI);
  }
  run.key_poses = static_cast<int>(poses.size());
  run.seconds_per_key_pose = solve_s / std::max<size_t>(1, poses.size());
  run.forced = keys.forced;
  run.keys = std::move(keys);
  return run;
}

RetargetRequest request_of_job(const Job& job) {
  RetargetRequest q;
  q.robot = job.robot;
  q.map = job.map;
  q.mode = job.mode;
  q.bpm = job.bpm;
  q.seconds = job.seconds;
  q.rate_hz = job.control_rate_hz;
  q.velocity_limit = job.velocity_limit_rad_s;
  q.variability = job.variability;
  q.seed = job.seed;
  q.beats = job.beats;
  q.amplitude = job.amplitude;
  q.zmp_filter = job.balance == "zmp";
  if (!job.reference.empty()) {
    tga::ReferenceDanceSpec spec;
    spec.style = *tga::parse_dance_style(job.reference);
    spec.seconds = std::max(20.0, job.seconds);
    spec.seed = job.seed;
    const auto dance = tga::make_reference_dance(spec);
    auto rec = tga::apply_skeleton_map(tga::bvh_to_recording(dance.clip, 0.01, tga::UpAxis::y, 100), tga::builtin_skeleton_map("tga20"),
                                             "reference " + job.reference);
    q.model_data = tga::analyse_tga(rec, tga::make_metric_grid(dance.beats, dance.beats_per_bar, job.resolution), job.reference);
    q.captured = std::move(rec);
    q.captured_beat_times.assign(dance.beats.times.begin() + dance.beats.downbeat, dance.beats.times.end());
    q.model = "reference " + job.reference + " (job " + job.path + ")";
  } else if (const auto source = beat_source_of_job(job); source && !job.recording.empty()) {
    // A recording with its music (a beat file, the song itself, a tempo or
    // the motion's own beats): analysed here, then danced at its tempo.
    tga::Recording rec = tga::import_motion(job.recording, tga::ImportOptions{}).tga20;
    const tga::BeatList beats = tga::beats_of_recording(rec, *source, job.beats_per_bar, job.recording);
    q.model_data = tga::analyse_tga(rec, tga::make_metric_grid(beats, job.beats_per_bar, job.resolution), std::filesystem::path(job.recording).stem().string());
    q.captured = std::move(rec);
    q.captured_beat_times.assign(beats.times.begin() + beats.downbeat, beats.times.end());
    q.beat_notes = beats.notes;
    q.model = job.recording + " (job " + job.path + ")";
    // Danced to its song's own beats (the trajectory on the song's clock),
    // else at the model's tempo, q.seconds long.
    if (source->origin != tga::BeatOrigin::song) q.beats.clear();
  } else {
    q.model = job.model.empty() ? job.recording : job.model;
  }
  return q;
}

}  // namespace retarget
