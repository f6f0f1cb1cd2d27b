// ginga bench: throughput figures, each against a baseline from the same run.
#include <atomic>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <functional>
#include <thread>
#include <vector>

#include "retarget/balance.h"
#include "retarget/pipeline.h"
#include "retarget/retarget.h"
#include "sim/robustness.h"
#include "sim/sweep.h"
#include "tga/choreography.h"
#include "tga/tga.h"
#include "tools/commands.h"

namespace ginga_cli {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Baseline: the cheapest possible read of the same text, every number
// converted once with std::from_chars and summed.
double scan_numbers(const std::string& text) {
  double sum = 0, v;
  const char* p = text.data();
  const char* end = p + text.size();
  while (p < end) {
    while (p < end && (*p == ' ' || *p == '\n' || *p == '\t' || *p == '\r')) ++p;
    const char* q = p;
    while (q < end && *q != ' ' && *q != '\n' && *q != '\t' && *q != '\r') ++q;
    if (std::from_chars(p, q, v).ec == std::errc()) sum += v;
    p = q;
  }
  return sum;
}

int bench_io(double seconds, double rate_hz, int repeats) {
  tga::ReferenceDanceSpec spec;
  spec.seconds = seconds;
  spec.frame_rate_hz = rate_hz;
  const std::string text = tga::format_bvh(tga::make_reference_dance(spec).clip);
  std::printf("bench io: %.0f s reference dance at %.0f Hz, %.1f MB of BVH, best of %d runs\n", seconds, rate_hz,
              static_cast<double>(text.size()) / 1e6, repeats);
  double t_scan = 1e30, t_parse = 1e30, t_fk = 1e30, t_fk100 = 1e30;
  volatile double sink = 0;
  int frames = 0;
  for (int r = 0; r < repeats; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    sink = sink + scan_numbers(text);
    t_scan = std::min(t_scan, seconds_since(t0));
    t0 = std::chrono::steady_clock::now();
    const tga::BvhClip clip = tga::parse_bvh(text, "bench");
    t_parse = std::min(t_parse, seconds_since(t0));
    frames = clip.frames;
    t0 = std::chrono::steady_clock::now();
    const auto rec = tga::bvh_to_recording(clip, 0.01, tga::UpAxis::y, 0);
    t_fk = std::min(t_fk, seconds_since(t0));
    t0 = std::chrono::steady_clock::now();
    const auto rec100 = tga::bvh_to_recording(clip, 0.01, tga::UpAxis::y, 100.0);
    t_fk100 = std::min(t_fk100, seconds_since(t0));
    sink = sink + rec.positions.back().x() + rec100.positions.back().x();
  }
  std::printf("  baseline number scan : %9.0f frames/s\n", frames / t_scan);
  std::printf("  BVH parse            : %9.0f frames/s  (%.2fx the baseline's time)\n", frames / t_parse,
              t_parse / t_scan);
  std::printf("  forward kinematics   : %9.0f frames/s\n", frames / t_fk);
  std::printf("  FK + slerp to 100 Hz : %9.0f source frames/s\n", frames / t_fk100);
  std::printf("  parse + FK           : %9.0f frames/s  (%.2fx the baseline's time)\n", frames / (t_parse + t_fk),
              (t_parse + t_fk) / t_scan);
  return kExitOk;
}

// The best of `repeats` timings of f (the machine is shared: the least
// disturbed run is the cost).
double best_time(int repeats, const std::function<void()>& f) {
  double best = 1e30;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, seconds_since(t0));
  }
  return best;
}

// The choreography analysis (score and movement units, half-beat) of one
// recording, with the indexed unit search and the exhaustive one.
struct ChoreographyTimes {
  double indexed_s = 0, exhaustive_s = 0;
  size_t units = 0;
};

ChoreographyTimes time_choreography(const tga::ReferenceDance& dance, const tga::Recording& rec, int repeats) {
  ChoreographyTimes t;
  for (tga::UnitSearch search : {tga::UnitSearch::indexed, tga::UnitSearch::exhaustive})
    (search == tga::UnitSearch::indexed ? t.indexed_s : t.exhaustive_s) = best_time(repeats, [&] {
      const auto score = tga::make_score(rec, tga::make_metric_grid(dance.beats, dance.beats_per_bar, 2));
      t.units = tga::analyse_choreography({score}, "bench", 0, search).units.size();
    });
  return t;
}

