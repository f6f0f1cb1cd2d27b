// Hardware limits (hardware.yaml beside a robot): the shipped files, and bad ones.
#include <catch2/catch.hpp>
#include <fstream>

#include "retarget/hardware.h"
#include "retarget/retarget.h"
#include "test_util.h"

using namespace retarget;

TEST_CASE("Hardware limits: the shipped files load, bad ones are clear errors", "[job]") {
  const auto mini = load_hardware_limits(std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/hardware.yaml");
  CHECK(mini.velocity_limit("l_knee") == 5.5);
  CHECK(mini.torque_limit_nm == 2.5);
  CHECK(mini.velocity_share == 0.8);
  const auto h = load_hardware_limits(std::string(GINGA_SOURCE_DIR) + "/models/ginga_h/hardware.yaml");
  CHECK(h.velocity_limit("l_knee") == 14.0);
  CHECK(h.velocity_limit("l_hip_pitch") == 9.0);
  CHECK(h.torque_limit_nm == 0);  // from the actuators
  CHECK(hardware_limits_beside(std::string(GINGA_SOURCE_DIR) + "/models/ginga_h/ginga_h.xml").has_value());
  CHECK_FALSE(hardware_limits_beside("/usr/share/mujoco/model/humanoid/humanoid.xml").has_value());
  const auto dir = test_util::temp_dir("hardware");
  auto err = [&](const std::string& text) {
    std::ofstream(dir / "hardware.yaml") << text;
    return test_util::error_of([&] { load_hardware_limits((dir / "hardware.yaml").string()); });
  };
  CHECK_THAT(err("robot: x\njoint_velocity_limit_rad_s: fast\n"),
             Catch::Contains("hardware.yaml:2:") && Catch::Contains("joint_velocity_limit_rad_s"));
  CHECK_THAT(err("margins:\n  torque_share: 3\n"), Catch::Contains("margins.torque_share"));
  // The ZMP filter's margin for a robot (balance:), within (0, 1) of the inner radius.
  CHECK(h.zmp_margin_share == 0);  // none given: the filter's default
  std::ofstream(dir / "hardware.yaml") << "balance:\n  zmp_margin_share: 0.6\n";
  CHECK(load_hardware_limits((dir / "hardware.yaml").string()).zmp_margin_share == 0.6);
  CHECK_THAT(err("balance:\n  zmp_margin_share: 1.5\n"),
             Catch::Contains("hardware.yaml:2:") && Catch::Contains("balance.zmp_margin_share"));
  CHECK_THAT(err("balance:\n  zmp_share: 0.6\n"), Catch::Contains("zmp_share"));
}

TEST_CASE("Hardware limits carry the digest of the bytes they were read from", "[job]") {
  const auto dir = test_util::temp_dir("hardware_digest");
  const std::string path = (dir / "hardware.yaml").string();
  std::ofstream(path) << "robot: x\ncontrol_rate_hz: 500\n";
  const HardwareLimits read = load_hardware_limits(path);
  CHECK(read.sha256 == sha256_hex("robot: x\ncontrol_rate_hz: 500\n"));
  // Edited after it was read (as during a long check): the limits in use keep the old digest.
  std::ofstream(path) << "robot: x\ncontrol_rate_hz: 1000\n";
  CHECK(read.sha256 != sha256_file(path));
}
