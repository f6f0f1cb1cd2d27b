// A sweep's shards (sim/sweep.h): which jobs a shard runs, its summary file
// read back, and the merge's checks, on hand-built rows.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "sim/sweep.h"
#include "tga/error.h"

using namespace sim;

namespace {

SweepRow row(const std::string& name, const std::string& result, double cop_mm) {
  SweepRow r;
  r.name = name, r.result = result, r.cop_mm = cop_mm, r.zmp_mm = 2.5, r.amplitude = 0.875, r.tracking_rad = 0.0125,
  r.torque_share = 0.5;
  r.failed = result == "FAIL" ? "CoP on the edge; tracking" : "";
  return r;
}

// Five jobs a..e split 2 ways: shard 1/2 has a, c, e; shard 2/2 b, d.
std::vector<SweepPart> two_shards() {
  const std::vector<SweepRow> rows = {row("a", "pass", 1), row("b", "FAIL", -3), row("c", "pass", 2),
                                      row("d", "pass", std::nan("")), row("e", "ERROR", 0)};
  std::vector<SweepInputs> inputs;
  for (const auto& r : rows)
    inputs.push_back({r.name, {{"job file " + r.name + ".yaml", "11"}, {"robot g1.xml", "22"}}});
  std::vector<SweepPart> parts = {{{1, 2}, 5, "abc123", {}, inputs}, {{2, 2}, 5, "abc123", {}, inputs}};
  for (size_t i = 0; i < rows.size(); ++i) parts[i % 2].rows.emplace_back(i, rows[i]);
  return parts;
}

}  // namespace

TEST_CASE("a shard K/N runs the jobs i with i % N == K - 1") {
  const SweepShard s = parse_sweep_shard("2/3");
  CHECK(s.index == 2);
  CHECK(s.count == 3);
  std::vector<size_t> mine;
  for (size_t i = 0; i < 8; ++i)
    if (s.has(i)) mine.push_back(i);
  CHECK(mine == std::vector<size_t>{1, 4, 7});
  CHECK(parse_sweep_shard("1/1").has(5));
  for (const char* bad : {"0/2", "3/2", "2", "1/0", "1/2x", "a/b", "-1/2", "1/10001", ""})
    CHECK_THROWS_AS(parse_sweep_shard(bad), tga::InputError);
}

TEST_CASE("a shard's summary reads back as written, margins that never were as NaN") {
  const SweepPart part = two_shards()[1];
  const auto path = std::filesystem::temp_directory_path() / "ginga_test_sweep_part.json";
  tga::write_file_atomic(path.string(), format_sweep_part_json(part));
  const SweepPart back = read_sweep_part(path.string());
  std::filesystem::remove(path);
  CHECK(back.shard.index == 2);
  CHECK(back.shard.count == 2);
  CHECK(back.jobs_total == 5);
  CHECK(back.jobs_sha256 == "abc123");
  REQUIRE(back.rows.size() == 2);
  CHECK(back.rows[0].first == 1);
  CHECK(back.rows[1].first == 3);
  CHECK(back.rows[0].second.failed == "CoP on the edge; tracking");
  CHECK(back.rows[0].second.cop_mm == -3);
  CHECK(std::isnan(back.rows[1].second.cop_mm));
  REQUIRE(back.inputs.size() == 5);
  CHECK(back.inputs[1].name == "b");
  CHECK(back.inputs[1].files == part.inputs[1].files);
  CHECK(format_sweep_markdown({back.rows[0].second, back.rows[1].second}) ==
        format_sweep_markdown({part.rows[0].second, part.rows[1].second}));
}

