// sweep: many jobs checked on all cores, a report per job and a summary.
#include <cstdio>
#include <filesystem>
#include <map>

#include "sim/sweep.h"
#include "tools/commands.h"

namespace ginga_cli {

namespace fs = std::filesystem;

namespace {

// Every job of the inputs at each resolution and variability asked, named
// by its file's stem and the overrides (-2, -3 for repeated names).
void expand_sweep(const std::vector<std::string>& inputs, const std::vector<int>& resolutions, const std::string& variability, double seconds,
                  std::vector<retarget::Job>& jobs, std::vector<std::string>& names) {
  const std::vector<int> rs = resolutions.empty() ? std::vector<int>{0} : resolutions;
  std::vector<int> vs = {-1};
  if (variability == "off") vs = {0};
  if (variability == "on") vs = {1};
  if (variability == "both") vs = {0, 1};
  for (const auto& path : retarget::expand_job_lists(inputs)) {
    const retarget::Job base = retarget::load_job(path);
    for (int r : rs)
      for (int v : vs) {
        retarget::Job j = base;
        std::string name = fs::path(path).stem().string();
        if (r) j.resolution = r, name += ".r" + std::to_string(r);
        if (v >= 0) j.variability = v == 1, name += v ? ".var" : ".fixed";
        if (seconds > 0) j.seconds = seconds;
        jobs.push_back(j);
        names.push_back(name);
      }
  }
  // Jobs of one name from different folders get their own reports.
  std::map<std::string, int> seen;
  for (auto& n : names)
    if (const int k = ++seen[n]; k > 1) n += "-" + std::to_string(k);
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("sweep", "Check many jobs on all cores: a report per job, a summary table (exit 1 if any fails)");
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto resolutions = std::make_shared<std::vector<int>>();
  auto variability = std::make_shared<std::string>("job");
  auto seconds = std::make_shared<double>(0);
  auto threads = std::make_shared<int>(0);
  auto out = std::make_shared<std::string>();
  cmd->add_option("JOBS", *inputs, "Job files (scenes/*.yaml), or YAML lists of them (jobs: [a.yaml, b.yaml])")->required()->check(CLI::ExistingFile);
  cmd->add_option("--resolution", *resolutions, "Run every job at each of these resolutions (1 2 4 8)")->check(CLI::IsMember({1, 2, 4, 8}));
  cmd->add_option("--variability", *variability, "job: as each job says; off, on, or both")->capture_default_str()->check(CLI::IsMember({"job", "off", "on", "both"}));
  cmd->add_option("--seconds", *seconds, "Dance length for every job (default: each job's)")->check(CLI::Range(1.0, 600.0));
  cmd->add_option("--threads", *threads, "Threads (default: all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("-o,--output", *out, "Folder for the reports and summary.md / summary.csv")->required();
  cmd->callback([=, &action] {
    action = [=] {
      std::vector<retarget::Job> jobs;
      std::vector<std::string> names;
      expand_sweep(*inputs, *resolutions, *variability, *seconds, jobs, names);
      fs::create_directories(*out);
      std::fprintf(stderr, "sweep: %zu jobs\n", jobs.size());
      const auto results = sim::run_sweep(jobs, names, *threads, [](int done, int total, const sim::JobResult& r) {
        std::fprintf(stderr, "[%3d/%d] %-32s %s  %.1f s\n", done, total, r.name.c_str(), !r.ran ? "ERROR" : r.report.pass ? "PASS" : "FAIL",
                     r.wall_s);
      });
      int failed = 0, errors = 0;
      for (const auto& r : results) {
        if (!r.ran) {
          ++errors;
          std::fprintf(stderr, "ginga: error: %s: %s\n", r.name.c_str(), r.error.c_str());
          continue;
        }
        failed += !r.report.pass;
        tga::write_file_atomic((fs::path(*out) / (r.name + ".check.json")).string(), sim::format_report_json(r.report, r.trajectory, r.job.scene));
      }
      const std::string md = sim::format_sweep_markdown(results);
      tga::write_file_atomic((fs::path(*out) / "summary.md").string(), md);
      tga::write_file_atomic((fs::path(*out) / "summary.csv").string(), sim::format_sweep_csv(results));
      std::printf("%s\n%zu jobs: %zu pass, %d fail, %d input errors -> %s/summary.md, summary.csv\n", md.c_str(), results.size(),
                  results.size() - failed - errors, failed, errors, out->c_str());
      return errors ? kExitUsage : failed ? kExitCheckFailed : kExitOk;
    };
  });
}

}  // namespace ginga_cli
