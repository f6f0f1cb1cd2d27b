// Checking many jobs (ginga sweep, ginga bench check) on all cores: the
// work is opaque here (the application layer retargets and checks each job,
// tools/app/job_run.h); this runs it on threads, makes the summary's rows
// and tables, and splits and merges a sweep over machines.
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "retarget/trajectory_io.h"
#include "sim/sim.h"

namespace sim {

struct JobResult {
  std::string name;  // the job's, with the sweep's overrides
  bool ran = false;  // false: an input error, in `error`
  std::string error;
  CheckReport report;
  retarget::TrajectoryFile trajectory;
  double wall_s = 0;
};

// One job's run: its trajectory and its check; tga::InputError for an
// input error (the job's row says ERROR, the others run on).
struct SweepRun {
  CheckReport report;
  retarget::TrajectoryFile trajectory;
};
using SweepWork = std::function<SweepRun(size_t index)>;
// Called (serialised) as each job ends.
using SweepProgress = std::function<void(int done, int total, const JobResult&)>;

// Runs run_one(i) for every job i of `names` on `threads` threads (0: all
// cores), timed. Results in the jobs' order.
std::vector<JobResult> run_sweep(const std::vector<std::string>& names, int threads, const SweepWork& run_one,
                                 const SweepProgress& progress);

// A job's line in the summary: pass/fail, the failing checks and the
// margins (centre of pressure, ZMP, amplitude kept, tracking, torque).
struct SweepRow {
  std::string name;
  std::string result;             // "pass", "FAIL", or "ERROR" (an input error, in `failed`)
  std::string failed;             // the failing checks, "; "-separated
  double cop_mm = 0, zmp_mm = 0;  // NaN: the run never had a margin
  double amplitude = 1;           // kept: the least over the frames (the trajectory's amplitude_kept)
  double tracking_rad = 0, torque_share = 0;
  double wall_s = 0;  // not in the tables: they compare across machines
};
std::vector<SweepRow> sweep_rows(const std::vector<JobResult>& results);

// Summary tables, a row per job.
std::string format_sweep_markdown(const std::vector<SweepRow>& rows);
std::string format_sweep_csv(const std::vector<SweepRow>& rows);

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
// The files one job of the list read as the shard's machine saw them: a
// label ("robot robots/g1.xml") and its SHA-256 each, so a merge names the
// job and the file that differ between shards.
struct SweepInputs {
  std::string name;
  std::vector<std::pair<std::string, std::string>> files;  // (label, sha256)
};
struct SweepPart {
  static constexpr int kSchemaVersion = 3;
  SweepShard shard;
  size_t jobs_total = 0;
  std::string jobs_sha256;                        // a digest of the whole list: shards of one list agree
  std::vector<std::pair<size_t, SweepRow>> rows;  // by the job's index in the whole list
  std::vector<SweepInputs> inputs;                // every job of the whole list, in order
};
std::string format_sweep_part_json(const SweepPart& part);
SweepPart read_sweep_part(const std::string& path);  // tga::InputError on a malformed file

// The shards' rows in the whole list's order; tga::InputError (naming the
// file) when they are not the shards of one list: a job that read another
// file (naming the job and the file), a different list (digest, job count,
// shard count), a shard or job twice, or a job missing.
std::vector<SweepRow> merge_sweep_parts(const std::vector<SweepPart>& parts, const std::vector<std::string>& paths);

}  // namespace sim
