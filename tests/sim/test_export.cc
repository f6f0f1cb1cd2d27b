#include <zip.h>
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "retarget/model_files.h"
#include "retarget/pipeline.h"
#include "retarget/robot.h"
#include "sim/export.h"
#include "sim/robustness.h"
#include "test_util.h"
#include "tga/error.h"
#include "tools/app/job_run.h"

using namespace sim;

namespace {
// The samba job on ginga_mini, 4 s, retargeted and given the robust check once for all tests.
struct Checked {
  retarget::TrajectoryFile t;
  CheckReport report;
  retarget::ModelPtr m;
  std::filesystem::path dir = test_util::temp_dir("export");
  std::string report_path;
  Checked() {
    const ginga_app::Job job = ginga_app::load_job(std::string(GINGA_SOURCE_DIR) + "/scenes/samba_mini.yaml");
    retarget::RetargetRequest q = ginga_app::request_of_job(job);
    q.seconds = 4;
    t = retarget::retarget_dance(q).file;
    std::string scene_sha256;
    const retarget::ModelPtr scene = retarget::load_model_with_digest(job.scene, scene_sha256);
    RobustnessOptions ro;
    ro.threads = 2;
    report = robust_check(scene.get(), t, options_of_job(job), ro).worst;
    report.scene_sha256 = scene_sha256;
    m = retarget::load_model(t.robot_path);
    report_path = (dir / "report.json").string();
    tga::write_file_atomic(report_path, format_report_json(report, t, job.scene));
  }
};
const Checked& checked() {
  static const Checked c;
  return c;
}
}  // namespace

TEST_CASE("Export validates: a passing report for this trajectory, robot unchanged", "[sim][export]") {
  const Checked& c = checked();
  REQUIRE(c.report.pass);
  const CheckReportSummary r = read_check_report(c.report_path);
  CHECK(validation_problem(r, c.t).empty());
  // A failing report refuses.
  CheckReportSummary failing = r;
  failing.failed = {"CoP on the edge"};
  CHECK_THAT(validation_problem(failing, c.t), Catch::Contains("FAIL") && Catch::Contains("CoP on the edge"));
  // A tampered trajectory (one joint angle moved by a microradian) refuses.
  retarget::TrajectoryFile tampered = c.t;
  tampered.trajectory.qpos[100] += 1e-6;
  CHECK_THAT(validation_problem(r, tampered), Catch::Contains("another trajectory"));
  // And the report of another robot file.
  retarget::TrajectoryFile other = c.t;
  other.robot_sha256 = std::string(64, '0');
  CHECK_FALSE(validation_problem(r, other).empty());
}

TEST_CASE("Export refuses hardware limits other than the ones the check used", "[sim][export]") {
  const Checked& c = checked();
  const CheckReportSummary r = read_check_report(c.report_path);
  const std::string used = std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/hardware.yaml";
  REQUIRE(r.hardware_recorded);
  REQUIRE(std::filesystem::equivalent(r.hardware_file, used));
  CHECK(hardware_problem(r, retarget::load_hardware_limits(r.hardware_file)).empty());
  // A copy with one margin loosened: refused, the file named.
  std::string yaml = tga::read_file(used);
  const auto at = yaml.find("torque_share: 0.8");
  REQUIRE(at != std::string::npos);
  yaml.replace(at, 17, "torque_share: 0.9");
  const std::string looser = (c.dir / "looser.yaml").string();
  tga::write_file_atomic(looser, yaml);
  CHECK_THAT(hardware_problem(r, retarget::load_hardware_limits(looser)),
             Catch::Contains(looser) && Catch::Contains("not the ones the check used"));
  // The check's own file edited after the check (a report naming the copy, hashed before the edit).
  CheckReportSummary edited = r;
  edited.hardware_file = looser;
  edited.hardware_sha256 = retarget::sha256_file(looser);
  CHECK(hardware_problem(edited, retarget::load_hardware_limits(looser)).empty());
  tga::write_file_atomic(looser, yaml + "# edited\n");
  CHECK_THAT(hardware_problem(edited, retarget::load_hardware_limits(looser)),
             Catch::Contains("changed since the check"));
  // The defaults where the check had a file, a file where it had the defaults, a report that does not say.
  CHECK_FALSE(hardware_problem(r, retarget::HardwareLimits{}).empty());
  CheckReportSummary defaults = r;
  defaults.hardware_file.clear(), defaults.hardware_sha256.clear();
  CHECK(hardware_problem(defaults, retarget::HardwareLimits{}).empty());
  CHECK_THAT(hardware_problem(defaults, retarget::load_hardware_limits(used)), Catch::Contains("default limits"));
  defaults.hardware_recorded = false;
  CHECK_THAT(hardware_problem(defaults, retarget::HardwareLimits{}), Catch::Contains("check again"));
}

