#include "tools/app/job_run.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <tuple>

#include "retarget/model_files.h"
#include "retarget/robot.h"
#include "tga/beat_source.h"
#include "tga/dance_fit.h"
#include "tga/error.h"
#include "tga/tga.h"

namespace ginga_app {

namespace fs = std::filesystem;

namespace {

// The one place the job's integrator and solver become MuJoCo's.
mjtIntegrator mj_integrator(Integrator integrator) {
  switch (integrator) {
    case Integrator::euler: return mjINT_EULER;
    case Integrator::rk4: return mjINT_RK4;
    case Integrator::implicit: return mjINT_IMPLICIT;
  }
  return mjINT_EULER;
}

mjtSolver mj_solver(Solver solver) {
  switch (solver) {
    case Solver::pgs: return mjSOL_PGS;
    case Solver::cg: return mjSOL_CG;
    case Solver::newton: return mjSOL_NEWTON;
  }
  return mjSOL_NEWTON;
}

// A reference dancer made, analysed at the job's resolution, kept as the captured dance.
void add_reference_dance(const Job& job, retarget::RetargetRequest& q) {
  tga::ReferenceDanceSpec spec;
  spec.style = *tga::parse_dance_style(job.reference);
  spec.seconds = std::max(20.0, job.seconds);
  spec.seed = job.seed;
  const auto dance = tga::make_reference_dance(spec);
  auto rec = tga::apply_skeleton_map(tga::bvh_to_recording(dance.clip, 0.01, tga::UpAxis::y, 100),
                                     tga::builtin_skeleton_map("tga20"), "reference " + job.reference);
  q.model_data =
      tga::analyse_tga(rec, tga::make_metric_grid(dance.beats, dance.beats_per_bar, job.resolution), job.reference);
  q.captured = std::move(rec);
  q.captured_beat_times.assign(dance.beats.times.begin() + dance.beats.downbeat, dance.beats.times.end());
  q.model_label = "reference " + job.reference + " (job " + job.path + ")";
}

// A recording with its music (a beat file, the song itself, a tempo or the
// motion's own beats): analysed with the model that fits it, then danced
// at its tempo.
void add_recording_dance(const Job& job, const tga::BeatSource& source, retarget::RetargetRequest& q) {
  tga::Recording rec = tga::import_motion(job.recording, tga::ImportOptions{}).tga20;
  const tga::BeatList beats = tga::beats_of_recording(rec, source, job.beats_per_bar, job.recording);
  fs::path named = fs::path(job.recording).lexically_normal();
  if (!named.has_filename()) named = named.parent_path();
  tga::DanceFit fit = tga::fit_dance_model(rec, beats, {job.beats_per_bar, job.resolution, named.stem().string()});
  if (fit.kind == tga::DanceModelKind::choreography)
    q.choreography_data = std::move(fit.choreography);
  else
    q.model_data = std::move(fit.cycle);
  q.captured = std::move(rec);
  q.captured_beat_times.assign(beats.times.begin() + beats.downbeat, beats.times.end());
  q.beat_notes = beats.notes;
  q.beat_notes.push_back("model: " + fit.evidence.front().line());
  q.model_label = job.recording + " (job " + job.path + ")";
  // Danced to its song's own beats (the trajectory on the song's clock),
  // else at the model's tempo, q.seconds long.
  if (source.origin != tga::BeatOrigin::song) q.beats.clear();
}

}  // namespace

retarget::RetargetRequest request_of_job(const Job& job) {
  retarget::RetargetRequest q;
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
  q.zmp_filter = job.balance == BalanceSetting::zmp;
  if (!job.reference.empty())
    add_reference_dance(job, q);
  else if (const auto source = beat_source_of_job(job); source && !job.recording.empty())
    add_recording_dance(job, *source, q);
  else
    q.model_path = job.model.empty() ? job.recording : job.model;
  return q;
}

retarget::ModelPtr load_scene(const Job& job, std::string* scene_sha256) {
  if (job.scene.empty()) throw tga::InputError(job.path, 0, "missing field 'scene' (an MJCF scene holding the robot)");
  std::string digest;
  retarget::ModelPtr m = retarget::load_model_with_digest(job.scene, digest);
  if (scene_sha256) *scene_sha256 = digest;
  if (job.timestep_s > 0) m->opt.timestep = job.timestep_s;
  if (job.integrator) m->opt.integrator = mj_integrator(*job.integrator);
  if (job.solver) m->opt.solver = mj_solver(*job.solver);
  if (job.solver_iterations > 0) m->opt.iterations = job.solver_iterations;
  require_gains_in_scene(job, m.get());
  return m;
}

void require_gains_in_scene(const Job& job, const mjModel* scene) {
  // A gain for a joint or actuator the scene does not have would be ignored.
  for (const auto& [name, gain] : job.gains)
    if (mj_name2id(scene, mjOBJ_JOINT, name.c_str()) < 0 && mj_name2id(scene, mjOBJ_ACTUATOR, name.c_str()) < 0)
      throw tga::InputError(job.path, 0,
                            "field 'gains." + name + "': " + job.scene + " has no joint or actuator of that name");
}

namespace {
// The landmark map a job's run reads: its own, else the one beside the robot.
std::string map_of_job(const Job& job) { return job.map.empty() ? retarget::map_beside(job.robot) : job.map; }
}  // namespace

sim::SimOptions options_of_job(const Job& job) {
  // hardware.yaml beside the robot, else beside its map (the sweep digest hashes the same file).
  sim::SimOptions o = sim::options_for_robot(job.robot, map_of_job(job));
  o.control_rate_hz = job.control_rate_hz;
  for (const auto& [name, g] : job.gains) {
    sim::PdGain pd;
    pd.name = name, pd.kp = g.first, pd.kd = g.second, pd.from_job = true;
    o.gains[name] = pd;
  }
  return o;
}

std::vector<sim::JobResult> run_jobs(const std::vector<Job>& jobs, const std::vector<std::string>& names, int threads,
                                     const sim::SweepProgress& progress) {
  // One mjModel per distinct scene and physics, loaded before the threads
  // start; a scene that does not load is its jobs' input error.
  using SceneKey = std::tuple<std::string, double, std::optional<Integrator>, std::optional<Solver>, int>;
  struct LoadedScene {
    retarget::ModelPtr model;
    std::string sha256;
  };
  std::map<SceneKey, LoadedScene> scenes;
  std::vector<const LoadedScene*> scene_of(jobs.size(), nullptr);
  std::vector<std::exception_ptr> scene_error(jobs.size());
  std::vector<std::string> named(jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i) {
    const Job& j = jobs[i];
    named[i] = i < names.size() ? names[i] : j.path;
    const SceneKey key{j.scene, j.timestep_s, j.integrator, j.solver, j.solver_iterations};
    try {
      auto it = scenes.find(key);
      if (it == scenes.end()) {
        LoadedScene s;
        s.model = load_scene(j, &s.sha256);
        it = scenes.emplace(key, std::move(s)).first;
      }
      require_gains_in_scene(j, it->second.model.get());  // each job's own, also on a scene loaded for another
      scene_of[i] = &it->second;
    } catch (const tga::InputError&) {
      scene_error[i] = std::current_exception();
    }
  }
  const auto run_one = [&](size_t i) {
    if (scene_error[i]) std::rethrow_exception(scene_error[i]);
    sim::SweepRun r;
    r.trajectory = retarget::retarget_dance(request_of_job(jobs[i])).file;
    r.report = sim::track_and_check(scene_of[i]->model.get(), r.trajectory, options_of_job(jobs[i]));
    r.report.job = jobs[i].path, r.report.scene_sha256 = scene_of[i]->sha256;
    return r;
  };
  return sim::run_sweep(named, threads, run_one, progress);
}

namespace {

// A file's SHA-256, a folder's over its files (a recording may be one), an
// MJCF model's over every file it includes or loads; "unreadable" where
// the job's run will report the error itself; an InputError naming the
// file where the file system refuses (a folder on the way not readable).
std::string input_digest(const std::string& path, bool mjcf) {
  std::error_code ec;
  try {
    if (mjcf) return retarget::model_digest(path);
    if (!fs::is_directory(path, ec)) return retarget::sha256_file(path);
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(path, ec))
      if (e.is_regular_file(ec)) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    std::string listing;
    for (const auto& f : files) listing += fs::path(f).filename().string() + " " + retarget::sha256_file(f) + "\n";
    return retarget::sha256_hex(listing);
  } catch (const tga::InputError&) {
    return "unreadable";
  } catch (const fs::filesystem_error& e) {
    throw tga::InputError(path, 0, std::string("cannot read it: ") + e.code().message());
  }
}

// The digests of one sweep's inputs, each file hashed once: the jobs of a
// sweep share robots, scenes and songs (a robot with its meshes is most of
// the hashing).
class InputDigests {
 public:
  const std::string& of(const std::string& path, bool mjcf) {
    const auto key = std::make_pair(path, mjcf);
    auto it = known_.find(key);
    if (it == known_.end()) it = known_.emplace(key, input_digest(path, mjcf)).first;
    return it->second;
  }

