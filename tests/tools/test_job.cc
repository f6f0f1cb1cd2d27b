#include <catch2/catch.hpp>
#include <fstream>

#include "test_util.h"
#include "tools/app/job.h"
#include "tools/app/job_run.h"

using namespace ginga_app;
using retarget::FootMode;

TEST_CASE("Job files: every shipped job loads and paths resolve", "[job]") {
  for (const char* name : {"samba_mini", "charleston_mini", "samba_h", "charleston_h"}) {
    const Job j = load_job(std::string(GINGA_SOURCE_DIR) + "/scenes/" + name + ".yaml");
    CHECK(std::filesystem::exists(j.robot));
    CHECK(std::filesystem::exists(j.scene));
    CHECK(j.mode == FootMode::planted);
    CHECK(j.resolution == 4);
  }
}

TEST_CASE("Bad job files are clear errors", "[job]") {
  const auto dir = test_util::temp_dir("jobs");
  auto err = [&](const std::string& text) {
    std::ofstream(dir / "job.yaml") << text;
    return test_util::error_of([&] { load_job((dir / "job.yaml").string()); });
  };
  const std::string robot = "robot: " + std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/ginga_mini.xml\n";
  CHECK(err("dance: {reference: samba}\n" + robot) == "no error");
  CHECK_THAT(err(robot), Catch::Contains("missing map 'dance'"));
  CHECK_THAT(err("dance: {reference: tango}\n" + robot),
             Catch::Contains("job.yaml:1:") && Catch::Contains("dance.reference"));
  CHECK_THAT(err("dance: {reference: samba, model: m.yaml}\n" + robot), Catch::Contains("exactly one of"));
  CHECK_THAT(err("dance: {reference: samba, resolution: 3}\n" + robot), Catch::Contains("dance.resolution"));
  CHECK_THAT(err("dance: {reference: samba, seconds: abc}\n" + robot), Catch::Contains("dance.seconds"));
  CHECK_THAT(err("dance: {reference: samba}\n"), Catch::Contains("missing field 'robot'"));
  CHECK_THAT(err("dance: {reference: samba}\nrobot: nowhere.xml\n"), Catch::Contains("does not exist"));
  CHECK_THAT(err("dance: {reference: samba}\n" + robot + "mode: dance\n"), Catch::Contains("field 'mode'"));
  CHECK_THAT(err("dance: {reference: samba}\n" + robot + "balance: maybe\n"),
             Catch::Contains("field 'balance': expected one of zmp, off"));
}

TEST_CASE("Job physics and gains are read and checked", "[job]") {
  const auto dir = test_util::temp_dir("jobs_physics");
  const std::string robot = "robot: " + std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/ginga_mini.xml\n";
  const std::string base = "dance: {reference: samba}\n" + robot;
  std::ofstream(dir / "ok.yaml") << base << "physics: {timestep: 0.001, integrator: RK4, solver: CG, iterations: 50}\n"
                                 << "gains:\n  l_knee: [40, 1.5]\n";
  const Job j = load_job((dir / "ok.yaml").string());
  CHECK(j.timestep_s == 0.001);
  CHECK(j.integrator == Integrator::rk4);
  CHECK(j.solver == Solver::cg);
  CHECK(j.solver_iterations == 50);
  REQUIRE(j.gains.count("l_knee"));
  CHECK(j.gains.at("l_knee") == std::pair<double, double>{40, 1.5});
  auto err = [&](const std::string& text) {
    std::ofstream(dir / "job.yaml") << base << text;
    return test_util::error_of([&] { load_job((dir / "job.yaml").string()); });
  };
  CHECK_THAT(err("physics: {timestep: 0.5}\n"), Catch::Contains("physics.timestep"));
  CHECK_THAT(err("physics: {integrator: leapfrog}\n"),
             Catch::Contains("field 'physics.integrator': expected one of Euler, RK4, implicit"));
  CHECK_THAT(err("physics: {solver: magic}\n"),
             Catch::Contains("field 'physics.solver': expected one of PGS, CG, Newton"));
  // Empty names keep the scene's.
  std::ofstream(dir / "empty.yaml") << base << "physics: {integrator: '', solver: ''}\n";
  const Job e = load_job((dir / "empty.yaml").string());
  CHECK_FALSE(e.integrator);
  CHECK_FALSE(e.solver);
  CHECK_THAT(err("gains:\n  l_knee: [40]\n"), Catch::Contains("job.yaml:4:") && Catch::Contains("gains.l_knee"));
  CHECK_THAT(err("gains:\n  l_knee: [-1, 2]\n"), Catch::Contains("gains.l_knee"));
}

TEST_CASE("Job lists expand to the files they name, relative to the list", "[job]") {
  const std::string list = std::string(GINGA_SOURCE_DIR) + "/scenes/jobs.yaml";
  const auto jobs = expand_job_lists({list, std::string(GINGA_SOURCE_DIR) + "/scenes/samba_mini.yaml"});
  REQUIRE(jobs.size() == 5);
  for (const auto& j : jobs) CHECK(std::filesystem::exists(j));
  CHECK(std::filesystem::path(jobs[0]).filename() == "samba_mini.yaml");
  CHECK(std::filesystem::path(jobs[4]).filename() == "samba_mini.yaml");
}

TEST_CASE("The sweep digest changes with the hardware.yaml beside the robot", "[job]") {
  const auto dir = test_util::temp_dir("sweep-hardware");
  std::ofstream(dir / "robot.xml")
      << "<mujoco><worldbody><body><freejoint/><geom size=\".1\"/></body></worldbody></mujoco>\n";
  std::ofstream(dir / "job.yaml") << "# the job's own bytes\n";
  std::ofstream(dir / "hardware.yaml") << "robot: ball\ncontrol_rate_hz: 500\n";
  Job job;
  job.path = (dir / "job.yaml").string();
  job.robot = job.scene = (dir / "robot.xml").string();
  const std::vector<Job> jobs = {job, job};
  const std::vector<std::string> names = {"a", "b"};
  const auto inputs = sweep_job_inputs(jobs, names);
  REQUIRE(inputs.size() == 2);
  bool named = false;
  for (const auto& [label, sha] : inputs[0].files) named = named || label == "hardware hardware.yaml";
  CHECK(named);
  CHECK(inputs[1].files == inputs[0].files);  // the second job's digests are the first's (hashed once)
  const std::string before = sweep_jobs_digest(jobs, inputs);
  std::ofstream(dir / "hardware.yaml") << "robot: ball\ncontrol_rate_hz: 250\n";
  CHECK(sweep_jobs_digest(jobs, sweep_job_inputs(jobs, names)) != before);
}

TEST_CASE("A job's check reads the hardware.yaml beside its map when the robot has none", "[job]") {
  // A third-party MJCF kept elsewhere, its map and limits in a models/NAME/ of their own.
  const auto dir = test_util::temp_dir("job-hardware");
  std::filesystem::create_directories(dir / "third_party");
  std::filesystem::create_directories(dir / "limits");
  std::ofstream(dir / "third_party" / "robot.xml")
      << "<mujoco><worldbody><body><freejoint/><geom size=\".1\"/></body></worldbody></mujoco>\n";
  std::ofstream(dir / "limits" / "hardware.yaml") << "robot: ball\ncontrol_rate_hz: 500\n";
  Job job;
  job.robot = (dir / "third_party" / "robot.xml").string();
  job.map = (dir / "limits" / "tga_map.yaml").string();
  const sim::SimOptions o = options_of_job(job);
  REQUIRE(o.hardware);
  CHECK(std::filesystem::equivalent(o.hardware->path, dir / "limits" / "hardware.yaml"));
}
