#include <catch2/catch.hpp>
#include <fstream>

#include "retarget/job.h"
#include "test_util.h"

using namespace retarget;

TEST_CASE("Job files: every shipped job loads and paths resolve", "[job]") {
  for (const char* name : {"samba_mini", "charleston_mini", "samba_h", "charleston_h"}) {
    const Job j = load_job(std::string(GINGA_SOURCE_DIR) + "/scenes/" + name + ".yaml");
    CHECK(std::filesystem::exists(j.robot));
    CHECK(std::filesystem::exists(j.scene));
    CHECK(j.mode == "planted");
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
  CHECK_THAT(err("dance: {reference: tango}\n" + robot), Catch::Contains("job.yaml:1:") && Catch::Contains("dance.reference"));
  CHECK_THAT(err("dance: {reference: samba, model: m.yaml}\n" + robot), Catch::Contains("exactly one of"));
  CHECK_THAT(err("dance: {reference: samba, resolution: 3}\n" + robot), Catch::Contains("dance.resolution"));
  CHECK_THAT(err("dance: {reference: samba, seconds: abc}\n" + robot), Catch::Contains("dance.seconds"));
  CHECK_THAT(err("dance: {reference: samba}\n"), Catch::Contains("missing field 'robot'"));
  CHECK_THAT(err("dance: {reference: samba}\nrobot: nowhere.xml\n"), Catch::Contains("does not exist"));
  CHECK_THAT(err("dance: {reference: samba}\n" + robot + "mode: dance\n"), Catch::Contains("field 'mode'"));
}