 private:
  std::map<std::pair<std::string, bool>, std::string> known_;
};

sim::SweepInputs job_inputs(const Job& job, const std::string& name, InputDigests& digests) {
  sim::SweepInputs in{name, {}};
  const fs::path dir = fs::path(job.path).parent_path();
  const auto add = [&](const char* what, const std::string& path, bool mjcf) {
    if (path.empty()) return;
    const fs::path rel = fs::path(path).lexically_relative(dir);
    in.files.emplace_back(std::string(what) + " " + (rel.empty() ? path : rel.string()), digests.of(path, mjcf));
  };
  add("job file", job.path, false);
  add("robot", job.robot, true);
  add("scene", job.scene, true);
  // The map and hardware.yaml the run reads when the job names none: beside the robot.
  const std::string map = map_of_job(job);
  add("map", map, false);
  add("hardware", retarget::hardware_file_beside(job.robot, map), false);
  add("model", job.model, false);
  add("recording", job.recording, false);
  add("beats", job.beats, false);
  return in;
}

}  // namespace

std::vector<sim::SweepInputs> sweep_job_inputs(const std::vector<Job>& jobs, const std::vector<std::string>& names) {
  InputDigests digests;
  std::vector<sim::SweepInputs> out;
  for (size_t i = 0; i < jobs.size() && i < names.size(); ++i) out.push_back(job_inputs(jobs[i], names[i], digests));
  return out;
}

std::string sweep_jobs_digest(const std::vector<Job>& jobs, const std::vector<sim::SweepInputs>& inputs) {
  std::string list;
  char buf[96];
  for (size_t i = 0; i < jobs.size() && i < inputs.size(); ++i) {
    const Job& j = jobs[i];
    list += inputs[i].name;
    for (const auto& [label, sha] : inputs[i].files) list += "\t" + sha;
    std::snprintf(buf, sizeof buf, "\t%d\t%d\t%.17g\n", j.resolution, j.variability ? 1 : 0, j.seconds);
    list += buf;
  }
  return retarget::sha256_hex(list);
}

}  // namespace ginga_app
