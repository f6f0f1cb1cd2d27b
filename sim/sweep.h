// Checking many jobs (ginga sweep, ginga bench check): each job retargeted
// and checked, on all cores. One mjModel per scene (with the job's physics)
// shared by every run on it; each run owns its mjData.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "retarget/job.h"
#include "sim/sim.h"

namespace sim {

// The job's scene with its physics options applied (timestep, integrator,
// solver, iterations); tga::InputError for a job without a scene.
retarget::ModelPtr load_scene(const retarget::Job& job);
// The check's options from a job: control rate, gains.
SimOptions options_of_job(const retarget::Job& job);

struct JobResult {
  std::string name;  // the job file's stem, with the sweep's overrides
  retarget::Job job;
  bool ran = false;  // false: an input error, in `error`
  std::string error;
  BalanceReport report;
  retarget::TrajectoryFile trajectory;
  double wall_s = 0;
};

// Runs every job on `threads` threads (0: all cores); `progress` is called
// (serialised) as each job ends. Results in the jobs' order.
std::vector<JobResult> run_sweep(const std::vector<retarget::Job>& jobs, const std::vector<std::string>& names, int threads,
                                 const std::function<void(int done, int total, const JobResult&)>& progress);

// Summary tables: one row per job with pass/fail, the failing checks and
// the margins (centre of pressure, ZMP, amplitude kept, tracking, torque).
std::string format_sweep_markdown(const std::vector<JobResult>& results);
std::string format_sweep_csv(const std::vector<JobResult>& results);

}  // namespace sim
