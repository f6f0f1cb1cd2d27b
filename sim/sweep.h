// Checking many jobs (ginga sweep, ginga bench check): each job retargeted
// and checked, on all cores. One mjModel per scene (with the job's physics)
// shared by every run on it; each run owns its mjData.
#pragma once
#include <functional>
#include <string>
#include <utility>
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
  CheckReport report;
  retarget::TrajectoryFile trajectory;
  double wall_s = 0;
};

// Runs every job on `threads` threads (0: all cores); `progress` is called
// (serialised) as each job ends. Results in the jobs' order.
std::vector<JobResult> run_sweep(const std::vector<retarget::Job>& jobs, const std::vector<std::string>& names,
                                 int threads,
                                 const std::function<void(int done, int total, const JobResult&)>& progress);

// A job's line in the summary: pass/fail, the failing checks and the
// margins (centre of pressure, ZMP, amplitude kept, tracking, torque).
struct SweepRow {
  std::string name;
  std::string result;             // "pass", "FAIL", or "ERROR" (an input error, in `failed`)
  std::string failed;             // the failing checks, "; "-separated
  double cop_mm = 0, zmp_mm = 0;  // NaN: the run never had a margin
  double amplitude = 1, tracking_rad = 0, torque_share = 0;
  double wall_s = 0;  // not in the tables: they compare across machines
};
std::vector<SweepRow> sweep_rows(const std::vector<JobResult>& results);

// Summary tables, a row per job.
std::string format_sweep_markdown(const std::vector<SweepRow>& rows);
std::string format_sweep_csv(const std::vector<SweepRow>& rows);
std::string format_sweep_markdown(const std::vector<JobResult>& results);
std::string format_sweep_csv(const std::vector<JobResult>& results);

// A sweep split over machines (a CI matrix, a Slurm array): shard K of N
// runs the jobs i (0-based, in the expanded list's order) with i % N == K - 1.
struct SweepShard {
  int index = 1, count = 1;  // K, N; 1/1 is the whole list
  bool has(size_t job) const { return static_cast<int>(job % static_cast<size_t>(count)) == index - 1; }
};
// "K/N" with 1 <= K <= N <= 10000; tga::InputError naming `--shard` otherwise.
SweepShard parse_sweep_shard(const std::string& text);

// What a shard ran of which list: every sweep writes it as summary.json
// (format docs/formats.md#sweep-summary), so `ginga sweep merge` can join
// the shards' folders into the one-machine summary.
struct SweepPart {
  static constexpr int kSchemaVersion = 1;
  SweepShard shard;
  size_t jobs_total = 0;
  std::string jobs_sha256;                        // sweep_jobs_digest of the whole list: shards of one list agree
  std::vector<std::pair<size_t, SweepRow>> rows;  // by the job's index in the whole list
};
// The whole expanded list: each job's name, its file's sha256 and the
// overrides (resolution, variability, seconds), in order.
std::string sweep_jobs_digest(const std::vector<retarget::Job>& jobs, const std::vector<std::string>& names);
std::string format_sweep_part_json(const SweepPart& part);
SweepPart read_sweep_part(const std::string& path);  // tga::InputError on a malformed file

// The shards' rows in the whole list's order; tga::InputError (naming the
// file) when they are not the shards of one list: a different list (digest,
// job count, shard count), a shard or job twice, or a job missing.
std::vector<SweepRow> merge_sweep_parts(const std::vector<SweepPart>& parts, const std::vector<std::string>& paths);

}  // namespace sim
