// Job files: bounds and unknown keys (issue 15), and the writer ginga dance
// replays from.
#include <catch2/catch.hpp>
#include <fstream>

#include "test_util.h"
#include "tools/app/job.h"

using namespace ginga_app;
using retarget::FootMode;

namespace {
const std::string kRobot = "robot: " + std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/ginga_mini.xml\n";

std::string error_of_job(const std::string& name, const std::string& text) {
  const auto dir = test_util::temp_dir("job_bounds");
  std::ofstream(dir / name) << text;
  return test_util::error_of([&] { load_job((dir / name).string()); });
}
}  // namespace

TEST_CASE("Job values out of range, not finite or of unknown keys are errors naming the field", "[job]") {
  const std::string dance = "dance: {reference: samba, ";
  CHECK_THAT(error_of_job("j.yaml", dance + "seconds: 1e9}\n" + kRobot), Catch::Contains("dance.seconds"));
  CHECK_THAT(error_of_job("j.yaml", dance + "seconds: .inf}\n" + kRobot), Catch::Contains("dance.seconds"));
  CHECK_THAT(error_of_job("j.yaml", dance + "bpm: 1e9}\n" + kRobot), Catch::Contains("dance.bpm"));
  CHECK_THAT(error_of_job("j.yaml", dance + "bpm: .nan}\n" + kRobot), Catch::Contains("dance.bpm"));
  CHECK_THAT(error_of_job("j.yaml", dance + "bpm: -5}\n" + kRobot), Catch::Contains("dance.bpm"));
  CHECK_THAT(error_of_job("j.yaml", dance + "amplitud: 0.5}\n" + kRobot),
             Catch::Contains("unknown field 'dance.amplitud'") && Catch::Contains("dance.amplitude"));
  const std::string ok = "dance: {reference: samba}\n" + kRobot;
  CHECK_THAT(error_of_job("j.yaml", ok + "control_rate_hz: 0\n"),
             Catch::Contains("j.yaml:3:") && Catch::Contains("control_rate_hz"));
  CHECK_THAT(error_of_job("j.yaml", ok + "velocity_limit_rad_s: .nan\n"), Catch::Contains("velocity_limit_rad_s"));
  CHECK_THAT(error_of_job("j.yaml", ok + "velocity_limit_rad_s: 0\n"), Catch::Contains("velocity_limit_rad_s"));
  CHECK_THAT(error_of_job("j.yaml", ok + "gains:\n  l_knee: [.inf, .inf]\n"), Catch::Contains("gains.l_knee"));
  CHECK_THAT(error_of_job("j.yaml", ok + "scnee: x.xml\n"),
             Catch::Contains("unknown field 'scnee'") && Catch::Contains("'scene'"));
  CHECK_THAT(error_of_job("j.yaml", ok + "physics: {timestep: 0.001, solvr: CG}\n"), Catch::Contains("physics.solvr"));
  CHECK_THAT(error_of_job("list.yaml", "jobs: []\n"), Catch::Contains("a list of jobs"));
  // Found by the job fuzzer: keys and values of unexpected kinds are one-line errors, not yaml-cpp's exceptions.
  CHECK_THAT(error_of_job("j.yaml", ok + "gains:\n  ? [a, b]\n  : [1, 2]\n"), Catch::Contains("j.yaml:"));
  CHECK_THAT(error_of_job("j.yaml", ok + "? {x: 1}\n: 2\n"), Catch::Contains("expected a field name"));
  CHECK_THAT(error_of_job("j.yaml", "dance: {reference: samba, beats: [1, 2]}\n" + kRobot),
             Catch::Contains("dance.beats"));
  const auto dir = test_util::temp_dir("job_lists");
  std::ofstream(dir / "list.yaml") << "jobs: []\n";
  CHECK_THAT(test_util::error_of([&] { expand_job_lists({(dir / "list.yaml").string()}); }),
             Catch::Contains("the list is empty"));
}