// TGA analysis at all four resolutions on ever longer dances: the cost per
// hour must not grow with length. Baseline: projecting the same grids
// (interpolating every joint at every grid point), the least any analysis does.
// The bone lengths are measured once per recording. Then the choreography
// analysis, indexed and exhaustive; its linearity: the longest dance's time
// over half its length's. Each figure the best of 3 runs.
int bench_analysis(double max_minutes) {
  constexpr int kRepeats = 3;
  std::printf(
      "bench analysis: reference samba at 100 Hz, resolutions 1, 2, 4 and 8, one core; choreography at resolution 2; "
      "best of %d\n",
      kRepeats);
  std::printf("  %8s %10s %12s %12s %14s %10s %14s %8s %14s %14s\n", "minutes", "frames", "analysis s", "baseline s",
              "s per hour", "x baseline", "choreography s", "units", "s per hour", "exhaustive s");
  std::vector<double> choreo_s;
  for (double minutes = max_minutes / 4; minutes <= max_minutes + 1e-9; minutes *= 2) {
    tga::ReferenceDanceSpec spec;
    spec.seconds = 60 * minutes;
    const auto dance = tga::make_reference_dance(spec);
    const auto rec = tga::apply_skeleton_map(tga::bvh_to_recording(dance.clip, 0.01, tga::UpAxis::y, 0),
                                             tga::builtin_skeleton_map("tga20"), "bench");
    // The bone lengths once per recording (they are the frames', not the grid's).
    std::vector<tga::SegmentLength> lengths;
    double t_analysis = best_time(kRepeats, [&] { lengths = tga::tga20_segment_lengths(rec); }), t_base = 0;
    volatile double sink = 0;
    std::vector<tga::Vec3> pose;
    for (int r : {1, 2, 4, 8}) {
      const auto grid = tga::make_metric_grid(dance.beats, dance.beats_per_bar, r);
      t_base += best_time(kRepeats, [&] {
        for (double t : grid.times) {
          tga::positions_at(rec, t, pose);
          sink = sink + pose[0].x();
        }
      });
      t_analysis += best_time(
          kRepeats, [&] { sink = sink + tga::analyse_tga(rec, grid, "bench", lengths).joints[0].classes[0].radius; });
    }
    const ChoreographyTimes c = time_choreography(dance, rec, kRepeats);
    choreo_s.push_back(c.indexed_s);
    std::printf("  %8.1f %10d %12.3f %12.4f %14.3f %10.1f %14.3f %8zu %14.3f %14.3f\n", minutes, rec.frames(),
                t_analysis, t_base, t_analysis * 60 / minutes, t_analysis / t_base, c.indexed_s, c.units,
                c.indexed_s * 60 / minutes, c.exhaustive_s);
  }
  if (choreo_s.size() >= 2)
    std::printf("  choreography analysis, %.0f min over %.0f min: %.2fx (linear: 2x; the exhaustive search grows 4x)\n",
                max_minutes, max_minutes / 2, choreo_s.back() / choreo_s[choreo_s.size() - 2]);
  return kExitOk;
}

