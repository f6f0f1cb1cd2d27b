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
      row.amplitude = r.trajectory.zmp.amplitude;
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
  nlohmann::json jobs = nlohmann::json::array();
  for (const auto& [index, r] : part.rows)
    jobs.push_back({{"index", index},
                    {"name", r.name},
                    {"result", r.result},
                    {"failed", r.failed},
                    {"cop_margin_mm", number(r.cop_mm)},
                    {"zmp_margin_mm", number(r.zmp_mm)},
                    {"amplitude", number(r.amplitude)},
                    {"tracking_rms_rad", number(r.tracking_rad)},
                    {"peak_torque_share", number(r.torque_share)},
                    {"wall_s", number(r.wall_s)}});
  const nlohmann::json j = {{"format", kSweepFormat},
                            {"version", SweepPart::kSchemaVersion},
                            {"shard", {{"index", part.shard.index}, {"count", part.shard.count}}},
                            {"jobs_total", part.jobs_total},
                            {"jobs_sha256", part.jobs_sha256},
                            {"jobs", jobs}};
  return j.dump(1) + "\n";
}

namespace {

SweepRow row_of_json(const nlohmann::json& j) {
  const auto num = [&](const char* key) { return j.at(key).is_null() ? std::nan("") : j.at(key).get<double>(); };
  SweepRow r;
  r.name = j.at("name").get<std::string>(), r.result = j.at("result").get<std::string>(),
  r.failed = j.at("failed").get<std::string>();
  if (r.result != "pass" && r.result != "FAIL" && r.result != "ERROR")
    throw std::out_of_range("result '" + r.result + "': expected pass, FAIL or ERROR");
  // The name is a report's file name in the shard's folder: no path.
  if (r.name.empty() || r.name[0] == '.' || r.name.find('/') != std::string::npos)
    throw std::out_of_range("name '" + r.name + "': expected a job name (no '/', not starting with '.')");
  r.cop_mm = num("cop_margin_mm"), r.zmp_mm = num("zmp_margin_mm"), r.amplitude = num("amplitude");
  r.tracking_rad = num("tracking_rms_rad"), r.torque_share = num("peak_torque_share"), r.wall_s = num("wall_s");
  return r;
}

}  // namespace

SweepPart read_sweep_part(const std::string& path) {
  const nlohmann::json j = read_versioned_json(path, kSweepFormat, SweepPart::kSchemaVersion, "ginga sweep summary");
  SweepPart p;
  try {
    p.shard.index = j.at("shard").at("index").get<int>(), p.shard.count = j.at("shard").at("count").get<int>();
    p.jobs_total = j.at("jobs_total").get<size_t>();
    p.jobs_sha256 = j.at("jobs_sha256").get<std::string>();
    for (const auto& e : j.at("jobs")) p.rows.emplace_back(e.at("index").get<size_t>(), row_of_json(e));
  } catch (const std::exception& e) {  // nlohmann's out_of_range / type_error, a bad result
    throw tga::InputError(path, 0, std::string("malformed sweep summary: ") + e.what());
  }
  if (p.shard.count < 1 || p.shard.count > kMaxShards || p.shard.index < 1 || p.shard.index > p.shard.count)
    throw tga::InputError(path, 0, "field 'shard': expected 1 <= index <= count <= " + std::to_string(kMaxShards));
  if (p.jobs_total > kMaxSweepJobs || p.rows.size() > p.jobs_total)
    throw tga::InputError(
        path, 0, "field 'jobs_total': expected at least its jobs and at most " + std::to_string(kMaxSweepJobs));
  return p;
}

std::vector<SweepRow> merge_sweep_parts(const std::vector<SweepPart>& parts, const std::vector<std::string>& paths) {
  if (parts.empty()) throw tga::InputError("sweep merge", 0, "no sweep summaries to merge");
  const auto path = [&](size_t k) { return k < paths.size() ? paths[k] : "shard " + std::to_string(k + 1); };
  const SweepPart& first = parts[0];
  std::vector<int> shard_seen(static_cast<size_t>(first.shard.count), 0);
  std::vector<std::optional<SweepRow>> rows(first.jobs_total);
  for (size_t k = 0; k < parts.size(); ++k) {
    const SweepPart& p = parts[k];
    if (p.jobs_sha256 != first.jobs_sha256 || p.jobs_total != first.jobs_total || p.shard.count != first.shard.count)
      throw tga::InputError(
          path(k), 0, "a shard of another job list than " + path(0) + " (its jobs, job count or shard count differ)");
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