TEST_CASE("format_job reads back as the same job, paths relative to its folder", "[job]") {
  const auto dir = test_util::temp_dir("job_format");
  std::ofstream(dir / "take.bvh") << "";
  std::ofstream(dir / "song.wav") << "";
  Job j;
  j.recording = (dir / "take.bvh").string();
  j.beats = (dir / "song.wav").string();
  j.bpm = 97.25, j.downbeat_s = 0.1, j.audio_offset_s = 6.24, j.sync_clock = false;
  j.beats_per_bar = 3, j.seconds = 12.5, j.resolution = 8, j.variability = true, j.seed = 42, j.amplitude = 0.3;
  j.robot = std::string(GINGA_SOURCE_DIR) + "/models/ginga_h/ginga_h.xml";
  j.scene = std::string(GINGA_SOURCE_DIR) + "/scenes/ginga_h_floor.xml";
  j.mode = FootMode::follow, j.balance = BalanceSetting::off, j.control_rate_hz = 1000, j.velocity_limit_rad_s = 4.5;
  const std::string path = (dir / "run.job.yaml").string();
  const std::string text = format_job(j, path);
  CHECK_THAT(text, Catch::Contains("recording: take.bvh") && Catch::Contains("amplitude: 0.3\n"));
  std::ofstream(path) << text;
  const Job r = load_job(path);
  CHECK(r.recording == j.recording);
  CHECK(r.beats == j.beats);
  CHECK(r.bpm == j.bpm);
  CHECK(r.downbeat_s == j.downbeat_s);
  CHECK(r.audio_offset_s == j.audio_offset_s);
  CHECK(r.sync_clock == j.sync_clock);
  CHECK(r.beats_per_bar == 3);
  CHECK(r.seconds == 12.5);
  CHECK(r.resolution == 8);
  CHECK(r.variability);
  CHECK(r.seed == 42);
  CHECK(r.amplitude == 0.3);
  CHECK(std::filesystem::equivalent(r.robot, j.robot));
  CHECK(r.mode == FootMode::follow);
  CHECK(r.balance == BalanceSetting::off);
  CHECK(r.control_rate_hz == 1000);
  CHECK(r.velocity_limit_rad_s == 4.5);
  const auto source = beat_source_of_job(r);
  REQUIRE(source);
  CHECK(source->origin == tga::BeatOrigin::song);
  CHECK(source->audio_offset_s == 6.24);
}

TEST_CASE("format_job writes the physics and gains a job sets, and none it does not", "[job]") {
  const auto dir = test_util::temp_dir("job_format_physics");
  Job j;
  j.reference = "samba";
  j.robot = std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/ginga_mini.xml";
  const std::string path = (dir / "run.job.yaml").string();
  const std::string plain = format_job(j, path);
  CHECK_THAT(plain, !Catch::Contains("physics") && !Catch::Contains("gains"));
  for (const Integrator i : {Integrator::euler, Integrator::rk4, Integrator::implicit})
    for (const Solver s : {Solver::pgs, Solver::cg, Solver::newton}) {
      j.timestep_s = 0.0015, j.integrator = i, j.solver = s, j.solver_iterations = 40;
      j.gains = {{"l_knee", {40, 1.5}}, {"r_knee", {35.5, 0.25}}};
      std::ofstream(path) << format_job(j, path);
      const Job r = load_job(path);
      CHECK(r.timestep_s == 0.0015);
      CHECK(r.integrator == i);
      CHECK(r.solver == s);
      CHECK(r.solver_iterations == 40);
      CHECK(r.gains == j.gains);
    }
  CHECK(std::string(kIntegratorNames.name(Integrator::implicit)) == "implicit");
  CHECK(kSolverNames.parse("Newton") == Solver::newton);
  CHECK_FALSE(kSolverNames.parse("newton"));  // MuJoCo's spelling only, as the error lists it
}
