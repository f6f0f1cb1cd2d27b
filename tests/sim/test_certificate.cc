// The certificate's ways to lie, one test each: every case is built so the
// old check passed it, and must now fail for the right, named reason.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "retarget/actuator.h"
#include "retarget/balance.h"
#include "retarget/mini_robot.h"
#include "retarget/model_files.h"
#include "retarget/pipeline.h"
#include "sim/check_util.h"
#include "sim/export.h"
#include "sim/foot_slip.h"
#include "sim/robustness.h"
#include "sim/sweep.h"
#include "test_util.h"
#include "tools/app/job_run.h"

using namespace sim;
namespace fs = std::filesystem;

namespace {

const std::string kSrc = GINGA_SOURCE_DIR;

using test_util::check;
using test_util::failures;

// The robot held in its stand pose (or qpos0) for `seconds` at 500 Hz.
retarget::TrajectoryFile standing(const mjModel* m, double seconds) {
  retarget::TrajectoryFile t;
  t.nq = m->nq, t.nv = m->nv;
  t.trajectory.rate_hz = 500;
  t.trajectory.frames = static_cast<int>(seconds * 500) + 1;
  const int stand = mj_name2id(m, mjOBJ_KEY, "stand");
  const double* q = stand >= 0 ? m->key_qpos + stand * m->nq : m->qpos0;
  for (int f = 0; f < t.trajectory.frames; ++f) t.trajectory.qpos.insert(t.trajectory.qpos.end(), q, q + m->nq);
  retarget::fill_derivatives(m, t.trajectory);
  return t;
}

// The samba job on ginga_mini, 4 s, retargeted once for the tests here.
struct Samba {
  ginga_app::Job job = ginga_app::load_job(kSrc + "/scenes/samba_mini.yaml");
  retarget::TrajectoryFile t;
  retarget::ModelPtr scene;
  Samba() {
    retarget::RetargetRequest q = ginga_app::request_of_job(job);
    q.seconds = 4;
    t = retarget::retarget_dance(q).file;
    scene = load_scene(job);
  }
};
const Samba& samba() {
  static const Samba s;
  return s;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace

TEST_CASE("Foot slip adds up over the dance: creep across contact losses counts, a real step does not",
          "[sim][certificate]") {
  const double dt = 0.002;
  FootSlip slip(0.1);
  Eigen::Vector2d at(0, 0);
  double total = 0;
  // Creeping 0.1 mm a period for 250 periods (25 mm), losing contact for
  // one period in every five: the old anchor reset at each loss saw < 1 mm.
  for (int k = 0; k < 250; ++k) {
    at.x() += 0.0001;
    total = slip.observe(7, at, k % 5 != 0, true, dt);
  }
  CHECK(total == Approx(0.025).margin(0.0015));
  // Lifted for 0.3 s and put down 20 cm away: a step, not slip.
  for (int k = 0; k < 150; ++k) slip.observe(7, at, false, true, dt);
  at.x() += 0.2;
  CHECK(slip.observe(7, at, true, true, dt) == Approx(total).margin(1e-12));
  // Jitter under the 1 mm dead band adds nothing.
  for (int k = 0; k < 1000; ++k)
    CHECK(slip.observe(7, at + Eigen::Vector2d(0.0004 * (k % 2), 0), true, true, dt) == Approx(total).margin(1e-12));
}

TEST_CASE("A reference tilted and off the floor fails before and during simulation", "[sim][certificate]") {
  const retarget::ModelPtr m = retarget::load_model(kSrc + "/scenes/ginga_mini_floor.xml");
  retarget::TrajectoryFile t = standing(m.get(), 2);
  // From 0.5 s on, the pelvis tilted 0.9 rad about x and the robot 0.2 m up.
  for (int f = 250; f < t.trajectory.frames; ++f) {
    double* q = &t.trajectory.qpos[static_cast<size_t>(f * m->nq)];
    q[2] += 0.2, q[3] = std::cos(0.45), q[4] = std::sin(0.45), q[5] = q[6] = 0;
  }
  retarget::fill_derivatives(m.get(), t.trajectory);
  for (const bool dynamic : {false, true}) {
    SimOptions o;
    const CheckReport r = dynamic ? track_and_check(m.get(), t, o) : kinematic_check(m.get(), t, o);
    INFO(failures(r));
    CHECK_FALSE(r.pass);
    CHECK_FALSE(check(r, "reference tilt").pass);
    CHECK(check(r, "reference tilt").value == Approx(0.9).margin(1e-6));
    CHECK_FALSE(check(r, "reference on the floor").pass);
    CHECK(check(r, "reference on the floor").first_failure_s == Approx(0.6).margin(0.01));
  }
}

TEST_CASE("A one-frame knee spike fails the check on the limits export applies", "[sim][certificate]") {
  const Samba& s = samba();
  SimOptions o = options_of_job(s.job);
  REQUIRE(o.hardware);
  const CheckReport clean = track_and_check(s.scene.get(), s.t, o);
  INFO(failures(clean));
  REQUIRE(clean.pass);
  retarget::TrajectoryFile spiked = s.t;
  const int knee = s.scene->jnt_qposadr[mj_name2id(s.scene.get(), mjOBJ_JOINT, "l_knee")];
  spiked.trajectory.qpos[static_cast<size_t>(spiked.trajectory.frames / 2 * s.scene->nq + knee)] -= 0.3;
  retarget::fill_derivatives(s.scene.get(), spiked.trajectory);
  const CheckReport r = track_and_check(s.scene.get(), spiked, o);
  CHECK_FALSE(r.pass);
  const Check& hw = check(r, "hardware limits");
  CHECK_FALSE(hw.pass);
  CHECK_THAT(hw.detail, Catch::Contains("l_knee"));
  // No first time of its own (each violation names its time): undefined, not 0 s.
  CHECK(hw.first_failure_s < 0);
  CHECK_THAT(hw.detail, Catch::Contains(" s)"));
  // The same function export runs, at the same rate, says the same.
  const retarget::ModelPtr robot = retarget::load_model(spiked.robot_path);
  CHECK(static_cast<double>(
            verify_hardware_limits(robot.get(), resample_for_hardware(robot.get(), spiked, o.hardware->control_rate_hz),
                                   *o.hardware)
                .size()) == hw.value);
}

TEST_CASE("A geared motor is driven as the same motor without the gear", "[sim][certificate]") {
  const fs::path dir = test_util::temp_dir("geared");
  std::string robot = read(kSrc + "/models/ginga_h/ginga_h.xml");
  // Every motor through a 20:1 gear: ctrl (and its range) 20 times smaller.
  const std::regex motor(R"re(<motor name="([^"]+)" joint="([^"]+)" ctrlrange="(-?[0-9.]+) (-?[0-9.]+)"/>)re");
  std::string geared;
  std::sregex_iterator it(robot.begin(), robot.end(), motor), end;
  size_t last = 0;
  int motors = 0;
  for (; it != end; ++it, ++motors) {
    const std::smatch& mt = *it;
    geared += robot.substr(last, static_cast<size_t>(mt.position(0)) - last);
    geared += "<motor name=\"" + mt[1].str() + "\" joint=\"" + mt[2].str() + "\" gear=\"20\" ctrlrange=\"" +
              std::to_string(std::stod(mt[3]) / 20) + " " + std::to_string(std::stod(mt[4]) / 20) + "\"/>";
    last = static_cast<size_t>(mt.position(0) + mt.length(0));
  }
  geared += robot.substr(last);
  REQUIRE(motors == 25);
  write(dir / "ginga_h.xml", geared);
  std::string scene = read(kSrc + "/scenes/ginga_h_floor.xml");
  scene = std::regex_replace(scene, std::regex("\\.\\./models/ginga_h/ginga_h\\.xml"), "ginga_h.xml");
  write(dir / "scene.xml", scene);
  const retarget::ModelPtr plain = retarget::load_model(kSrc + "/scenes/ginga_h_floor.xml"),
                           gear = retarget::load_model((dir / "scene.xml").string());
  const retarget::TrajectoryFile t = standing(plain.get(), 1);
  const CheckReport a = track_and_check(plain.get(), t, SimOptions{}), b = track_and_check(gear.get(), t, SimOptions{});
  INFO(failures(b));
  CHECK(b.pass == a.pass);
  CHECK(b.peak_torque_share == Approx(a.peak_torque_share).epsilon(1e-6));
  CHECK(check(b, "tracking").value == Approx(check(a, "tracking").value).epsilon(1e-6));
  CHECK(retarget::actuator_model(gear.get(), 0).joint_torque_limit_nm() ==
        Approx(retarget::actuator_model(plain.get(), 0).joint_torque_limit_nm()));
}

TEST_CASE("Latency is simulated: the robot lags the reference by the periods asked", "[sim][certificate]") {
  const Samba& s = samba();
  SimOptions o = options_of_job(s.job);
  // Past the servo's own lag (the lag search prefers zero on a tie): ten
  // more periods of latency, 20 ms at 500 Hz, make the robot 20 ms later.
  o.latency_periods = 10;
  const double lag10 = check(track_and_check(s.scene.get(), s.t, o), "beat sync").value;
  o.latency_periods = 20;
  const double lag20 = check(track_and_check(s.scene.get(), s.t, o), "beat sync").value;
  CHECK(lag10 > 0);
  CHECK(lag20 - lag10 == Approx(0.020).margin(0.004));
}

TEST_CASE("The robust check runs seeded perturbed rollouts and reports the worst", "[sim][certificate]") {
  const Samba& s = samba();
  RobustnessOptions ro;
  ro.rollouts = 4, ro.seed = 7, ro.threads = 2;
  const auto p1 = draw_perturbations(ro, s.t, s.scene.get()), p2 = draw_perturbations(ro, s.t, s.scene.get());
  REQUIRE(p1.size() == 4);
  CHECK(p1[0].describe() == "nominal");
  CHECK(p1[2].describe() == p2[2].describe());  // deterministic from the seed
  CHECK(p1[1].describe() != p1[2].describe());
  const RobustReport r = robust_check(s.scene.get(), s.t, options_of_job(s.job), ro);
  CHECK(r.worst.kind == CheckKind::robust);
  REQUIRE(r.worst.rollouts.size() == 4);
  for (size_t c = 0; c < r.worst.checks.size(); ++c) {
    const Check& w = r.worst.checks[c];
    for (const auto& run : r.rollouts) {
      if (w.bound == Bound::at_most)
        CHECK(w.value >= run.checks[c].value);
      else
        CHECK(w.value <= run.checks[c].value);
    }
  }
  // The nominal rollout is the plain check.
  const CheckReport nominal = track_and_check(s.scene.get(), s.t, options_of_job(s.job));
  CHECK(r.rollouts[0].checks[0].value == nominal.checks[0].value);
  // A pre-check's nominal report given in: not run again, the same report.
  const RobustReport reused = robust_check(s.scene.get(), s.t, options_of_job(s.job), ro, {}, &nominal);
  CHECK(format_report_json(reused.worst, s.t, s.job.scene) == format_report_json(r.worst, s.t, s.job.scene));
  CheckReport marked = nominal;
  marked.checks[0].detail = "given in";
  CHECK(robust_check(s.scene.get(), s.t, options_of_job(s.job), ro, {}, &marked).rollouts[0].checks[0].detail ==
        "given in");
}

TEST_CASE("A perturbed model moves centres of mass, never the geometry", "[sim][certificate]") {
  const retarget::ModelPtr m = retarget::load_model(kSrc + "/scenes/ginga_h_floor.xml");
  RobustnessOptions ro;
  Perturbation p;
  p.index = 1, p.body_seed = 1;
  const retarget::ModelPtr pm = perturbed_model(m.get(), p, ro);
  retarget::DataPtr a = retarget::make_data(m.get()), b = retarget::make_data(pm.get());
  mj_kinematics(m.get(), a.get());
  mj_kinematics(pm.get(), b.get());
  // The compiler ties single-geom bodies' geoms to the inertial frame: moving
  // it must not move them (the feet would leave the floor).
  double geom_moved = 0, com_moved = 0;
  for (int i = 0; i < 3 * m->ngeom; ++i) geom_moved = std::max(geom_moved, std::abs(a->geom_xpos[i] - b->geom_xpos[i]));
  for (int i = 3; i < 3 * m->nbody; ++i) com_moved = std::max(com_moved, std::abs(a->xipos[i] - b->xipos[i]));
  CHECK(geom_moved < 1e-12);
  CHECK(com_moved > 0.002);
  CHECK(com_moved <= ro.com_offset_share * 1.8 + 1e-9);  // ginga_h stands 1.77 m
}

TEST_CASE("Export refuses an edited, kinematic, nominal or position-mismatched report, and a changed scene",
          "[sim][certificate][export]") {
  const Samba& s = samba();
  const fs::path dir = test_util::temp_dir("certificate-export");
  // The scene copied beside its own robot so it can be edited.
  fs::copy_file(kSrc + "/models/ginga_mini/ginga_mini.xml", dir / "ginga_mini.xml");
  write(dir / "scene.xml",
        std::regex_replace(read(kSrc + "/scenes/ginga_mini_floor.xml"),
                           std::regex("\\.\\./models/ginga_mini/ginga_mini\\.xml"), "ginga_mini.xml"));
  const std::string scene = (dir / "scene.xml").string();
  std::string loaded_sha256;
  const retarget::ModelPtr loaded = retarget::load_model_with_digest(scene, loaded_sha256);
  CHECK(loaded_sha256 == retarget::model_digest(scene));
  CheckReport r = track_and_check(loaded.get(), s.t, options_of_job(s.job));
  REQUIRE(r.pass);
  r.scene_sha256 = loaded_sha256;
  auto problem_of = [&](const CheckReport& rep, const std::function<void(nlohmann::json&)>& edit = {}) {
    std::string text = format_report_json(rep, s.t, scene);
    if (edit) {
      nlohmann::json j = nlohmann::json::parse(text);
      edit(j);
      text = j.dump(2);
    }
    write(dir / "report.json", text);
    return validation_problem(read_check_report((dir / "report.json").string()), s.t);
  };
  r.kind = CheckKind::robust;
  r.rollouts.assign(kMinExportRollouts, RolloutSummary{});
  CHECK(problem_of(r).empty());
  CheckReport few = r;
  few.rollouts.resize(1);
  CHECK_THAT(problem_of(few), Catch::Contains("rollouts"));
  CHECK_THAT(problem_of(r, [](nlohmann::json& j) { j["checks"][0]["value"] = 1e9; }), Catch::Contains("edited"));
  // A FAIL edited into a pass with its digest recomputed: the values still say FAIL.
  CheckReport failing = r;
  failing.checks[0].value = -1, failing.checks[0].bound = Bound::at_least, failing.checks[0].threshold = 0.6;
  CHECK_THAT(problem_of(failing, [](nlohmann::json& j) { j["digest"] = report_digest(j); }),
             Catch::Contains("do not follow"));
  CheckReport kin = r;
  kin.kind = CheckKind::kinematic;
  CHECK_THAT(problem_of(kin), Catch::Contains("kinematic"));
  CheckReport nominal = r;
  nominal.kind = CheckKind::dynamic;
  CHECK_THAT(problem_of(nominal), Catch::Contains("nominal"));
  // Positions only (Unitree CSV) were not what this report certified.
  problem_of(r);
  const CheckReportSummary summary = read_check_report((dir / "report.json").string());
  CHECK_THAT(controller_problem(summary, ExportFormat::unitree_csv), Catch::Contains("position"));
  CHECK(controller_problem(summary, ExportFormat::ginga_csv).empty());
  // The scene's included robot edited after the check (one comment).
  std::ofstream(dir / "ginga_mini.xml", std::ios::app) << "<!-- edited -->\n";
  CHECK_THAT(validation_problem(summary, s.t), Catch::Contains("changed since the check"));
  // Edited while the check ran (after the load, before the report): the
  // report names what was simulated, so export still refuses the edit.
  CHECK_THAT(problem_of(r), Catch::Contains("changed since the check"));
}

TEST_CASE("A fixed-base robot proves no balance, a root jump to 1e300 is refused", "[sim][certificate]") {
  const retarget::ModelPtr m = retarget::load_model(kSrc + "/scenes/ginga_mini_floor.xml");
  const Samba& s = samba();
  // A trajectory whose base jumps for one frame.
  retarget::TrajectoryFile t = s.t;
  t.trajectory.qpos[static_cast<size_t>(t.trajectory.frames / 2 * m->nq)] = 1e300;
  const retarget::ModelPtr robot = retarget::load_model(t.robot_path);
  const auto problems =
      verify_hardware_limits(robot.get(), resample_for_hardware(robot.get(), t, 500), retarget::HardwareLimits{});
  REQUIRE_FALSE(problems.empty());
  CHECK_THAT(problems.front(), Catch::Contains("not finite") || Catch::Contains("jumps"));
  // No free joint: the "floating base" check fails by itself.
  std::string fixed =
      std::regex_replace(read(kSrc + "/models/ginga_mini/ginga_mini.xml"), std::regex("<freejoint[^>]*/>"), "");
  fixed = std::regex_replace(fixed, std::regex("<keyframe>[\\s\\S]*</keyframe>"), "");  // its qpos had the free joint
  const fs::path dir = test_util::temp_dir("fixed-base");
  write(dir / "ginga_mini.xml", fixed);
  write(dir / "scene.xml",
        std::regex_replace(read(kSrc + "/scenes/ginga_mini_floor.xml"),
                           std::regex("\\.\\./models/ginga_mini/ginga_mini\\.xml"), "ginga_mini.xml"));
  const retarget::ModelPtr fm = retarget::load_model((dir / "scene.xml").string());
  REQUIRE(retarget::free_joint_of(fm.get()) < 0);
  const CheckReport r = track_and_check(fm.get(), standing(fm.get(), 0.5), SimOptions{});
  CHECK_FALSE(r.pass);
  CHECK_FALSE(check(r, "floating base").pass);
}

TEST_CASE("The amplitude asked and kept reach the check report", "[sim][certificate]") {
  // Through the file `ginga check` reads: twice the samba does not fit
  // ginga_mini's feet, and nothing else lowers it (its feed-forward stays
  // within the motors), so the least kept is the asked x the ZMP ladder's
  // least share, and the mean lies between that and the asked.
  retarget::RetargetRequest q = ginga_app::request_of_job(samba().job);
  q.seconds = 2, q.amplitude = 2;
  const retarget::TrajectoryFile made = retarget::retarget_dance(q).file;
  const fs::path path = test_util::temp_dir("amplitude-report") / "t.json";
  write(path, retarget::format_trajectory_json(made));
  const retarget::TrajectoryFile t = read_trajectory_json(path.string());
  const nlohmann::json j = nlohmann::json::parse(format_report_json(CheckReport{}, t, ""));
  REQUIRE(t.zmp.amplitude < 1);
  CHECK(j["amplitude"]["asked"] == 2.0);
  CHECK(j["amplitude"]["kept"].get<double>() == Approx(2 * t.zmp.amplitude).epsilon(1e-9));
  CHECK(j["amplitude"]["kept_mean"].get<double>() > j["amplitude"]["kept"].get<double>());
  CHECK(j["amplitude"]["kept_mean"].get<double>() < 2.0);
}

namespace {

// The samba at twice its amplitude, 2 s, on a copy of ginga_mini whose
// hardware.yaml allows `torque_nm`: at 2 N m the torque limit gets within
// after its passes, lowering the whole dance, at 0.01 standing alone needs
// far more and no pass is within (limit_torque).
struct WeakSamba {
  retarget::TrajectoryFile t;
  explicit WeakSamba(const std::string& torque_nm) {
    const fs::path dir = test_util::temp_dir("weak-mini-" + torque_nm);
    const fs::path mini = kSrc + "/models/ginga_mini";
    for (const char* f : {"ginga_mini.xml", "tga_map.yaml"}) fs::copy_file(mini / f, dir / f);
    write(dir / "hardware.yaml", std::regex_replace(read(mini / "hardware.yaml"), std::regex("torque_limit_nm: 2\\.5"),
                                                    "torque_limit_nm: " + torque_nm));
    retarget::RetargetRequest q = ginga_app::request_of_job(samba().job);
    q.robot = (dir / "ginga_mini.xml").string(), q.map = "";
    q.seconds = 2, q.amplitude = 2;
    t = retarget::retarget_dance(q).file;
  }
};
const WeakSamba& limited_samba() {
  static const WeakSamba s("2.0");
  return s;
}
const WeakSamba& too_weak_samba() {
  static const WeakSamba s("0.01");
  return s;
}

bool has_note(const retarget::TrajectoryFile& t, const std::string& start, const std::string& part) {
  return std::any_of(t.scaled.begin(), t.scaled.end(),
                     [&](const std::string& s) { return s.rfind(start, 0) == 0 && s.find(part) != std::string::npos; });
}

}  // namespace

TEST_CASE("The amplitude kept counts the torque limit's gain beside the ZMP filter's and the amplitude asked",
          "[sim][certificate]") {
  const retarget::TrajectoryFile& t = limited_samba().t;
  INFO(Catch::rangeToString(t.scaled));
  REQUIRE(has_note(t, "feed-forward torque: peak", "100 % of the dance scaled"));
  // Per frame the asked x the ZMP filter's share x the torque limit's gain,
  // under 1 at every frame: the least under the ZMP filter's alone, and at
  // least the product of the two least (the torque gain's floor 0.25).
  REQUIRE(t.zmp.amplitude < 1);  // the ZMP ladder scaled it too
  CHECK(t.amplitude_kept < 2 * t.zmp.amplitude);
  CHECK(t.amplitude_kept >= 2 * t.zmp.amplitude * 0.25);
  CHECK(t.amplitude_kept_mean < 2 * t.zmp.mean_amplitude);
  // The sweep's column is the amplitude kept.
  JobResult r;
  r.ran = true, r.trajectory = t;
  CHECK(sweep_rows({r}).front().amplitude == t.amplitude_kept);
}

TEST_CASE("A torque limit no pass gets within leaves the dance as given, the amplitude kept the ZMP filter's",
          "[sim][certificate]") {
  const retarget::TrajectoryFile& t = too_weak_samba().t;
  INFO(Catch::rangeToString(t.scaled));
  CHECK(has_note(t, "feed-forward torque: peak", "not within the limit: not limited"));
  CHECK(t.amplitude_kept == Approx(2 * t.zmp.amplitude).epsilon(1e-12));
  CHECK(t.amplitude_kept_mean == Approx(2 * t.zmp.mean_amplitude).epsilon(1e-12));
}

TEST_CASE("The ZMP reported is the trajectory's, whichever torque-limit pass was kept", "[sim][certificate]") {
  const retarget::TrajectoryFile& t = limited_samba().t;
  const test_util::MiniRobot r;  // the same robot but for its hardware.yaml
  retarget::JointTrajectory again = t.trajectory;
  retarget::BalanceFilterOptions measure_only;
  measure_only.passes = 0, measure_only.amplitude_ladder = false;
  const retarget::BalanceFilterResult res = retarget::balance_filter(r.model(), again, measure_only);
  CHECK(res.zmp_margin_before_m == t.zmp.zmp_margin_after_m);
  CHECK(res.outside_before_s == t.zmp.outside_after_s);
}

TEST_CASE("The joint speed and the feet, as retargeting measured them, are in the trajectory's report, reached or not",
          "[sim][certificate]") {
  retarget::TrajectoryFile t = limited_samba().t;
  const auto report = [&] { return nlohmann::json::parse(retarget::format_trajectory_json(t))["report"]; };
  nlohmann::json r = report();
  // As measured: the dance kept under the hardware's 0.8 x its 5.5 rad/s
  // (under the request's 6), the feet within 5 mm.
  REQUIRE(t.speed);
  REQUIRE(t.feet);
  CHECK(r["speed"]["limit_rad_s"].get<double>() == Approx(0.8 * 5.5));
  CHECK(r["speed"]["joints_over"] == t.speed->joints_over);
  CHECK(r["speed"]["reached"] == (t.speed->joints_over == 0));
  CHECK(r["feet"]["tolerance_mm"].get<double>() == Approx(5));
  CHECK(r["feet"]["worst_mm"].get<double>() == Approx(1000 * t.feet->worst_m));
  CHECK(r["feet"]["reached"] == (t.feet->seconds_over == 0));
  // Each target missed reads as missed, whatever the others.
  t.speed = retarget::SpeedExcess{4.4, "l_knee", 9.5, 1.25, 0.4, 2};
  t.feet = retarget::FeetOffTarget{0.005, 0.012, 1.5, 0.1};
  r = report();
  CHECK(r["speed"]["reached"] == false);
  CHECK(r["speed"]["fastest_joint"] == "l_knee");
  CHECK(r["speed"]["joint_seconds_over"] == 0.4);
  CHECK(r["feet"]["reached"] == false);
  CHECK(r["feet"]["worst_mm"].get<double>() == Approx(12));
  CHECK(r["feet"]["seconds_over"] == 0.1);
  t.speed = retarget::SpeedExcess{}, t.speed->limit_rad_s = 4.4, t.feet->seconds_over = 0;
  r = report();
  CHECK(r["speed"]["reached"] == true);
  CHECK(r["speed"]["fastest_joint"].is_null());  // no hinge moved: no time either
  CHECK(r["speed"]["peak_at_s"].is_null());
  CHECK(r["feet"]["reached"] == true);
  // Follow mode has no feet targets: null, not a pass; its speed is measured.
  retarget::RetargetRequest q = ginga_app::request_of_job(samba().job);
  q.seconds = 2, q.mode = retarget::FootMode::follow;
  const retarget::TrajectoryFile followed = retarget::retarget_dance(q).file;
  const nlohmann::json f = nlohmann::json::parse(retarget::format_trajectory_json(followed))["report"];
  CHECK(f["feet"].is_null());
  CHECK(f["speed"]["limit_rad_s"].get<double>() == Approx(0.8 * 5.5));
  CHECK(f["speed"]["fastest_joint"].is_string());
}

TEST_CASE("The amplitude kept is read back from the trajectory and an older trajectory's is unknown",
          "[sim][certificate]") {
  const retarget::TrajectoryFile& t = limited_samba().t;
  const fs::path dir = test_util::temp_dir("kept-read-back");
  write(dir / "traj.json", retarget::format_trajectory_json(t));
  const retarget::TrajectoryFile back = read_trajectory_json((dir / "traj.json").string());
  CHECK(back.amplitude_kept == t.amplitude_kept);
  CHECK(back.amplitude_kept_mean == t.amplitude_kept_mean);
  CHECK(back.zmp.mean_amplitude == t.zmp.mean_amplitude);
  const nlohmann::json report = nlohmann::json::parse(format_report_json(CheckReport{}, back, ""))["amplitude"];
  CHECK(report["kept"].get<double>() == t.amplitude_kept);
  CHECK(report["kept_mean"].get<double>() == t.amplitude_kept_mean);
  // Written before report.amplitude_kept: its torque limit's gain was not
  // recorded, so the amplitude kept is unknown (null in the check report),
  // not the ZMP filter's share alone (here over the true figure).
  nlohmann::json old = nlohmann::json::parse(read(dir / "traj.json"));
  old["report"].erase("amplitude_kept");
  write(dir / "old.json", old.dump());
  const retarget::TrajectoryFile was = read_trajectory_json((dir / "old.json").string());
  CHECK(std::isnan(was.amplitude_kept));
  CHECK(std::isnan(was.amplitude_kept_mean));
  const nlohmann::json unknown = nlohmann::json::parse(format_report_json(CheckReport{}, was, ""))["amplitude"];
  CHECK(unknown["kept"].is_null());
  CHECK(unknown["kept_mean"].is_null());
  // A kept amplitude out of range names its field; so does one that no
  // frame could keep (least over mean, or mean over the amplitude asked).
  const auto refused = [&](double least, double mean, const char* says) {
    old["report"]["amplitude_kept"] = {{"least", least}, {"mean", mean}};
    write(dir / "bad.json", old.dump());
    CHECK_THROWS_WITH(read_trajectory_json((dir / "bad.json").string()), Catch::Contains(says));
  };
  refused(-1, 0.5, "report.amplitude_kept.least");
  refused(0.5, 0.1, "least <= mean <= the amplitude asked");
  refused(0.5, 2.5, "least <= mean <= the amplitude asked");
}

namespace {

// The wrench a foot body takes from the floor, read back from the
// feed-forward: on the leg's own dofs (the chain from the foot to the
// floating base) inverse dynamics minus the feed-forward is J^T w, w the
// force and moment about `at` that the feed-forward leaves to the floor.
// base_force accumulates what w does on the floating base's 6 dofs.
Eigen::Matrix<double, 6, 1> implied_foot_wrench(const mjModel* m, mjData* d, int foot, const retarget::Vec3& at,
                                                const std::vector<double>& residual,
                                                Eigen::Matrix<double, 6, 1>& base_force) {
  std::vector<int> dofs;
  for (int b = foot; b > 0; b = m->body_parentid[b])
    for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j)
      if (m->jnt_type[j] == mjJNT_HINGE) dofs.push_back(m->jnt_dofadr[j]);
  REQUIRE(dofs.size() >= 6);  // a leg that can hold a 6-D wrench
  std::vector<double> jacp(static_cast<size_t>(3 * m->nv)), jacr(static_cast<size_t>(3 * m->nv));
  mj_jac(m, d, jacp.data(), jacr.data(), at.data(), foot);
  const int n = static_cast<int>(dofs.size());
  Eigen::MatrixXd jt(n, 6);  // rows: leg dofs; columns: force, moment
  Eigen::VectorXd r(n);
  for (size_t i = 0; i < dofs.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      jt(static_cast<int>(i), k) = jacp[static_cast<size_t>(k * m->nv + dofs[i])];
      jt(static_cast<int>(i), 3 + k) = jacr[static_cast<size_t>(k * m->nv + dofs[i])];
    }
    r(static_cast<int>(i)) = residual[static_cast<size_t>(dofs[i])];
  }
  const Eigen::Matrix<double, 6, 1> w = jt.colPivHouseholderQr().solve(r);
  CHECK((jt * w - r).norm() <= 1e-6 * (1 + r.norm()));  // the legs' torques are a foot wrench's
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 3; ++k)
      base_force(i) +=
          jacp[static_cast<size_t>(k * m->nv + i)] * w(k) + jacr[static_cast<size_t>(k * m->nv + i)] * w(3 + k);
  return w;
}

}  // namespace

