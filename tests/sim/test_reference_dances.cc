#include <catch2/catch.hpp>

#include <filesystem>

#include "retarget/pipeline.h"
#include "sim/sim.h"
#include "test_util.h"
#include "tools/app/job_run.h"

// The acceptance test of the certificate: the built-in reference dances,
// retargeted with default settings (planted feet), pass the full check on
// both built-in robots. Shortened to 8 s (4+ bars) to keep the suite fast.
namespace {
void dance_passes(const std::string& job_name) {
  const ginga_app::Job job = ginga_app::load_job(std::string(GINGA_SOURCE_DIR) + "/scenes/" + job_name + ".yaml");
  retarget::RetargetRequest q = ginga_app::request_of_job(job);
  q.seconds = 8;
  const retarget::RetargetRun run = retarget::retarget_dance(q);
  const retarget::ModelPtr scene = retarget::load_model(job.scene);
  const sim::CheckReport r = sim::track_and_check(scene.get(), run.file, sim::SimOptions{});
  std::string failures;
  for (const auto& c : r.checks)
    if (!c.pass) failures += c.name + ": " + c.detail + "; ";
  INFO(job_name << " " << failures);
  CHECK(r.pass);
  CHECK(r.feedforward);
  CHECK(r.simulated_s > 8);
}
}  // namespace

TEST_CASE("Reference samba passes on ginga_mini", "[sim][dance]") { dance_passes("samba_mini"); }
TEST_CASE("Reference Charleston passes on ginga_mini", "[sim][dance]") { dance_passes("charleston_mini"); }
TEST_CASE("Reference samba passes on ginga_h", "[sim][dance]") { dance_passes("samba_h"); }
TEST_CASE("Reference Charleston passes on ginga_h", "[sim][dance]") { dance_passes("charleston_h"); }

TEST_CASE("The Unitree G1 plans its ZMP with its hardware.yaml's margin", "[sim][dance][g1]") {
  // models/unitree_g1/hardware.yaml: balance.zmp_margin_share 0.6 (a push's
  // capture-point offset and the servos' tracking need more room than 0.5
  // of the inner radius leaves on its sole spheres, docs/method.md s.9).
  // The same map in a folder without a hardware.yaml plans with the default.
  const std::string g1 = test_util::shared_data("../robots/unitree_g1/g1.xml");
  if (!std::filesystem::exists(g1)) {
    WARN("skipped: " << g1 << " is absent (../shared/robots is not on this machine)");
    return;
  }
  const std::string map = std::string(GINGA_SOURCE_DIR) + "/models/unitree_g1/tga_map.yaml";
  const auto bare = test_util::temp_dir("g1-map");
  std::filesystem::copy_file(map, bare / "tga_map.yaml", std::filesystem::copy_options::overwrite_existing);
  retarget::RetargetRequest q =
      ginga_app::request_of_job(ginga_app::load_job(std::string(GINGA_SOURCE_DIR) + "/scenes/samba_h.yaml"));
  q.robot = g1, q.seconds = 3, q.amplitude = 0.3;
  q.map = map;
  const retarget::RetargetRun with = retarget::retarget_dance(q);
  q.map = (bare / "tga_map.yaml").string();
  const retarget::RetargetRun without = retarget::retarget_dance(q);
  REQUIRE(without.file.zmp.zmp_margin_target_m > 0);
  CHECK(with.file.zmp.zmp_margin_target_m / without.file.zmp.zmp_margin_target_m == Approx(0.6 / 0.5));
  CHECK(with.file.zmp.zmp_margin_after_m >= with.file.zmp.zmp_margin_target_m - 1e-3);
  std::filesystem::remove_all(bare);
}