TEST_CASE("The trajectory digest survives the JSON round trip", "[sim][export]") {
  const Checked& c = checked();
  const std::string path = (c.dir / "traj.json").string();
  tga::write_file_atomic(path, retarget::format_trajectory_json(c.t));
  CHECK(retarget::trajectory_digest(read_trajectory_json(path)) == retarget::trajectory_digest(c.t));
}

TEST_CASE("Resampling keeps the values at shared instants and stays within the hardware limits", "[sim][export]") {
  const Checked& c = checked();
  const HardwareTrajectory h = resample_for_hardware(c.m.get(), c.t, 100);  // 500 Hz -> 100 Hz: every 5th sample
  const int nq = c.m->nq, nj = static_cast<int>(h.joint_names.size());
  REQUIRE(h.frames == (c.t.trajectory.frames - 1) / 5 + 1);
  for (int f = 0; f < h.frames; f += 7)
    for (int a = 0; a < nj; ++a) {
      const int qa = c.m->jnt_qposadr[c.m->actuator_trnid[2 * a]];
      CHECK(h.joint_pos[static_cast<size_t>(f * nj + a)] ==
            Approx(c.t.trajectory.qpos[static_cast<size_t>(5 * f * nq + qa)]).margin(1e-12));
    }
  const auto limits =
      retarget::load_hardware_limits(std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/hardware.yaml");
  CHECK(verify_hardware_limits(c.m.get(), h, limits).empty());
  // A slower servo: the same dance breaks its velocity limit, named.
  retarget::HardwareLimits slow = limits;
  slow.velocity_limit_rad_s = 0.2;
  const auto v = verify_hardware_limits(c.m.get(), h, slow);
  REQUIRE_FALSE(v.empty());
  CHECK_THAT(v.front(), Catch::Contains("rad/s"));
  // Named as its share of what is allowed: over 100 %, however close.
  double share = 0;
  REQUIRE(std::sscanf(v.front().c_str(), "%*[^)]): %lf %% of the", &share) == 1);
  CHECK(share > 100);
}

TEST_CASE("ginga's CSV export reads back exactly", "[sim][export]") {
  const Checked& c = checked();
  const HardwareTrajectory h = resample_for_hardware(c.m.get(), c.t, 250);
  ExportMetadata meta;
  const std::string path = (c.dir / "out.csv").string();
  tga::write_file_atomic(path, format_export(c.m.get(), h, ExportFormat::ginga_csv, meta, true, true));
  const HardwareTrajectory back = read_ginga_csv(path);
  CHECK(back.joint_names == h.joint_names);
  CHECK(back.frames == h.frames);
  CHECK(back.time == h.time);
  CHECK(back.joint_pos == h.joint_pos);
  CHECK(back.joint_vel == h.joint_vel);
  CHECK(back.joint_tau == h.joint_tau);
  // A broken row is a clear error naming the line.
  std::ofstream(c.dir / "bad.csv") << "time,a,b\n0,1,2\n0.1,1\n";
  CHECK_THAT(test_util::error_of([&] { read_ginga_csv((c.dir / "bad.csv").string()); }), Catch::Contains("bad.csv:3"));
}

TEST_CASE("The NPZ holds the BeyondMimic arrays with their shapes", "[sim][export]") {
  const Checked& c = checked();
  const HardwareTrajectory h = resample_for_hardware(c.m.get(), c.t, 50);
  ExportMetadata meta;
  const std::string bytes = format_export(c.m.get(), h, ExportFormat::npz, meta, true, true);
  zip_error_t err;
  zip_source_t* src = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &err);
  zip_t* z = zip_open_from_source(src, ZIP_RDONLY, &err);
  REQUIRE(z);
  const std::string T = std::to_string(h.frames), B = std::to_string(c.m->nbody - 1),
                    J = std::to_string(h.joint_names.size());
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"fps.npy", "()"},
      {"joint_pos.npy", "(" + T + ", " + J + ")"},
      {"joint_vel.npy", "(" + T + ", " + J + ")"},
      {"body_pos_w.npy", "(" + T + ", " + B + ", 3)"},
      {"body_quat_w.npy", "(" + T + ", " + B + ", 4)"},
      {"body_lin_vel_w.npy", "(" + T + ", " + B + ", 3)"},
      {"body_ang_vel_w.npy", "(" + T + ", " + B + ", 3)"}};
  for (const auto& [name, shape] : expected) {
    zip_file_t* f = zip_fopen(z, name.c_str(), 0);
    REQUIRE(f);
    char head[128] = {};
    zip_fread(f, head, sizeof head - 1);
    zip_fclose(f);
    const std::string header(head + 10, 100);
    INFO(name << ": " << header);
    CHECK(std::string(head, 6) == "\x93NUMPY");
    CHECK(header.find("'shape': " + shape.substr(0, shape.size() - 1)) != std::string::npos);
  }
  zip_close(z);
  CHECK(meta.body_names.size() == static_cast<size_t>(c.m->nbody - 1));
}

