// Hardware limits of a robot (models/NAME/hardware.yaml): what the check
// verifies and the export enforces, with the safety margins to keep.
#pragma once
#include <map>
#include <optional>
#include <string>

namespace retarget {

struct HardwareLimits {
  std::string path, robot;
  double control_rate_hz = 500;
  double velocity_limit_rad_s = 0;                    // every joint (0: none given)
  std::map<std::string, double> joint_velocity_rad_s;  // per joint, over the default
  double torque_limit_nm = 0;                          // 0: the actuators' own (forcerange / ctrlrange)
  double position_margin_rad = 0, velocity_share = 1, torque_share = 1;
  double velocity_limit(const std::string& joint) const {
    const auto it = joint_velocity_rad_s.find(joint);
    return it != joint_velocity_rad_s.end() ? it->second : velocity_limit_rad_s;
  }
};

// Throws tga::InputError naming the field and line.
HardwareLimits load_hardware_limits(const std::string& path);
// hardware.yaml beside the robot's MJCF, if there is one.
std::optional<HardwareLimits> hardware_limits_beside(const std::string& robot_path);

}  // namespace retarget