TEST_CASE("The feed-forward asks each planted foot only for a centre of pressure inside its sole",
          "[sim][certificate][contact_wrench]") {
  // The old split put each sole's load on its ankle-pitch body (the ankle
  // roll joint below it never saw the floor's moment) and moved both soles'
  // points of action by the ZMP's offset from the shares' mean: an ankle
  // was asked for a moment no sole gives. Read back on the legs' 6 joints.
  const ginga_app::Job job = ginga_app::load_job(kSrc + "/scenes/charleston_h.yaml");
  retarget::RetargetRequest q = ginga_app::request_of_job(job);
  q.seconds = 6;
  const retarget::TrajectoryFile t = retarget::retarget_dance(q).file;
  const retarget::ModelPtr m = retarget::load_model(job.robot);
  const retarget::LandmarkMap map = retarget::load_landmark_map(kSrc + "/models/ginga_h/tga_map.yaml", m.get());
  const retarget::Morphology mo = retarget::describe_robot(m.get(), map, job.robot);
  const retarget::RobotModel robot{m.get(), mo, map};
  const auto soles = retarget::foot_soles(robot);
  const retarget::ModelPtr free_model(mj_copyModel(nullptr, m.get()));
  free_model->opt.disableflags |= mjDSBL_CONSTRAINT;
  retarget::DataPtr d = retarget::make_data(free_model.get());
  const double floor_z = retarget::lowest_geom_z(free_model.get(), d.get(), mo.stand_qpos.data());
  double weight = 0;
  for (int b = 1; b < m->nbody; ++b) weight += m->body_mass[b] * 9.81;
  // The soles in the frames of the bodies their geoms are on (stand pose):
  // the floor's wrench reaches the legs there, through every joint above.
  std::array<std::vector<retarget::Vec3>, 2> local;
  std::array<int, 2> foot{-1, -1};
  for (int g = 0; g < m->ngeom; ++g)
    for (size_t s = 0; s < 2; ++s)
      if (retarget::collides_with_floor(m.get(), g) && m->geom_bodyid[g] != 0 &&
          std::count(soles[s].bodies.begin(), soles[s].bodies.end(), m->geom_bodyid[g]))
        foot[s] = m->geom_bodyid[g];
  for (size_t s = 0; s < 2; ++s)
    for (const auto& c : soles[s].hull) {
      const int b = foot[s];
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rot(d->xmat + 9 * b);
      local[s].push_back(rot.transpose() * (retarget::Vec3(c.x(), c.y(), floor_z) -
                                            retarget::Vec3(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2])));
    }
  const auto& tr = t.trajectory;
  REQUIRE(tr.tau_ff.size() == static_cast<size_t>(tr.frames * m->nu));
  int loaded = 0, light = 0, pulled = 0;
  double worst_margin = INFINITY, worst_sum_error = 0;
  std::vector<double> residual(static_cast<size_t>(m->nv));
  for (int f = 0; f < tr.frames; f += 5) {
    mju_copy(d->qpos, &tr.qpos[static_cast<size_t>(f * m->nq)], m->nq);
    mju_copy(d->qvel, &tr.qvel[static_cast<size_t>(f * m->nv)], m->nv);
    mju_copy(d->qacc, &tr.qacc[static_cast<size_t>(f * m->nv)], m->nv);
    mj_inverse(free_model.get(), d.get());
    mju_copy(residual.data(), d->qfrc_inverse, m->nv);
    for (int a = 0; a < m->nu; ++a)
      residual[static_cast<size_t>(m->jnt_dofadr[m->actuator_trnid[2 * a]])] -=
          tr.tau_ff[static_cast<size_t>(f * m->nu + a)] * m->actuator_gear[6 * a];
    Eigen::Matrix<double, 6, 1> base_force = Eigen::Matrix<double, 6, 1>::Zero();
    for (size_t s = 0; s < 2; ++s) {
      const int b = foot[s];
      std::vector<Eigen::Vector2d> hull;
      retarget::Vec3 centre = retarget::Vec3::Zero();
      for (const auto& c : local[s]) {
        const retarget::Vec3 w = retarget::body_point(d.get(), b, c);
        hull.push_back(w.head<2>());
        centre += w / static_cast<double>(local[s].size());
      }
      centre.z() = floor_z;
      const auto w = implied_foot_wrench(free_model.get(), d.get(), b, centre, residual, base_force);
      if (w(2) < -1e-6 * weight) {  // the floor asked to pull the foot down: never
        ++pulled;
        continue;
      }
      if (w(2) < 0.02 * weight) {  // (almost) unloaded: no CoP to speak of
        ++light;
        continue;
      }
      ++loaded;
      const Eigen::Vector2d cop(centre.x() - w(4) / w(2), centre.y() + w(3) / w(2));
      worst_margin = std::min(worst_margin, retarget::polygon_margin(retarget::convex_hull(hull), cop));
    }
    // The feet's wrenches, read back from the legs, are the one the base needs.
    if (base_force.norm() > 0.5 * weight)
      worst_sum_error =
          std::max(worst_sum_error,
                   (base_force - Eigen::Map<const Eigen::Matrix<double, 6, 1>>(d->qfrc_inverse)).norm() / weight);
  }
  INFO("loaded foot-frames " << loaded << ", light " << light << ", pulled " << pulled << ", worst CoP margin "
                             << worst_margin << " m, worst sum error " << worst_sum_error << " of the weight");
  CHECK(pulled == 0);
  // Both feet stay planted through these 6 s and the ZMP filter keeps the
  // ZMP between them: every foot-frame carries at least 2 % of the weight
  // (measured: none lighter here, nor in 20 s of samba_h or charleston_h),
  // so each one's CoP is judged above; a light one would escape that.
  CHECK(light == 0);
  CHECK(worst_sum_error < 1e-6);
  CHECK(loaded > tr.frames / 5);
  CHECK(worst_margin >= -1e-6);  // inside the sole (its 25 % margin is given up only where the ZMP needs it)
}