TEST_CASE("A failed write leaves no file behind", "[sim][export]") {
  const Checked& c = checked();
  const std::string missing_dir = (c.dir / "no_such_dir" / "out.csv").string();
  CHECK_THROWS_AS(tga::write_file_atomic(missing_dir, "data"), tga::InputError);
  CHECK_FALSE(std::filesystem::exists(c.dir / "no_such_dir"));
  // An existing file is replaced whole or not at all: no temp files remain.
  const std::string path = (c.dir / "keep.csv").string();
  tga::write_file_atomic(path, "old\n");
  tga::write_file_atomic(path, "new\n");
  CHECK(tga::read_file(path) == "new\n");
  int leftovers = 0;
  for (const auto& e : std::filesystem::directory_iterator(c.dir))
    leftovers += e.path().string().find(".ginga-tmp.") != std::string::npos;
  CHECK(leftovers == 0);
}

namespace {
// A binary STL of one tetrahedron with its far corners at `size`.
void write_tetrahedron_stl(const std::filesystem::path& path, float size) {
  const float v[4][3] = {{0, 0, 0}, {size, 0, 0}, {0, size, 0}, {0, 0, size}};
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  std::ofstream f(path, std::ios::binary);
  const std::string header(80, ' ');
  f.write(header.data(), 80);
  const uint32_t n = 4;
  f.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& face : faces) {
    const float normal[3] = {0, 0, 0};
    f.write(reinterpret_cast<const char*>(normal), sizeof normal);
    for (int k : face) f.write(reinterpret_cast<const char*>(v[k]), sizeof v[k]);
    const uint16_t attributes = 0;
    f.write(reinterpret_cast<const char*>(&attributes), 2);
  }
}
}  // namespace

TEST_CASE("The model digest hashes the meshes where MuJoCo finds them: the scene's meshdir", "[sim][export]") {
  // A scene including a robot whose own <compiler meshdir> MuJoCo overrides by the scene's (set after the include).
  const auto dir = test_util::temp_dir("model-files");
  std::filesystem::create_directories(dir / "robot" / "meshes");
  std::ofstream(dir / "robot" / "robot.xml")
      << "<mujoco><compiler meshdir=\"assets\"/><asset><mesh name=\"hull\" file=\"hull.stl\"/></asset>\n"
         "<worldbody><body><freejoint/><geom type=\"mesh\" mesh=\"hull\"/></body></worldbody></mujoco>\n";
  std::ofstream(dir / "scene.xml") << "<mujoco><include file=\"robot/robot.xml\"/>\n"
                                      "<compiler meshdir=\"robot/meshes\"/></mujoco>\n";
  const std::filesystem::path mesh = dir / "robot" / "meshes" / "hull.stl";
  write_tetrahedron_stl(mesh, 0.1f);
  const std::string scene = (dir / "scene.xml").string();
  // MuJoCo itself loads this mesh (no robot/assets folder exists): the rule the digest follows.
  const retarget::ModelPtr m = retarget::load_model(scene);
  REQUIRE(m->nmesh == 1);
  const std::vector<std::string> files = retarget::model_files(scene);
  REQUIRE(files.size() == 3);
  CHECK(std::filesystem::equivalent(files[2], mesh));
  const std::string before = retarget::model_digest(scene);
  write_tetrahedron_stl(mesh, 0.2f);
  CHECK(retarget::model_digest(scene) != before);
  // A mesh the MJCF names but that is missing is an error naming the MJCF, its line and the file.
  std::filesystem::remove(mesh);
  CHECK_THAT(test_util::error_of([&] { retarget::model_digest(scene); }),
             Catch::Contains("robot.xml:1") && Catch::Contains("hull.stl"));
}

TEST_CASE("A file that includes itself is refused by the model digest, not recursed into", "[sim][export]") {
  const auto dir = test_util::temp_dir("model-files-cycle");
  std::ofstream(dir / "a.xml") << "<mujoco><include file=\"b.xml\"/></mujoco>\n";
  std::ofstream(dir / "b.xml") << "<mujoco><include file=\"a.xml\"/></mujoco>\n";
  CHECK_THAT(test_util::error_of([&] { retarget::model_digest((dir / "a.xml").string()); }),
             Catch::Contains("b.xml") && Catch::Contains("a.xml") && Catch::Contains("includes itself"));
}

TEST_CASE("The G1 scene's digest covers every mesh MuJoCo loads", "[sim][export]") {
  const std::string scene = std::string(GINGA_SOURCE_DIR) + "/models/unitree_g1/scene.xml";
  if (!std::filesystem::exists(test_util::shared_data("../robots/unitree_g1/g1.xml"))) {
    WARN("../shared/robots/unitree_g1 absent: the G1 scene case is skipped");
    return;
  }
  const retarget::ModelPtr m = retarget::load_model(scene);
  int meshes = 0;
  for (const auto& f : retarget::model_files(scene)) {
    REQUIRE(std::filesystem::is_regular_file(f));
    meshes += std::filesystem::path(f).parent_path().filename() == "assets";
  }
  CHECK(meshes == m->nmesh);
  CHECK(m->nmesh == 35);
}