namespace {

// One robot's row of bench retarget.
void bench_retarget_robot(const std::string& name, const tga::TgaModel& model, const tga::Recording& rec,
                          double seconds) {
  const std::string path = models_dir() + "/" + name + "/" + name + ".xml";
  const retarget::ModelPtr m = retarget::load_model(path);
  const retarget::LandmarkMap map = retarget::load_landmark_map(models_dir() + "/" + name + "/tga_map.yaml", m.get());
  const retarget::Morphology robot = retarget::describe_robot(m.get(), map, path);
  retarget::DataPtr d = retarget::make_data(m.get());
  // Baseline.
  std::vector<double> jac(static_cast<size_t>(3 * m->nv));
  int reps = 0;
  auto t0 = std::chrono::steady_clock::now();
  while (seconds_since(t0) < 0.3) {
    mj_kinematics(m.get(), d.get());
    mj_comPos(m.get(), d.get());
    for (int j = 0; j < tga::kTga20JointCount; ++j) {
      const retarget::Landmark& l = map.landmarks[static_cast<size_t>(j)];
      const tga::Vec3 p = retarget::landmark_position(m.get(), d.get(), l);
      mj_jac(m.get(), d.get(), jac.data(), nullptr, p.data(), retarget::landmark_body(m.get(), l));
    }
    ++reps;
  }
  const double bare = reps / seconds_since(t0);
  // Key-poses of the model.
  const tga::TgaModel scaled = retarget::rescale_model(model, robot);
  const tga::MetricGrid grid = tga::make_metric_grid(tga::beats_for_cycles(model.source_bpm, 2, 10), 2, 4);
  const tga::KeyPoses keys = tga::synthesize_key_poses(scaled, grid, tga::SynthesisOptions{});
  t0 = std::chrono::steady_clock::now();
  const auto poses = retarget::retarget_key_poses(m.get(), robot, map, keys, retarget::RetargetOptions{});
  const double per_key = seconds_since(t0) / static_cast<double>(poses.size());
  // Frame by frame.
  const tga::KeyPoses frames = retarget::key_poses_of_recording(rec, robot, 100);
  t0 = std::chrono::steady_clock::now();
  const auto fposes = retarget::retarget_key_poses(m.get(), robot, map, frames, retarget::RetargetOptions{});
  const double fps = static_cast<double>(fposes.size()) / seconds_since(t0);
  // The whole pipeline (key-poses, feet re-planted, ZMP filter, torque
  // limit, feed-forward): what the viewer's live re-synthesis waits for.
  retarget::RetargetRequest q;
  q.robot = path, q.model_label = "bench", q.model_data = model, q.seconds = seconds;
  t0 = std::chrono::steady_clock::now();
  const retarget::RetargetRun run = retarget::retarget_dance(q);
  const double pipeline_s = seconds_since(t0), danced_s = run.file.trajectory.frames / run.file.trajectory.rate_hz;
  std::printf("  %-11s %14.3f %14.0f %16.0f %18.1f %12.2f %12.2f\n", name.c_str(), 1000 * per_key, fps, bare,
              bare / fps, pipeline_s, pipeline_s / danced_s);
}

}  // namespace

// Retargeting onto both robots: time per key-pose (TGA model, quarter beat)
// and frames per second frame by frame, next to the bare cost of one IK
// iteration's kinematics (mj_kinematics + 20 landmark Jacobians); and the
// whole pipeline for the dance's length, per second danced.
int bench_retarget(double seconds) {
  tga::ReferenceDanceSpec spec;
  spec.seconds = seconds;
  const auto dance = tga::make_reference_dance(spec);
  const auto rec = tga::apply_skeleton_map(tga::bvh_to_recording(dance.clip, 0.01, tga::UpAxis::y, 0),
                                           tga::builtin_skeleton_map("tga20"), "bench");
  const tga::TgaModel model =
      tga::analyse_tga(rec, tga::make_metric_grid(dance.beats, dance.beats_per_bar, 4), "samba");
  std::printf("bench retarget: reference samba, %.0f s at 100 Hz, one core\n", seconds);
  std::printf("  %-11s %14s %14s %16s %18s %12s %12s\n", "robot", "ms / key-pose", "frames / s", "bare FK+jac / s",
              "frame = N FK+jac", "pipeline s", "s / s danced");
  for (const char* name : {"ginga_mini", "ginga_h"}) bench_retarget_robot(name, model, rec, seconds);
  return kExitOk;
}

// `loops` bare mj_step loops of `steps` from the trajectory's first pose
// on the floor, ctrl held, on `threads` threads (one mjData each): the
// baseline of the robust check.
double bare_loops_s(const mjModel* m, const retarget::TrajectoryFile& t, int steps, int loops, int threads) {
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i = next++; i < loops; i = next++) {
      retarget::DataPtr d = retarget::make_data(m);
      retarget::put_on_floor(m, d.get(), t.trajectory.qpos.data());
      mj_forward(m, d.get());
      for (int a = 0; a < m->nu; ++a)
        d->ctrl[a] = m->actuator_biastype[a] == mjBIAS_AFFINE ? d->qpos[m->jnt_qposadr[m->actuator_trnid[2 * a]]] : 0;
      for (int s = 0; s < steps; ++s) mj_step(m, d.get());
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  return seconds_since(t0);
}

