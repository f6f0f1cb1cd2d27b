#include "sim/sweep.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "sim/json_file.h"
#include "tga/error.h"

namespace sim {

std::vector<JobResult> run_sweep(const std::vector<std::string>& names, int threads, const SweepWork& run_one,
                                 const SweepProgress& progress) {
  const int n = static_cast<int>(names.size());
  std::vector<JobResult> results(names.size());
  for (size_t i = 0; i < names.size(); ++i) results[i].name = names[i];
  std::atomic<int> next{0};
  int done = 0;
  std::mutex report;
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) {
      JobResult& r = results[static_cast<size_t>(i)];
      const auto t0 = std::chrono::steady_clock::now();
      try {
        SweepRun run = run_one(static_cast<size_t>(i));
        r.report = std::move(run.report), r.trajectory = std::move(run.trajectory);
        r.ran = true;
      } catch (const tga::InputError& e) {
        r.error = e.what();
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

std::vector<SweepRow> sweep_rows(const std::vector<JobResult>& results) {
  std::vector<SweepRow> rows;
  for (const auto& r : results) {
    SweepRow row;
    row.name = r.name, row.wall_s = r.wall_s;
    if (!r.ran) {
      row.result = "ERROR", row.failed = r.error;
    } else {
      row.result = r.report.pass ? "pass" : "FAIL";
      for (const auto& c : r.report.checks)
        if (!c.pass) row.failed += (row.failed.empty() ? "" : "; ") + c.name;
      row.cop_mm = 1000 * r.report.min_cop_margin_m;
      row.zmp_mm = 1000 * r.trajectory.zmp.zmp_margin_after_m;
      row.amplitude = r.trajectory.amplitude_kept;
      for (const auto& c : r.report.checks)
        if (c.name == "tracking") row.tracking_rad = c.value;
      row.torque_share = r.report.peak_torque_share;
    }
    rows.push_back(row);
  }
  return rows;
}

namespace {

// A margin in mm, "undefined" where the run never had one (NaN).
std::string margin_mm(double mm, const char* format) {
  if (!std::isfinite(mm)) return "undefined";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, mm);
  return buf;
}

}  // namespace

std::string format_sweep_markdown(const std::vector<SweepRow>& rows) {
  std::string out =
      "| job | result | failed checks | CoP margin (mm) | ZMP margin (mm) | amplitude | tracking RMS (rad) | peak "
      "torque |\n"
      "|---|---|---|---:|---:|---:|---:|---:|\n";
  char buf[512];
  for (const SweepRow& r : rows) {
    std::snprintf(buf, sizeof buf, "| %s | %s | %s | %s | %s | %.2f | %.4f | %.0f %% |\n", r.name.c_str(),
                  r.result.c_str(), r.failed.empty() ? "-" : r.failed.c_str(), margin_mm(r.cop_mm, "%.1f").c_str(),
                  margin_mm(r.zmp_mm, "%.1f").c_str(), r.amplitude, r.tracking_rad, 100 * r.torque_share);
    out += buf;
  }
  return out;
}

std::string format_sweep_csv(const std::vector<SweepRow>& rows) {
  std::string out =
      "job,result,failed_checks,cop_margin_mm,zmp_margin_mm,amplitude,tracking_rms_rad,peak_torque_share\n";
  char buf[512];
  for (SweepRow r : rows) {
    std::replace(r.failed.begin(), r.failed.end(), ',', ';');
    std::replace(r.failed.begin(), r.failed.end(), '"', '\'');
    std::snprintf(buf, sizeof buf, "%s,%s,\"%s\",%s,%s,%.3f,%.5f,%.3f\n", r.name.c_str(), r.result.c_str(),
                  r.failed.c_str(), margin_mm(r.cop_mm, "%.2f").c_str(), margin_mm(r.zmp_mm, "%.2f").c_str(),
                  r.amplitude, r.tracking_rad, r.torque_share);
    out += buf;
  }
  return out;
}

namespace {
constexpr int kMaxShards = 10000;
constexpr size_t kMaxSweepJobs = 1000000;  // a summary's bound, far above any sweep's
}  // namespace

SweepShard parse_sweep_shard(const std::string& text) {
  SweepShard s;
  char slash = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &s.index, &slash, &s.count, &rest) != 3 || slash != '/' || s.count < 1 ||
      s.count > kMaxShards || s.index < 1 || s.index > s.count)
    throw tga::InputError("--shard", 0,
                          "'" + text + "': expected K/N with 1 <= K <= N <= " + std::to_string(kMaxShards));
  return s;
}

