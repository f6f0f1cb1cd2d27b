// sweep: many jobs checked on all cores, a report per job and a summary.
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "sim/export.h"
#include "sim/sweep.h"
#include "tga/output.h"
#include "tools/app/job_run.h"
#include "tools/commands.h"

namespace ginga_cli {

namespace fs = std::filesystem;

namespace {

// Every job of the inputs at each resolution and variability asked, named
// by its file's stem and the overrides (-2, -3 for repeated names).
void expand_sweep(const std::vector<std::string>& inputs, const std::vector<int>& resolutions,
                  const std::string& variability, double seconds, std::vector<ginga_app::Job>& jobs,
                  std::vector<std::string>& names) {
  const std::vector<int> rs = resolutions.empty() ? std::vector<int>{0} : resolutions;
  std::vector<int> vs = {-1};
  if (variability == "off") vs = {0};
  if (variability == "on") vs = {1};
  if (variability == "both") vs = {0, 1};
  for (const auto& path : ginga_app::expand_job_lists(inputs)) {
    const ginga_app::Job base = ginga_app::load_job(path);
    for (int r : rs)
      for (int v : vs) {
        ginga_app::Job j = base;
        std::string name = fs::path(path).stem().string();
        if (r) j.resolution = r, name += ".r" + std::to_string(r);
        if (v >= 0) j.variability = v == 1, name += v ? ".var" : ".fixed";
        if (seconds > 0) j.seconds = seconds;
        jobs.push_back(j);
        names.push_back(name);
      }
  }
  // Jobs of one name from different folders get their own reports: the
  // next free NAME-2, NAME-3, ... (a job may itself be named NAME-2).
  std::set<std::string> taken(names.begin(), names.end()), given;
  for (auto& n : names) {
    if (given.insert(n).second) continue;
    int k = 2;
    while (taken.count(n + "-" + std::to_string(k))) ++k;
    n += "-" + std::to_string(k);
    taken.insert(n), given.insert(n);
  }
}

// The summary of `rows` into `out` (summary.md, .csv, .json), the table
// printed; exit 2 on input errors, 1 if a job failed.
int write_sweep_summary(const std::string& out, const sim::SweepPart& part) {
  std::vector<sim::SweepRow> rows;
  for (const auto& [index, r] : part.rows) rows.push_back(r);
  const std::string md = sim::format_sweep_markdown(rows);
  tga::write_files_atomic({{(fs::path(out) / "summary.md").string(), md},
                           {(fs::path(out) / "summary.csv").string(), sim::format_sweep_csv(rows)},
                           {(fs::path(out) / "summary.json").string(), sim::format_sweep_part_json(part)}});
  int failed = 0, errors = 0;
  for (const auto& r : rows) errors += r.result == "ERROR", failed += r.result == "FAIL";
  const std::string shard = part.shard.count > 1 ? " (shard " + std::to_string(part.shard.index) + "/" +
                                                       std::to_string(part.shard.count) + ")"
                                                 : "";
  std::printf("%s\n%zu jobs%s: %zu pass, %d fail, %d input errors -> %s/summary.md, summary.csv\n", md.c_str(),
              rows.size(), shard.c_str(), rows.size() - failed - errors, failed, errors, out.c_str());
  return errors ? kExitUsage : failed ? kExitCheckFailed : kExitOk;
}

// One shard of the expanded list (1/1: all of it): its reports and summary.
int run_sweep_shard(const std::vector<ginga_app::Job>& all_jobs, const std::vector<std::string>& all_names,
                    sim::SweepShard shard, int threads, const std::string& out) {
  const std::vector<sim::SweepInputs> inputs = ginga_app::sweep_job_inputs(all_jobs, all_names);
  sim::SweepPart part{shard, all_jobs.size(), ginga_app::sweep_jobs_digest(all_jobs, inputs), {}, inputs};
  std::vector<ginga_app::Job> jobs;
  std::vector<std::string> names;
  std::vector<size_t> index;
  for (size_t i = 0; i < all_jobs.size(); ++i)
    if (shard.has(i)) jobs.push_back(all_jobs[i]), names.push_back(all_names[i]), index.push_back(i);
  fs::create_directories(out);
  std::fprintf(stderr, "sweep: %zu jobs\n", jobs.size());
  const auto results = ginga_app::run_jobs(jobs, names, threads, [](int done, int total, const sim::JobResult& r) {
    const char* verdict = !r.ran ? "ERROR" : r.report.pass ? "PASS" : "FAIL";
    std::fprintf(stderr, "[%3d/%d] %-32s %s  %.1f s\n", done, total, r.name.c_str(), verdict, r.wall_s);
  });
  for (size_t k = 0; k < results.size(); ++k) {
    const sim::JobResult& r = results[k];
    if (!r.ran) {
      std::fprintf(stderr, "ginga: error: %s: %s\n", r.name.c_str(), r.error.c_str());
      continue;
    }
    tga::write_file_atomic((fs::path(out) / (r.name + ".check.json")).string(),
                           sim::format_report_json(r.report, r.trajectory, jobs[k].scene));
  }
  const auto rows = sim::sweep_rows(results);
  for (size_t k = 0; k < rows.size(); ++k) part.rows.emplace_back(index[k], rows[k]);
  return write_sweep_summary(out, part);
}

// A row's verdict is its report's: an edited summary cannot turn a FAIL
// into a pass (the report's digest says whether it was edited).
void require_report_agrees(const std::string& path, const sim::SweepRow& row) {
  const sim::CheckReportSummary r = sim::read_check_report(path);
  if (!r.digest_ok || !r.inconsistent.empty())
    throw tga::InputError(path, 0, "the report was edited after ginga wrote it: not merged");
  if (r.pass != (row.result == "pass"))
    throw tga::InputError(path, 0,
                          "the shard's summary says '" + row.result + "', its report says " +
                              (r.pass ? "pass" : "FAIL") + ": not merged");
}

// ginga sweep merge: the shards' folders joined into the one-machine
// sweep's folder (reports copied, summaries of the whole list).
int merge_sweeps(const std::vector<std::string>& dirs, const std::string& out) {
  std::vector<sim::SweepPart> parts;
  std::vector<std::string> paths;
  for (const auto& d : dirs) {
    paths.push_back((fs::path(d) / "summary.json").string());
    parts.push_back(sim::read_sweep_part(paths.back()));
  }
  const std::vector<sim::SweepRow> rows = sim::merge_sweep_parts(parts, paths);
  std::vector<fs::path> reports(rows.size());  // the report of job i, in the folder of the shard that ran it
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].result == "ERROR") continue;
    for (size_t k = 0; k < parts.size(); ++k)
      if (parts[k].shard.has(i)) reports[i] = fs::path(dirs[k]) / (rows[i].name + ".check.json");
    require_report_agrees(reports[i].string(), rows[i]);
  }
  fs::create_directories(out);
  sim::SweepPart whole{{1, 1}, parts[0].jobs_total, parts[0].jobs_sha256, {}, parts[0].inputs};
  for (size_t i = 0; i < rows.size(); ++i) {
    whole.rows.emplace_back(i, rows[i]);
    if (rows[i].result != "ERROR")
      tga::write_file_atomic((fs::path(out) / reports[i].filename()).string(), tga::read_file(reports[i].string()));
  }
  return write_sweep_summary(out, whole);
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "sweep", "Check many jobs on all cores: a report per job, a summary table (exit 1 if any fails)");
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto resolutions = std::make_shared<std::vector<int>>();
  auto variability = std::make_shared<std::string>("job");
  auto seconds = std::make_shared<double>(0);
  auto threads = std::make_shared<int>(0);
  auto out = std::make_shared<std::string>();
  auto shard = std::make_shared<std::string>("1/1");
  // Not ->required(): `ginga sweep merge` takes neither.
  cmd->add_option("JOBS", *inputs, "Job files (scenes/*.yaml), or YAML lists of them (jobs: [a.yaml, b.yaml])")
      ->check(CLI::ExistingFile);
  cmd->add_option("--resolution", *resolutions, "Run every job at each of these resolutions (1 2 4 8)")
      ->check(CLI::IsMember({1, 2, 4, 8}));
  cmd->add_option("--variability", *variability, "job: as each job says; off, on, or both")
      ->capture_default_str()
      ->check(CLI::IsMember({"job", "off", "on", "both"}));
  cmd->add_option("--seconds", *seconds, "Dance length for every job (default: each job's)")
      ->check(CLI::Range(1.0, 600.0));
  cmd->add_option("--threads", *threads, "Threads (default: all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("--shard", *shard,
                  "Run shard K of N: the jobs i (0-based) with i % N == K - 1 (merge the folders with sweep merge)")
      ->capture_default_str();
  cmd->add_option("-o,--output", *out, "Folder for the reports and summary.md / summary.csv / summary.json");
  auto* merge = cmd->add_subcommand("merge",
                                    "Join the folders of a sweep's shards into the one-machine sweep's (exit 1 if a "
                                    "job failed, 2 if the shards do not add up)");
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto merged = std::make_shared<std::string>();
  merge->add_option("DIRS", *dirs, "The shards' output folders (each with its summary.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  merge->add_option("-o,--output", *merged, "Folder for the merged reports and summaries")->required();
  merge->callback([=, &action] { action = [=] { return merge_sweeps(*dirs, *merged); }; });
  cmd->callback([=, &action] {
    if (merge->parsed()) return;
    if (inputs->empty()) throw CLI::RequiredError("JOBS");
    if (out->empty()) throw CLI::RequiredError("--output");
    action = [=] {
      const sim::SweepShard k = sim::parse_sweep_shard(*shard);
      std::vector<ginga_app::Job> jobs;
      std::vector<std::string> names;
      expand_sweep(*inputs, *resolutions, *variability, *seconds, jobs, names);
      return run_sweep_shard(jobs, names, k, *threads, *out);
    };
  });
}

}  // namespace ginga_cli
