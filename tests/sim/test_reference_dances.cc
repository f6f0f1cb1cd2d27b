#include <catch2/catch.hpp>

#include "retarget/pipeline.h"
#include "sim/sim.h"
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
