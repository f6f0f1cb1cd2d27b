#include "sim/sweep.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>
#include <tuple>

#include "retarget/pipeline.h"
#include "tga/error.h"

namespace sim {

retarget::ModelPtr load_scene(const retarget::Job& job) {
  if (job.scene.empty()) throw tga::InputError(job.path, 0, "missing field 'scene' (an MJCF scene holding the robot)");
  retarget::ModelPtr m = retarget::load_model(job.scene);
  if (job.timestep_s > 0) m->opt.timestep = job.timestep_s;
  if (job.integrator == "Euler") m->opt.integrator = mjINT_EULER;
  if (job.integrator == "RK4") m->opt.integrator = mjINT_RK4;
  if (job.integrator == "implicit") m->opt.integrator = mjINT_IMPLICIT;
  if (job.solver == "PGS") m->opt.solver = mjSOL_PGS;
  if (job.solver == "CG") m->opt.solver = mjSOL_CG;
  if (job.solver == "Newton") m->opt.solver = mjSOL_NEWTON;
  if (job.solver_iterations > 0) m->opt.iterations = job.solver_iterations;
  return m;
}

SimOptions options_of_job(const retarget::Job& job) {
  SimOptions o = options_for_robot(job.robot);
  o.control_rate_hz = job.control_rate_hz;
  for (const auto& [name, g] : job.gains) {
    PdGain pd;
    pd.name = name, pd.kp = g.first, pd.kd = g.second, pd.from_job = true;
    o.gains[name] = pd;
  }
  return o;
}

std::vector<JobResult> run_sweep(const std::vector<retarget::Job>& jobs, const std::vector<std::string>& names, int threads,
                                 const std::function<void(int, int, const JobResult&)>& progress) {
  const int n = static_cast<int>(jobs.size());
  std::vector<JobResult> results(jobs.size());
  // One mjModel per distinct scene and physics, loaded before the threads start.
  using SceneKey = std::tuple<std::string, double, std::string, std::string, int>;
  std::map<SceneKey, retarget::ModelPtr> scenes;
  std::vector<const mjModel*> scene_of(jobs.size(), nullptr);
  for (size_t i = 0; i < jobs.size(); ++i) {
    results[i].job = jobs[i];
    results[i].name = i < names.size() ? names[i] : jobs[i].path;
    const retarget::Job& j = jobs[i];
    const SceneKey key{j.scene, j.timestep_s, j.integrator, j.solver, j.solver_iterations};
    try {
      auto it = scenes.find(key);
      if (it == scenes.end()) it = scenes.emplace(key, load_scene(j)).first;
      scene_of[i] = it->second.get();
    } catch (const tga::InputError& e) {
      results[i].error = e.what();
    }
  }
  std::atomic<int> next{0};
  int done = 0;
  std::mutex report;
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) {
      JobResult& r = results[static_cast<size_t>(i)];
      const auto t0 = std::chrono::steady_clock::now();
      if (scene_of[static_cast<size_t>(i)]) {
        try {
          r.trajectory = retarget::retarget_dance(retarget::request_of_job(r.job)).file;
          r.report = track_and_check(scene_of[static_cast<size_t>(i)], r.trajectory, options_of_job(r.job));
          r.report.job = r.job.path;
          r.ran = true;
        } catch (const tga::InputError& e) {
          r.error = e.what();
        }
      }
      r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::lock_guard<std::mutex> lock(report);
      ++done;
      if (progress) progress(done, n, r);
    }
  };
  const int t = std::max(1, std::min(n, threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency())));
  std::vector<std::thread> pool;
  for (int k = 1; k < t; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  return results;
}

namespace {

struct Row {
  std::string name, result, failed;
  double cop_mm = 0, zmp_mm = 0, amplitude = 1, tracking_rad = 0, torque_share = 0;
};

std::vector<Row> rows_of(const std::vector<JobResult>& results) {
  std::vector<Row> rows;
  for (const auto& r : results) {
    Row row;
    row.name = r.name;
    if (!r.ran) {
      row.result = "ERROR", row.failed = r.error;
    } else {
      row.result = r.report.pass ? "pass" : "FAIL";
      for (const auto& c : r.report.checks)
        if (!c.pass) row.failed += (row.failed.empty() ? "" : "; ") + c.name;
      row.cop_mm = 1000 * r.report.min_cop_margin_m;
      row.zmp_mm = 1000 * r.trajectory.zmp.zmp_margin_after_m;
      row.amplitude = r.trajectory.zmp.amplitude;
      for (const auto& c : r.report.checks)
        if (c.name == "tracking") row.tracking_rad = c.value;
      row.torque_share = r.report.peak_torque_share;
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

// A margin in mm, "undefined" where the run never had one (NaN).
std::string margin_mm(double mm, const char* format) {
  if (!std::isfinite(mm)) return "undefined";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, mm);
  return buf;
}

std::string format_sweep_markdown(const std::vector<JobResult>& results) {
  std::string out = "| job | result | failed checks | CoP margin (mm) | ZMP margin (mm) | amplitude | tracking RMS (rad) | peak torque |\n"
                    "|---|---|---|---:|---:|---:|---:|---:|\n";
  char buf[512];
  for (const Row& r : rows_of(results)) {
    std::snprintf(buf, sizeof buf, "| %s | %s | %s | %s | %s | %.2f | %.4f | %.0f %% |\n", r.name.c_str(), r.result.c_str(), r.failed.empty() ? "-" : r.failed.c_str(),
                  margin_mm(r.cop_mm, "%.1f").c_str(), margin_mm(r.zmp_mm, "%.1f").c_str(), r.amplitude, r.tracking_rad, 100 * r.torque_share);
    out += buf;
  }
  return out;
}

std::string format_sweep_csv(const std::vector<JobResult>& results) {
  std::string out = "job,result,failed_checks,cop_margin_mm,zmp_margin_mm,amplitude,tracking_rms_rad,peak_torque_share\n";
  char buf[512];
  for (Row r : rows_of(results)) {
    std::replace(r.failed.begin(), r.failed.end(), ',', ';');
    std::replace(r.failed.begin(), r.failed.end(), '"', '\'');
    std::snprintf(buf, sizeof buf, "%s,%s,\"%s\",%s,%s,%.3f,%.5f,%.3f\n", r.name.c_str(), r.result.c_str(), r.failed.c_str(), margin_mm(r.cop_mm, "%.2f").c_str(),
                  margin_mm(r.zmp_mm, "%.2f").c_str(), r.amplitude, r.tracking_rad, r.torque_share);
    out += buf;
  }
  return out;
}

}  // namespace sim
