// retarget.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "retarget/job.h"
#include "retarget/trajectory_io.h"
#include "tools/commands.h"

namespace ginga_cli {

namespace fs = std::filesystem;

RetargetRun retarget_dance(const RetargetRequest& q) {
  RetargetRun run;
  const auto t0 = std::chrono::steady_clock::now();
  const retarget::ModelPtr m = retarget::load_model(q.robot);
  std::string map_path = q.map;
  if (map_path.empty()) {
    map_path = (fs::path(q.robot).parent_path() / "tga_map.yaml").string();
    if (!fs::exists(map_path)) throw tga::InputError(q.robot, 0, "no tga_map.yaml beside the robot: give --map FILE");
  }
  const retarget::LandmarkMap map = retarget::load_landmark_map(map_path, m.get());
  const retarget::Morphology robot = retarget::describe_robot(m.get(), map, q.robot);
  tga::KeyPoses keys;
  std::vector<double> beat_times;
  const std::string ext = fs::path(q.model).extension().string();
  if (q.model_data || ext == ".yaml" || ext == ".yml") {
    const tga::TgaModel model = q.model_data ? *q.model_data : tga::load_tga_model(q.model);
    const tga::TgaModel scaled = retarget::rescale_model(model, robot);
    const int B = model.beats_per_bar;
    tga::BeatList beats;
    if (!q.beats.empty()) {
      beats = tga::read_beat_file(q.beats, std::nullopt);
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
  } else {  // a recording: frame by frame, for comparison with the model
    tga::Recording rec = tga::import_motion(q.model, tga::ImportOptions{}).tga20;
    const int frames = std::min(rec.frames(), static_cast<int>(std::lround(q.seconds * rec.frame_rate_hz)) + 1);
    rec.positions.resize(static_cast<size_t>(frames) * tga::kTga20JointCount);
    keys = retarget::key_poses_of_recording(rec, robot, q.frame_rate_hz);
  }
  retarget::RetargetOptions ro;
  ro.mode = q.mode == "follow" ? retarget::FootMode::follow : retarget::FootMode::planted;
  const auto poses = retarget::retarget_key_poses(m.get(), robot, map, keys, ro);
  const double solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  retarget::TrajectoryFile& f = run.file;
  f.robot_path = q.robot;
  f.robot_sha256 = retarget::sha256_file(q.robot);
  f.robot_name = robot.name;
  f.qpos_names = retarget::qpos_names(m.get());
  f.actuator_names = retarget::actuator_names(m.get());
  f.nq = m->nq;
  f.nv = m->nv;
  f.mode = q.mode;
  f.seed = q.seed;
  f.variability = q.variability;
  f.model_path = q.model;
  f.beat_times = beat_times;
  f.key_times = keys.times;
  f.trajectory = retarget::joint_trajectory(m.get(), robot, poses, q.rate_hz, q.velocity_limit);
  retarget::fade_in_out(m.get(), f.trajectory, q.fade_s);
  if (ro.mode == retarget::FootMode::planted) {
    retarget::plant_feet(m.get(), robot, map, f.trajectory);
    f.zmp = retarget::balance_filter(m.get(), robot, map, f.trajectory, retarget::BalanceFilterOptions{});
  }
  f.trajectory.tau_ff = retarget::feedforward_torques(m.get(), robot, map, f.trajectory);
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
  return run;
}

void print_retarget_summary(const RetargetRun& run) {
  const auto& f = run.file;
  std::printf("robot:      %s (%s), sha256 %.16s...\n", f.robot_name.c_str(), f.robot_path.c_str(), f.robot_sha256.c_str());
  std::printf("key-poses:  %d solved, %.2f ms each; mode %s; %s, seed %llu%s\n", run.key_poses, 1000 * run.seconds_per_key_pose,
              f.mode.c_str(), f.variability ? "variability" : "fixed", static_cast<unsigned long long>(f.seed),
              f.variability ? (", " + std::to_string(run.forced) + " forced joints").c_str() : "");
  std::printf("balance:    COM projection at least %.1f mm inside the support polygon%s\n", f.min_com_margin_mm,
              f.min_com_margin_mm < 0 ? " (OUTSIDE: the dance leans beyond the feet)" : "");
  if (f.mode == "planted")
    std::printf("dynamics:   ZMP at least %.1f mm inside the feet (target %.1f; %.1f mm, %.2f s outside before the filter); amplitude x %.2f, "
                "pelvis shifted up to %.1f mm, %d passes%s\n",
                1000 * f.zmp.zmp_margin_after_m, 1000 * f.zmp.zmp_margin_target_m, 1000 * f.zmp.zmp_margin_before_m, f.zmp.outside_before_s,
                f.zmp.amplitude, 1000 * f.zmp.max_shift_m, f.zmp.passes, f.zmp.reached ? "" : " (TARGET NOT MET: the dance is too fast for these feet)");
  std::printf("self-contact: %d key-poses still touching after avoidance; pelvis tilt at most %.1f deg\n", f.self_contact_key_poses,
              f.max_pelvis_tilt_deg);
  std::printf("residual per landmark (mm, mean / max):\n");
  for (int j = 0; j < tga::kTga20JointCount; ++j) {
    const bool foot = j == tga::kLeftAnkle || j == tga::kLeftToe || j == tga::kRightAnkle || j == tga::kRightToe;
    if (foot && f.mode == "planted") std::printf("  %-15s planted: flat and fixed where it stands\n", std::string(tga::tga20_name(j)).c_str());
    else std::printf("  %-15s %7.1f %7.1f\n", std::string(tga::tga20_name(j)).c_str(), f.residual_mean_mm[static_cast<size_t>(j)],
                     f.residual_max_mm[static_cast<size_t>(j)]);
  }
  for (const auto& s : f.scaled) std::printf("velocity limit: %s\n", s.c_str());
  std::printf("trajectory: %d frames at %.0f Hz (%.2f s), %zu beats\n", f.trajectory.frames, f.trajectory.rate_hz,
              (f.trajectory.frames - 1) / f.trajectory.rate_hz, f.beat_times.size());
}

void write_trajectory(const RetargetRun& run, const std::string& json_path) {
  tga::write_file_atomic(json_path, retarget::format_trajectory_json(run.file));
  const std::string csv = (fs::path(json_path).replace_extension(".csv")).string();
  tga::write_file_atomic(csv, retarget::format_trajectory_csv(run.file));
  std::printf("-> %s, %s\n", json_path.c_str(), csv.c_str());
}

// A job's dance as a request: a reference dancer is made and analysed here.
RetargetRequest request_of_job(const retarget::Job& job) {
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
  if (!job.reference.empty()) {
    tga::ReferenceDanceSpec spec;
    spec.style = *tga::parse_dance_style(job.reference);
    spec.seconds = std::max(20.0, job.seconds);
    spec.seed = job.seed;
    const auto dance = tga::make_reference_dance(spec);
    const auto rec = tga::apply_skeleton_map(tga::bvh_to_recording(dance.clip, 0.01, tga::UpAxis::y, 100), tga::builtin_skeleton_map("tga20"),
                                             "reference " + job.reference);
    q.model_data = tga::analyse_tga(rec, tga::make_metric_grid(dance.beats, dance.beats_per_bar, job.resolution), job.reference);
    q.model = "reference " + job.reference + " (job " + job.path + ")";
  } else {
    q.model = job.model.empty() ? job.recording : job.model;
  }
  return q;
}

void add_retarget_commands(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("retarget", "Retarget a TGA model onto an MJCF humanoid: joint trajectory on the music grid");
  auto q = std::make_shared<RetargetRequest>();
  auto out = std::make_shared<std::string>();
  auto job = std::make_shared<std::string>();
  auto* model_opt = cmd->add_option("MODEL", q->model, "TGA model (.yaml) from ginga analyze, or a recording (retargeted frame by frame)")
                        ->check(CLI::ExistingPath);
  auto* job_opt = cmd->add_option("--job", *job, "Job file (scenes/*.yaml): dance, robot and parameters in one")->check(CLI::ExistingFile);
  model_opt->excludes(job_opt);
  cmd->add_option("--frame-rate", q->frame_rate_hz, "Recording input: key-poses per second")->capture_default_str()->check(CLI::Range(1.0, 500.0));
  cmd->add_option("--robot", q->robot, "Robot MJCF (e.g. models/ginga_mini/ginga_mini.xml)")->check(CLI::ExistingFile);
  cmd->add_option("--map", q->map, "TGA-20 landmark map (default: tga_map.yaml beside the robot)")->check(CLI::ExistingFile);
  auto* b = cmd->add_option("--bpm", q->bpm, "Tempo (default: the model's)")->check(CLI::Range(10.0, 400.0));
  auto* f = cmd->add_option("--beats", q->beats, "Beat list to dance to")->check(CLI::ExistingFile);
  b->excludes(f);
  cmd->add_option("--mode", q->mode, "planted: feet flat and fixed, balance kept; follow: feet follow the dance")
      ->capture_default_str()->check(CLI::IsMember({"planted", "follow"}));
  cmd->add_option("--seconds", q->seconds, "Length (with --bpm or the model's tempo)")->capture_default_str()->check(CLI::Range(0.5, 3600.0));
  cmd->add_option("--fade", q->fade_s, "Seconds to fade the dance in from rest and out to rest")->capture_default_str()->check(CLI::Range(0.0, 10.0));
  cmd->add_flag("--variability", q->variability, "Key-poses with variability");
  cmd->add_option("--seed", q->seed, "Seed of the variability draws")->capture_default_str();
  cmd->add_option("--rate", q->rate_hz, "Control rate (Hz)")->capture_default_str()->check(CLI::Range(50.0, 2000.0));
  cmd->add_option("--velocity-limit", q->velocity_limit, "Joint velocity limit (rad/s); faster joints are scaled")
      ->capture_default_str()->check(CLI::Range(0.1, 100.0));
  cmd->add_option("-o,--output", *out, "Trajectory (.json; a .csv of qpos is written beside it)")->required();
  cmd->callback([=, &action] {
    action = [=] {
      if (job->empty() && (q->model.empty() || q->robot.empty())) throw CLI::ValidationError("retarget", "give MODEL and --robot, or --job FILE");
      const RetargetRun run = retarget_dance(job->empty() ? *q : request_of_job(retarget::load_job(*job)));
      print_retarget_summary(run);
      write_trajectory(run, *out);
      return kExitOk;
    };
  });
}

}  // namespace ginga_cli