TEST_CASE("merged shards are the whole list's rows in its order") {
  std::vector<SweepPart> parts = two_shards();
  std::swap(parts[0], parts[1]);  // the folders in any order
  const std::vector<SweepRow> rows = merge_sweep_parts(parts, {"s2", "s1"});
  REQUIRE(rows.size() == 5);
  std::string names;
  for (const auto& r : rows) names += r.name;
  CHECK(names == "abcde");
  CHECK(format_sweep_csv(rows).find("b,FAIL,\"CoP on the edge; tracking\",-3.00,2.50,0.875,0.01250,0.500\n") !=
        std::string::npos);
  CHECK(format_sweep_csv(rows).find("d,pass,\"\",undefined,2.50,") != std::string::npos);
}

TEST_CASE("shards that are not one list's do not merge") {
  const std::vector<std::string> paths = {"s1/summary.json", "s2/summary.json"};
  auto parts = two_shards();
  CHECK_THROWS_WITH(merge_sweep_parts({parts[0]}, paths), Catch::Contains("job 1 missing: no summary of shard 2/2"));
  CHECK_THROWS_WITH(merge_sweep_parts({parts[0], parts[0]}, paths), Catch::Contains("shard 1/2 given twice"));
  CHECK_THROWS_AS(merge_sweep_parts({}, {}), tga::InputError);
  SECTION("another list") {
    parts[1].jobs_sha256 = "def456";
    CHECK_THROWS_WITH(merge_sweep_parts(parts, paths),
                      Catch::Contains("s2/summary.json") && Catch::Contains("another job list"));
  }
  SECTION("a job that read another robot file") {
    parts[1].inputs[3].files[1].second = "33";
    CHECK_THROWS_WITH(merge_sweep_parts(parts, paths), Catch::Contains("s2/summary.json") &&
                                                           Catch::Contains("job 3 (d): its robot g1.xml") &&
                                                           Catch::Contains("s1/summary.json"));
  }
  SECTION("another shard count") {
    parts[1].shard.count = 3;
    CHECK_THROWS_WITH(merge_sweep_parts(parts, paths), Catch::Contains("another job list"));
  }
  SECTION("a job in the wrong shard") {
    parts[1].rows[0].first = 2;
    CHECK_THROWS_WITH(merge_sweep_parts(parts, paths), Catch::Contains("job 2 (b) is not one of this shard's jobs"));
  }
  SECTION("a job twice") {
    parts[1].rows[1].first = 1;
    CHECK_THROWS_WITH(merge_sweep_parts(parts, paths), Catch::Contains("job 1 (d) listed twice"));
  }
}

namespace {

// A one-job summary with `fields` in its job's object and `total` jobs.
std::string one_job_summary(const std::string& fields, const std::string& total = "1") {
  std::string inputs = "[";
  for (int i = 0; i < std::stoi(total); ++i) inputs += std::string(i ? ", " : "") + R"({"name": "a", "files": []})";
  return R"({"format": "ginga-sweep-summary", "version": 3, "shard": {"index": 1, "count": 1}, "jobs_sha256": "x",
            "jobs_total": )" +
         total + R"(, "jobs": [{)" + fields + R"(}], "inputs": )" + inputs + "]}";
}

const std::string kJobFields = R"("result": "pass", "failed": "", "cop_margin_mm": 1, "zmp_margin_mm": 1,
    "amplitude": 1, "tracking_rms_rad": 0, "peak_torque_share": 0, "wall_s": 1)";

}  // namespace

TEST_CASE("a summary naming a job by a path, or with no room for its jobs, is refused") {
  const auto path = (std::filesystem::temp_directory_path() / "ginga_test_sweep_bad.json").string();
  tga::write_file_atomic(path, one_job_summary(R"("index": 0, "name": "../escape", )" + kJobFields));
  CHECK_THROWS_WITH(read_sweep_part(path),
                    Catch::Contains("ginga_test_sweep_bad.json") && Catch::Contains("'../escape'"));
  tga::write_file_atomic(path, one_job_summary(R"("index": 0, "name": "a", )" + kJobFields, "0"));
  CHECK_THROWS_WITH(read_sweep_part(path), Catch::Contains("jobs_total"));
  tga::write_file_atomic(path, one_job_summary(R"("index": 0, "name": "a", )" + kJobFields));
  CHECK(read_sweep_part(path).rows.at(0).second.name == "a");
  std::filesystem::remove(path);
}