// The robust check (16 perturbed rollouts) of a dance on ginga_mini on
// `threads` threads, against 16 bare mj_step loops of the same length.
void bench_robust_check(double seconds, int threads) {
  ginga_app::Job job = ginga_app::load_job(scenes_dir() + "/samba_mini.yaml");
  job.seconds = seconds;
  const retarget::ModelPtr m = ginga_app::load_scene(job);
  const retarget::TrajectoryFile t = retarget::retarget_dance(ginga_app::request_of_job(job)).file;
  sim::RobustnessOptions ro;
  ro.threads = threads;
  auto t0 = std::chrono::steady_clock::now();
  const sim::RobustReport r = sim::robust_check(m.get(), t, ginga_app::options_of_job(job), ro);
  const double robust_s = seconds_since(t0);
  const int steps = static_cast<int>(std::lround(r.worst.simulated_s / m->opt.timestep));
  const double bare_s = bare_loops_s(m.get(), t, steps, ro.rollouts, threads);
  std::printf(
      "bench check: robust check, ginga_mini, %.0f s samba, %d rollouts on %d threads: %.1f s wall; %d bare mj_step "
      "loops %.1f s; ratio %.2f "
      "(target <= 1.3; %s)\n",
      seconds, ro.rollouts, threads, robust_s, ro.rollouts, bare_s, robust_s / bare_s, r.worst.pass ? "pass" : "FAIL");
}

// The check: simulated seconds per wall second for a dance on each robot,
// next to a bare mj_step loop on the same scene model (same steps, a
// constant control); then a sweep of both styles x 2 robots x 4 resolutions
// x 2 variability settings on 1 thread and on `threads`.
int bench_check(double seconds, double sweep_seconds, int threads) {
  std::printf("bench check: reference samba, %.0f s, one core\n", seconds);
  std::printf("  %-11s %16s %16s %8s\n", "robot", "check sim s / s", "bare mj_step s/s", "ratio");
  const std::string scenes = scenes_dir() + "/";
  for (const char* name : {"samba_mini", "samba_h"}) {
    ginga_app::Job job = ginga_app::load_job(scenes + name + ".yaml");
    job.seconds = seconds;
    const retarget::ModelPtr m = ginga_app::load_scene(job);
    const retarget::TrajectoryFile t = retarget::retarget_dance(ginga_app::request_of_job(job)).file;
    auto t0 = std::chrono::steady_clock::now();
    const sim::CheckReport r = sim::track_and_check(m.get(), t, ginga_app::options_of_job(job));
    const double check_rate = r.simulated_s / seconds_since(t0);
    // Baseline: the same number of steps from the same start, ctrl held.
    retarget::DataPtr d = retarget::make_data(m.get());
    retarget::put_on_floor(m.get(), d.get(), t.trajectory.qpos.data());
    mj_forward(m.get(), d.get());
    for (int a = 0; a < m->nu; ++a)
      d->ctrl[a] = m->actuator_biastype[a] == mjBIAS_AFFINE ? d->qpos[m->jnt_qposadr[m->actuator_trnid[2 * a]]] : 0;
    const int steps = static_cast<int>(std::lround(r.simulated_s / m->opt.timestep));
    t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < steps; ++s) mj_step(m.get(), d.get());
    const double bare_rate = steps * m->opt.timestep / seconds_since(t0);
    std::printf("  %-11s %16.1f %16.1f %8.2f  (%s)\n", t.robot_name.c_str(), check_rate, bare_rate,
                check_rate / bare_rate, r.pass ? "pass" : "FAIL");
  }
  bench_robust_check(seconds, threads);
  std::vector<ginga_app::Job> jobs;
  std::vector<std::string> names;
  for (const char* name : {"samba_mini", "charleston_mini", "samba_h", "charleston_h"})
    for (int res : {1, 2, 4, 8})
      for (bool var : {false, true}) {
        ginga_app::Job j = ginga_app::load_job(scenes + name + ".yaml");
        j.resolution = res, j.variability = var, j.seconds = sweep_seconds;
        jobs.push_back(j);
        names.push_back(std::string(name) + ".r" + std::to_string(res) + (var ? ".var" : ".fixed"));
      }
  std::printf("bench check: sweep of %zu jobs (%.0f s dances: retarget + check)\n", jobs.size(), sweep_seconds);
  double wall[2] = {0, 0};
  int passed = 0;
  const int counts[2] = {1, threads};
  for (int k = 0; k < 2; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto results = ginga_app::run_jobs(jobs, names, counts[k], nullptr);
    wall[k] = seconds_since(t0);
    passed = 0;
    for (const auto& r : results) passed += r.ran && r.report.pass;
    std::printf("  %d thread%s: %.1f s wall, %d of %zu pass\n", counts[k], counts[k] > 1 ? "s" : "", wall[k], passed,
                jobs.size());
  }
  std::printf("  speed-up on %d threads: %.2f x\n", threads, wall[0] / wall[1]);
  return kExitOk;
}