namespace {

constexpr const char* kSweepFormat = "ginga-sweep-summary";

// NaN (no margin) as null: JSON has no NaN.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

std::string format_sweep_part_json(const SweepPart& part) {
  nlohmann::json jobs = nlohmann::json::array(), inputs = nlohmann::json::array();
  for (const auto& [index, r] : part.rows) {
    nlohmann::json row = {{"index", index}, {"name", r.name}, {"result", r.result}, {"failed", r.failed}};
    for (const auto& [key, value] : {std::pair{"cop_margin_mm", r.cop_mm},
                                     {"zmp_margin_mm", r.zmp_mm},
                                     {"amplitude", r.amplitude},
                                     {"tracking_rms_rad", r.tracking_rad},
                                     {"peak_torque_share", r.torque_share},
                                     {"wall_s", r.wall_s}})
      row[key] = number(value);
    jobs.push_back(std::move(row));
  }
  for (const SweepInputs& in : part.inputs) {
    nlohmann::json files = nlohmann::json::array();
    for (const auto& [label, sha] : in.files) files.push_back({{"file", label}, {"sha256", sha}});
    inputs.push_back({{"name", in.name}, {"files", files}});
  }
  const nlohmann::json j = {{"format", kSweepFormat},
                            {"version", SweepPart::kSchemaVersion},
                            {"shard", {{"index", part.shard.index}, {"count", part.shard.count}}},
                            {"jobs_total", part.jobs_total},
                            {"jobs_sha256", part.jobs_sha256},
                            {"jobs", jobs},
                            {"inputs", inputs}};
  return j.dump(1) + "\n";
}

namespace {

// Every field typed and range-checked; errors name the file and the field.
SweepRow row_of_json(const JsonObject& o) {
  const auto num = [&](const char* key) { return o.at(key).is_null() ? std::nan("") : o.number(key); };
  SweepRow r;
  r.name = o.string("name"), r.result = o.string("result"), r.failed = o.string("failed");
  if (r.result != "pass" && r.result != "FAIL" && r.result != "ERROR")
    o.fail("result", "'" + r.result + "': expected pass, FAIL or ERROR");
  // The name is a report's file name in the shard's folder: no path.
  if (r.name.empty() || r.name[0] == '.' || r.name.find('/') != std::string::npos)
    o.fail("name", "'" + r.name + "': expected a job name (no '/', not starting with '.')");
  r.cop_mm = num("cop_margin_mm"), r.zmp_mm = num("zmp_margin_mm"), r.amplitude = num("amplitude");
  r.tracking_rad = num("tracking_rms_rad"), r.torque_share = num("peak_torque_share"), r.wall_s = num("wall_s");
  return r;
}

SweepInputs inputs_of_json(const JsonObject& o) {
  SweepInputs in{o.string("name"), {}};
  const nlohmann::json& files = o.array("files");
  for (size_t i = 0; i < files.size(); ++i) {
    const JsonObject f(files[i], o.path(), o.field("files") + "[" + std::to_string(i) + "]");
    in.files.emplace_back(f.string("file"), f.string("sha256"));
  }
  return in;
}

// A list of objects, each read by `read` with its place in the errors.
template <class Read>
void each_object(const JsonObject& top, const std::string& key, Read read) {
  const nlohmann::json& a = top.array(key);
  for (size_t i = 0; i < a.size(); ++i) read(JsonObject(a[i], top.path(), key + "[" + std::to_string(i) + "]"));
}

}  // namespace

SweepPart read_sweep_part(const std::string& path) {
  const nlohmann::json j = read_versioned_json(path, kSweepFormat, SweepPart::kSchemaVersion, "ginga sweep summary");
  const JsonObject top(j, path);
  SweepPart p;
  const JsonObject shard = top.object("shard");
  p.shard.count = static_cast<int>(shard.integer("count", 1, kMaxShards));
  p.shard.index = static_cast<int>(shard.integer("index", 1, p.shard.count));
  p.jobs_total = static_cast<size_t>(top.integer("jobs_total", 0, static_cast<long long>(kMaxSweepJobs)));
  p.jobs_sha256 = top.string("jobs_sha256");
  each_object(top, "jobs", [&](const JsonObject& e) {
    const auto index = static_cast<size_t>(e.integer("index", 0, static_cast<long long>(kMaxSweepJobs) - 1));
    p.rows.emplace_back(index, row_of_json(e));
  });
  each_object(top, "inputs", [&](const JsonObject& e) { p.inputs.push_back(inputs_of_json(e)); });
  if (p.rows.size() > p.jobs_total) top.fail("jobs_total", "must be at least the number of its jobs");
  if (p.inputs.size() != p.jobs_total) top.fail("inputs", "must list every job of the list (jobs_total)");
  return p;
}

namespace {

// The first job of `p` that read another file than in `first`: its
// description, or "" when every job read the same files.
std::string other_input(const SweepPart& p, const SweepPart& first, const std::string& first_path) {
  for (size_t i = 0; i < p.inputs.size() && i < first.inputs.size(); ++i) {
    const SweepInputs &a = p.inputs[i], &b = first.inputs[i];
    const std::string job = "job " + std::to_string(i) + " (" + a.name + ")";
    if (a.name != b.name) return job + " is " + b.name + " in " + first_path;
    for (size_t f = 0; f < a.files.size(); ++f)
      if (f >= b.files.size() || a.files[f].second != b.files[f].second)
        return job + ": its " + a.files[f].first + " is not the file the shard of " + first_path +
               " read (another SHA-256)";
    if (b.files.size() > a.files.size()) return job + ": it read fewer files than in " + first_path;
  }
  return "";
}

}  // namespace

std::vector<SweepRow> merge_sweep_parts(const std::vector<SweepPart>& parts, const std::vector<std::string>& paths) {
  if (parts.empty()) throw tga::InputError("sweep merge", 0, "no sweep summaries to merge");
  const auto path = [&](size_t k) { return k < paths.size() ? paths[k] : "shard " + std::to_string(k + 1); };
  const SweepPart& first = parts[0];
  std::vector<int> shard_seen(static_cast<size_t>(first.shard.count), 0);
  std::vector<std::optional<SweepRow>> rows(first.jobs_total);
  for (size_t k = 0; k < parts.size(); ++k) {
    const SweepPart& p = parts[k];
    if (p.jobs_total != first.jobs_total || p.shard.count != first.shard.count)
      throw tga::InputError(path(k), 0,
                            "a shard of another job list than " + path(0) + " (its job count or shard count differ)");
    if (const std::string other = other_input(p, first, path(0)); !other.empty())
      throw tga::InputError(path(k), 0, other + ": not merged");
    if (p.jobs_sha256 != first.jobs_sha256)
      throw tga::InputError(path(k), 0, "a shard of another job list than " + path(0) + " (its jobs differ)");
    if (shard_seen[static_cast<size_t>(p.shard.index - 1)]++)
      throw tga::InputError(
          path(k), 0, "shard " + std::to_string(p.shard.index) + "/" + std::to_string(p.shard.count) + " given twice");
    for (const auto& [index, r] : p.rows) {
      if (index >= rows.size() || !p.shard.has(index))
        throw tga::InputError(path(k), 0,
                              "job " + std::to_string(index) + " (" + r.name + ") is not one of this shard's jobs");
      if (rows[index])
        throw tga::InputError(path(k), 0, "job " + std::to_string(index) + " (" + r.name + ") listed twice");
      rows[index] = r;
    }
  }
  std::vector<SweepRow> out;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i]) {
      const SweepShard s{static_cast<int>(i % static_cast<size_t>(first.shard.count)) + 1, first.shard.count};
      throw tga::InputError("sweep merge", 0,
                            "job " + std::to_string(i) + " missing: no summary of shard " + std::to_string(s.index) +
                                "/" + std::to_string(s.count));
    }
    out.push_back(*rows[i]);
  }
  return out;
}

}  // namespace sim