TEST_CASE("a hostile summary is refused naming the file and the field, never with nlohmann's text") {
  const auto path = (std::filesystem::temp_directory_path() / "ginga_test_sweep_hostile.json").string();
  const auto refused = [&](const std::string& text, const std::string& field) {
    tga::write_file_atomic(path, text);
    CHECK_THROWS_WITH(read_sweep_part(path), Catch::Contains("ginga_test_sweep_hostile.json") &&
                                                 Catch::Contains("field '" + field + "'") &&
                                                 !Catch::Contains("json.exception"));
  };
  const std::string named = R"("name": "a", )" + kJobFields;
  refused(one_job_summary(R"("index": -1, )" + named), "jobs[0].index");
  refused(one_job_summary(R"("index": 18446744073709551615, )" + named), "jobs[0].index");
  refused(one_job_summary(R"("index": "0", )" + named), "jobs[0].index");
  refused(one_job_summary(R"("index": 0.5, )" + named), "jobs[0].index");
  refused(one_job_summary(R"("index": 0, )" + kJobFields), "jobs[0].name");  // missing
  refused(one_job_summary(R"("index": 0, "name": 7, )" + kJobFields), "jobs[0].name");
  refused(one_job_summary(R"("index": 0, "name": "a", "result": "pass", "failed": "")"), "jobs[0].cop_margin_mm");
  const std::string text = one_job_summary(R"("index": 0, )" + named);
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    return t.replace(t.find(from), from.size(), to);
  };
  refused(with(R"("count": 1)", R"("count": 4294967297)"), "shard.count");  // get<int> wrapped it to 1
  refused(with(R"("index": 1, )", R"("index": 2, )"), "shard.index");
  refused(with(R"("jobs_total": 1)", R"("jobs_total": -1)"), "jobs_total");
  refused(with(R"("jobs_sha256": "x")", R"("jobs_sha256": 5)"), "jobs_sha256");
  refused(with(R"("files": [])", R"("files": [{"file": "robot"}])"), "inputs[0].files[0].sha256");
  refused(with(R"("inputs": [)", R"("x": [)"), "inputs");
  std::filesystem::remove(path);
}

TEST_CASE("A sweep runs opaque work on threads: results in order, input errors in their rows", "[sweep]") {
  const std::vector<std::string> names = {"a", "b", "c", "d", "e", "f", "g"};
  std::vector<int> calls(names.size(), 0);
  int progress_calls = 0, last_done = 0;
  const auto results = run_sweep(
      names, 3,
      [&](size_t i) {
        ++calls[i];  // each index is run once, by one thread
        if (i == 2) throw tga::InputError("job c.yaml", 4, "no such scene");
        SweepRun r;
        r.report.pass = i % 2 == 0;
        r.trajectory.nq = static_cast<int>(10 + i);
        return r;
      },
      [&](int done, int total, const JobResult&) {
        ++progress_calls;
        CHECK(total == 7);
        CHECK(done == last_done + 1);  // serialised: one at a time, counted up
        last_done = done;
      });
  REQUIRE(results.size() == names.size());
  CHECK(progress_calls == 7);
  for (size_t i = 0; i < names.size(); ++i) {
    CHECK(calls[i] == 1);
    CHECK(results[i].name == names[i]);
    CHECK(results[i].ran == (i != 2));
    if (i != 2) CHECK(results[i].trajectory.nq == static_cast<int>(10 + i));
    if (i != 2) CHECK(results[i].report.pass == (i % 2 == 0));
  }
  CHECK_THAT(results[2].error, Catch::Contains("c.yaml:4") && Catch::Contains("no such scene"));
  const auto rows = sweep_rows(results);
  CHECK(rows[2].result == "ERROR");
  CHECK(rows[1].result == "FAIL");
  CHECK(rows[0].result == "pass");
}
