// ginga bench: throughput figures, each against a baseline from the same run.
#include <atomic>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <functional>
#include <thread>
#include <vector>

#include "retarget/actuator.h"
#include "retarget/balance.h"
#include "retarget/floor.h"
#include "retarget/pipeline.h"
#include "retarget/retarget.h"
#include "sim/robustness.h"
#include "sim/sweep.h"
#include "tga/choreography.h"
#include "tga/tga.h"
#include "tga/unit_index.h"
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
// With thread_cpu, this thread's CPU time (what other processes on the
// shared cores do not add to).
double best_time(int repeats, const std::function<void()>& f, bool thread_cpu = false) {
  auto now = [thread_cpu] {
    timespec ts{};
    clock_gettime(thread_cpu ? CLOCK_THREAD_CPUTIME_ID : CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  double best = 1e30;
  for (int i = 0; i < repeats; ++i) {
    const double t0 = now();
    f();
    best = std::min(best, now() - t0);
  }
  return best;
}

// The choreography analysis (score and movement units, half-beat) of one
// recording, with the indexed unit search and the exhaustive one.
struct ChoreographyTimes {
  double indexed_s = 0, indexed_cpu_s = 0, exhaustive_s = 0;
  size_t bars = 0, units = 0;
  tga::UnitSearchCounts counts;  // of one indexed analysis
};

ChoreographyTimes time_choreography(const tga::ReferenceDance& dance, const tga::Recording& rec, int repeats) {
  ChoreographyTimes t;
  auto analyse = [&](tga::UnitSearch search) {
    return [&t, &dance, &rec, search] {
      const auto score = tga::make_score(rec, tga::make_metric_grid(dance.beats, dance.beats_per_bar, 2));
      tga::unit_search_counts() = {};
      t.bars = score.bars.size();
      t.units = tga::analyse_choreography({score}, "bench", 0, search).units.size();
      if (search == tga::UnitSearch::indexed) t.counts = tga::unit_search_counts();
    };
  };
  t.indexed_s = best_time(repeats, analyse(tga::UnitSearch::indexed));
  t.indexed_cpu_s = best_time(repeats, analyse(tga::UnitSearch::indexed), true);
  t.exhaustive_s = best_time(repeats, analyse(tga::UnitSearch::exhaustive));
  return t;
}

// TGA analysis at all four resolutions on ever longer dances: the cost per
// hour must not grow with length. Baseline: projecting the same grids
// (interpolating every joint at every grid point), the least any analysis does.
// The bone lengths are measured once per recording. Then the choreography
// analysis, indexed and exhaustive, with the search's work per bar
// (counted); its linearity: each dance's time over half its length's.
// Each figure the best of 3 runs (the choreography's of 7).
int bench_analysis(double max_minutes) {
  constexpr int kRepeats = 3;
  std::printf(
      "bench analysis: reference samba at 100 Hz, resolutions 1, 2, 4 and 8, one core; choreography at resolution 2; "
      "best of %d (the choreography's of %d)\n",
      kRepeats, 2 * kRepeats + 1);
  std::printf("  %8s %10s %12s %12s %14s %10s %14s %8s %8s %14s %14s %14s %16s %16s\n", "minutes", "frames",
              "analysis s", "baseline s", "s per hour", "x baseline", "choreography s", "bars", "units", "s per hour",
              "exhaustive s", "cells / search", "bounds / search", "exact / search");
  std::vector<double> choreo_s, choreo_cpu_s, choreo_min;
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
    // Its runs are short (a tenth of a second an hour), so the shared
    // machine's disturbances weigh more: best of more of them.
    const ChoreographyTimes c = time_choreography(dance, rec, 2 * kRepeats + 1);
    choreo_s.push_back(c.indexed_s), choreo_cpu_s.push_back(c.indexed_cpu_s), choreo_min.push_back(minutes);
    const double searches = static_cast<double>(std::max(1L, c.counts.segments));
    std::printf("  %8.1f %10d %12.3f %12.4f %14.3f %10.1f %14.3f %8zu %8zu %14.3f %14.3f %14.1f %16.1f %16.2f\n",
                minutes, rec.frames(), t_analysis, t_base, t_analysis * 60 / minutes, t_analysis / t_base, c.indexed_s,
                c.bars, c.units, c.indexed_s * 60 / minutes, c.exhaustive_s,
                static_cast<double>(c.counts.cells) / searches, static_cast<double>(c.counts.bounds) / searches,
                static_cast<double>(c.counts.candidates) / searches);
  }
  // Linear: each doubling of the dance doubles the time (the search reads
  // at most the active vocabulary, tga::kActiveUnits units, per bar).
  for (size_t i = 1; i < choreo_s.size(); ++i)
    std::printf("  choreography analysis, %.0f min over %.0f min: %.2fx wall, %.2fx CPU (linear: 2x)\n", choreo_min[i],
                choreo_min[i - 1], choreo_s[i] / choreo_s[i - 1], choreo_cpu_s[i] / choreo_cpu_s[i - 1]);
  return kExitOk;
}

namespace {

// Wall and CPU seconds (user + sys, of this thread or the whole process).
struct Timing {
  double wall_s = 0, cpu_s = 0;
};
double cpu_now(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
template <class F>
Timing timed(clockid_t clock, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_now(clock);
  f();
  return {seconds_since(t0), cpu_now(clock) - c0};
}
// Keeps the least wall and the least CPU time of the runs it is given (the
// shared machine disturbs some of them).
void keep_best(Timing& best, const Timing& t) {
  best.wall_s = std::min(best.wall_s, t.wall_s), best.cpu_s = std::min(best.cpu_s, t.cpu_s);
}

// One robot's row of bench retarget.
double bench_retarget_robot(const std::string& name, const tga::TgaModel& model, const tga::Recording& rec,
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
  const auto poses = retarget::retarget_key_poses({m.get(), robot, map}, keys, retarget::RetargetOptions{});
  const double per_key = seconds_since(t0) / static_cast<double>(poses.size());
  // Frame by frame.
  const tga::KeyPoses frames = retarget::key_poses_of_recording(rec, robot, 100);
  t0 = std::chrono::steady_clock::now();
  const auto fposes = retarget::retarget_key_poses({m.get(), robot, map}, frames, retarget::RetargetOptions{});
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
  return 1000 * per_key;
}

// What the viewer's live re-synthesis runs when a dance control changes
// (tools/view: show_of_job): the job's dance made and analysed, then the
// whole pipeline, for `seconds` (20: the case) of reference samba
// on each robot, at the job's amplitude and at full amplitude (the ZMP
// filter's amplitude ladder then runs). Baseline: the key-poses alone at
// this run's cost per key-pose.
void bench_resynthesis(const std::vector<double>& ms_per_key, double seconds) {
  std::printf(
      "bench retarget: live re-synthesis of a %.0f s dance (the viewer's; target for 20 s: under 3 s), one core\n",
      seconds);
  std::printf("  %-11s %10s %8s %10s %10s %11s %14s\n", "robot", "amplitude", "kept", "wall s", "CPU s", "key-poses",
              "x key-poses");
  const char* jobs[] = {"samba_mini", "samba_h"};
  for (size_t r = 0; r < 2; ++r) {
    ginga_app::Job job = ginga_app::load_job(scenes_dir() + "/" + jobs[r] + ".yaml");
    job.seconds = seconds;
    for (double amplitude : {job.amplitude, 1.0}) {
      job.amplitude = amplitude;
      retarget::RetargetRun run;
      const Timing t =
          timed(CLOCK_THREAD_CPUTIME_ID, [&] { run = retarget::retarget_dance(ginga_app::request_of_job(job)); });
      const double keys_s = run.key_poses * ms_per_key[r] / 1000;
      std::printf("  %-11s %10.2f %8.2f %10.2f %10.2f %11d %14.1f\n", run.file.robot_name.c_str(), amplitude,
                  run.file.amplitude_kept, t.wall_s, t.cpu_s, run.key_poses, t.cpu_s / keys_s);
    }
  }
}

}  // namespace

// Retargeting onto both robots: time per key-pose (TGA model, quarter beat)
// and frames per second frame by frame, next to the bare cost of one IK
// iteration's kinematics (mj_kinematics + 20 landmark Jacobians); and the
// whole pipeline for the dance's length, per second danced.
int bench_retarget(double seconds, double resynthesis_s) {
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
  std::vector<double> ms_per_key;
  for (const char* name : {"ginga_mini", "ginga_h"})
    ms_per_key.push_back(bench_retarget_robot(name, model, rec, seconds));
  if (resynthesis_s > 0) bench_resynthesis(ms_per_key, resynthesis_s);
  return kExitOk;
}

// The check's physics without the check: from the trajectory's first pose
// on the floor, mj_step with the check's control law at its rate (the same
// gains and feed-forward; servos get the reference), the first pose held
// while settling, nothing measured. The baseline of the check's speed: a
// loop holding zero torque lets a motor robot fall, and a fallen robot makes
// more contacts than a dancing one.
void bare_tracking(const mjModel* m, const retarget::TrajectoryFile& t, const sim::SimOptions& opt,
                   const std::vector<sim::PdGain>& gains, double total_s) {
  retarget::DataPtr d = retarget::make_data(m);
  const auto& tr = t.trajectory;
  retarget::put_on_floor(m, d.get(), tr.qpos.data());
  mju_zero(d->qvel, m->nv);
  mj_forward(m, d.get());
  std::vector<retarget::ActuatorModel> act;
  for (int a = 0; a < m->nu; ++a) act.push_back(retarget::actuator_model(m, a));
  const int per_control = std::max(1, static_cast<int>(std::lround(1.0 / (opt.control_rate_hz * m->opt.timestep))));
  const bool ff = opt.feedforward && static_cast<int>(tr.tau_ff.size()) == tr.frames * m->nu;
  for (double time = 0; time < total_s - 1e-9; time += per_control * m->opt.timestep) {
    const int f = std::min(static_cast<int>(std::max(0.0, time - opt.settle_s) * tr.rate_hz), tr.frames - 1);
    const double* qref = &tr.qpos[static_cast<size_t>(f * m->nq)];
    const double* vref = &tr.qvel[static_cast<size_t>(f * m->nv)];
    for (int a = 0; a < m->nu; ++a) {
      const retarget::ActuatorModel& x = act[static_cast<size_t>(a)];
      const int qa = m->jnt_qposadr[x.joint], va = m->jnt_dofadr[x.joint];
      const double tau_ff = ff ? tr.tau_ff[static_cast<size_t>(f * m->nu + a)] : 0.0;
      const sim::PdGain& g = gains[static_cast<size_t>(a)];
      d->ctrl[a] = x.kind == retarget::ActuatorKind::position_servo
                       ? retarget::servo_ctrl(x, qref[qa], tau_ff)
                       : retarget::motor_ctrl(x, x.gear * tau_ff + g.kp * (qref[qa] - d->qpos[qa]) +
                                                     g.kd * ((time >= opt.settle_s ? vref[va] : 0) - d->qvel[va]));
    }
    for (int k = 0; k < per_control; ++k) mj_step(m, d.get());
  }
}

// One bare tracking loop (above) of `total_s` per rollout of the robust
// check, each on that rollout's perturbed model with its gain scales, on
// `threads` threads: the baseline of the robust check. Process CPU time.
Timing bare_loops(const mjModel* scene, const retarget::TrajectoryFile& t, const sim::SimOptions& opt,
                  const std::vector<sim::PdGain>& gains, double total_s, const sim::RobustnessOptions& ro) {
  const std::vector<sim::Perturbation> ps = sim::draw_perturbations(ro, t, scene);
  std::vector<retarget::ModelPtr> models;
  std::vector<std::vector<sim::PdGain>> scaled(ps.size(), gains);
  for (size_t i = 0; i < ps.size(); ++i) {
    models.push_back(sim::perturbed_model(scene, ps[i], ro));
    for (sim::PdGain& g : scaled[i]) g.kp *= ps[i].disturbance.kp_scale, g.kd *= ps[i].disturbance.kd_scale;
  }
  return timed(CLOCK_PROCESS_CPUTIME_ID, [&] {
    std::atomic<size_t> next{0};
    auto worker = [&] {
      for (size_t i = next++; i < ps.size(); i = next++) bare_tracking(models[i].get(), t, opt, scaled[i], total_s);
    };
    std::vector<std::thread> pool;
    for (int k = 0; k < ro.threads; ++k) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
  });
}

// A job's dance of `seconds`, retargeted, on its scene.
struct BenchDance {
  ginga_app::Job job;
  retarget::ModelPtr scene;
  retarget::TrajectoryFile trajectory;
};
BenchDance bench_dance(const std::string& job_name, double seconds) {
  BenchDance b{ginga_app::load_job(scenes_dir() + "/" + job_name + ".yaml"), nullptr, {}};
  b.job.seconds = seconds;
  b.scene = ginga_app::load_scene(b.job);
  b.trajectory = retarget::retarget_dance(ginga_app::request_of_job(b.job)).file;
  return b;
}

// The robust check (16 perturbed rollouts) of a dance on `threads` threads,
// against 16 bare tracking loops of the same length on the same perturbed
// models.
void bench_robust_check(const std::string& job_name, double seconds, int threads) {
  const BenchDance b = bench_dance(job_name, seconds);
  const sim::SimOptions opt = ginga_app::options_of_job(b.job);
  sim::RobustnessOptions ro;
  ro.threads = threads;
  sim::RobustReport r;
  const Timing robust =
      timed(CLOCK_PROCESS_CPUTIME_ID, [&] { r = sim::robust_check(b.scene.get(), b.trajectory, opt, ro); });
  const Timing bare = bare_loops(b.scene.get(), b.trajectory, opt, r.worst.gains, r.worst.simulated_s, ro);
  std::printf(
      "bench check: robust check, %s, %.0f s, %d rollouts on %d threads: %.1f s wall, %.1f s CPU; %d bare tracking "
      "loops %.1f s wall, %.1f s CPU; check / bare time %.2f wall, %.2f CPU (target <= 1.3; %s)\n",
      b.trajectory.robot_name.c_str(), seconds, ro.rollouts, threads, robust.wall_s, robust.cpu_s, ro.rollouts,
      bare.wall_s, bare.cpu_s, robust.wall_s / bare.wall_s, robust.cpu_s / bare.cpu_s, r.worst.pass ? "pass" : "FAIL");
}

// One nominal check against one bare tracking loop in the same thread, each
// the best of 3: simulated seconds per second, wall and thread CPU; the check's time over
// the loop's, the whole check and its rollout alone (the reference and
// hardware checks done beforehand, once, as the robust check shares them).
void bench_nominal_check(const std::string& job_name, double seconds) {
  const BenchDance b = bench_dance(job_name, seconds);
  const sim::SimOptions opt = ginga_app::options_of_job(b.job);
  constexpr clockid_t kThread = CLOCK_THREAD_CPUTIME_ID;
  sim::CheckReport r;
  sim::ReferenceChecks ref;
  Timing check{1e30, 1e30}, reference = check, rollout = check, bare = check;
  // Interleaved, so a spell of load elsewhere slows all four alike.
  for (int repeat = 0; repeat < 3; ++repeat) {
    keep_best(check, timed(kThread, [&] { r = sim::track_and_check(b.scene.get(), b.trajectory, opt); }));
    keep_best(reference, timed(kThread, [&] { ref = sim::check_reference(b.scene.get(), b.trajectory, opt); }));
    keep_best(rollout, timed(kThread, [&] { sim::track_and_check(b.scene.get(), b.trajectory, opt, ref); }));
    keep_best(bare, timed(kThread, [&] { bare_tracking(b.scene.get(), b.trajectory, opt, r.gains, r.simulated_s); }));
  }
  std::printf("  %-11s %11.1f %9.1f %11.1f %9.1f %13.2f %9.2f %15.2f %14.0f  (%s)\n", b.trajectory.robot_name.c_str(),
              r.simulated_s / check.wall_s, r.simulated_s / check.cpu_s, r.simulated_s / bare.wall_s,
              r.simulated_s / bare.cpu_s, check.wall_s / bare.wall_s, check.cpu_s / bare.cpu_s,
              rollout.cpu_s / bare.cpu_s, 1000 * reference.cpu_s, r.pass ? "pass" : "FAIL");
}

// A sweep of both styles x 2 robots x 4 resolutions x 2 variability
// settings (`sweep_seconds` dances: retarget + check) on 1 thread and on `threads`.
void bench_sweep(double sweep_seconds, int threads) {
  const std::string scenes = scenes_dir() + "/";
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
}

// The check's speed against the same physics without it (simulated seconds
// per second, wall and CPU), a nominal check on each robot and the robust
// check on each; then a sweep of both styles x 2 robots x 4 resolutions x 2
// variability settings on 1 thread and on `threads`.
int bench_check(double seconds, double sweep_seconds, int threads) {
  std::printf("bench check: reference samba, %.0f s, one nominal check against a bare tracking loop, one core\n",
              seconds);
  std::printf(
      "  check / bare: the check's time over the bare loop's (target <= 1.11: the check at >= 0.9 of the bare loop's "
      "speed)\n");
  std::printf("  %-11s %11s %9s %11s %9s %13s %9s %15s %14s\n", "robot", "check s/s", "(CPU)", "bare s/s", "(CPU)",
              "check / bare", "(CPU)", "rollout / bare", "reference ms");
  for (const char* name : {"samba_mini", "samba_h"}) bench_nominal_check(name, seconds);
  for (const char* name : {"samba_mini", "samba_h"}) bench_robust_check(name, seconds, threads);
  if (sweep_seconds > 0) bench_sweep(sweep_seconds, threads);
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
            "Retargeting onto both robots: per key-pose, frame by frame, the whole pipeline, the viewer's re-synthesis",
            {{"--seconds", "Length of the reference dance (frame by frame, and the whole pipeline)", 60, 2, 3600},
             {"--resynthesis-seconds", "Length of the viewer's re-synthesised dance (0: not timed)", 20, 0, 600}},
            [](const std::vector<double>& v) { return bench_retarget(v[0], v[1]); });
  add_bench(*bench, action, "check",
            "The simulation check against its bare tracking loop (mj_step, same control), and a 32-job sweep on 1 and "
            "N threads",
            {{"--seconds", "Length of the dance checked", 30, 2, 600},
             {"--sweep-seconds", "Length of each sweep job's dance (0: no sweep)", 8, 0, 600},
             {"--threads", "Threads of the parallel sweep", 2, 2, 256, true}},
            [](const std::vector<double>& v) { return bench_check(v[0], v[1], static_cast<int>(v[2])); });
}

}  // namespace ginga_cli