// A number a bench subcommand takes: its option, help, default and range;
// `integer`: a count (a fraction is a usage error).
struct BenchOption {
  const char* name;
  const char* help;
  double value, low, high;
  bool integer = false;
};

// A bench subcommand: its options, and what it runs with their values (in order).
void add_bench(CLI::App& bench, Action& action, const char* name, const char* help,
               const std::vector<BenchOption>& options, const std::function<int(const std::vector<double>&)>& run) {
  auto* cmd = bench.add_subcommand(name, help);
  auto values = std::make_shared<std::vector<double>>();
  for (const BenchOption& o : options) values->push_back(o.value);
  for (size_t i = 0; i < options.size(); ++i) {
    const BenchOption& o = options[i];
    auto* opt = cmd->add_option(o.name, (*values)[i], o.help)->capture_default_str();
    if (o.integer)
      opt->type_name("INT")->check(CLI::Range(static_cast<int>(o.low), static_cast<int>(o.high)));
    else
      opt->check(CLI::Range(o.low, o.high));
  }
  cmd->callback([=, &action] { action = [=] { return run(*values); }; });
}

}  // namespace

void add_bench_command(CLI::App& app, Action& action) {
  auto* bench = app.add_subcommand("bench", "Measure throughput against same-run baselines");
  bench->require_subcommand(1);
  add_bench(*bench, action, "io", "BVH parse + forward kinematics on a generated 60 s file",
            {{"--seconds", "Length of the generated dance", 60, 1, 3600},
             {"--rate", "Frame rate of the generated file (Hz)", 120, 10, 1000},
             {"--repeats", "Runs; the best is reported", 5, 1, 100, true}},
            [](const std::vector<double>& v) { return bench_io(v[0], v[1], static_cast<int>(v[2])); });
  add_bench(*bench, action, "analysis",
            "TGA analysis (all resolutions) and the choreography analysis of 15, 30 and 60 minutes of motion",
            {{"--minutes", "Longest dance; also a quarter and half of it", 60, 1, 600}},
            [](const std::vector<double>& v) { return bench_analysis(v[0]); });
  add_bench(*bench, action, "retarget",
            "Retargeting onto both robots: per key-pose, frame by frame, the whole pipeline",
            {{"--seconds", "Length of the reference dance (frame by frame, and the whole pipeline)", 60, 2, 3600}},
            [](const std::vector<double>& v) { return bench_retarget(v[0]); });
  add_bench(*bench, action, "check", "The simulation check against bare mj_step, and a 32-job sweep on 1 and N threads",
            {{"--seconds", "Length of the dance checked", 30, 2, 600},
             {"--sweep-seconds", "Length of each sweep job's dance", 8, 2, 600},
             {"--threads", "Threads of the parallel sweep", 2, 2, 256, true}},
            [](const std::vector<double>& v) { return bench_check(v[0], v[1], static_cast<int>(v[2])); });
}

}  // namespace ginga_cli
