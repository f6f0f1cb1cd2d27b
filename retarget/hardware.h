// Hardware limits of a robot (models/NAME/hardware.yaml): what the check
// verifies and the export enforces, with the safety margins to keep.
#pragma once
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>

namespace retarget {

// What the hardware's controller is sent each period: position,
// velocity and torque feed-forward (ginga CSV, ROS), or positions only
// (Unitree CSV, NPZ: the servo's own PD against zero velocity).
enum class CommandKind { full, position_only };
const char* command_kind_name(CommandKind kind);  // "position+velocity+torque", "position"

// value / allowed in percent, rounded up to 0.1 %: a value just over what
// is allowed never prints as 100.0 % (or as equal at two decimals).
inline double share_rounded_up(double value, double allowed) { return std::ceil(1000 * value / allowed) / 10; }

struct HardwareLimits {
  std::string path, robot;
  std::string sha256;  // of the bytes these limits were read from (a file edited later has another)
  double control_rate_hz = 500;
  // The controller (hardware.yaml `controller:`): what the check simulates.
  int latency_periods = 0;
  bool feedforward = true;
  CommandKind command = CommandKind::full;
  double velocity_limit_rad_s = 0;                     // every joint (0: none given)
  std::map<std::string, double> joint_velocity_rad_s;  // per joint, over the default
  double torque_limit_nm = 0;                          // stall torque; 0: the actuators' own (forcerange / ctrlrange)
  double acceleration_limit_rad_s2 = 0;                // every joint (0: none given)
  double continuous_torque_nm = 0;                     // RMS over the dance, every joint (0: none given)
  // Torque-speed envelope (0: none given): a servo driving at speed v gives
  // at most stall x (1 - |v| / no_load_speed), the stall torque being the
  // joint's torque limit.
  double no_load_speed_rad_s = 0;
  double position_margin_rad = 0, velocity_share = 1, torque_share = 1;
  // The ZMP filter's margin as a share of the support's inner radius
  // (hardware.yaml `balance:`; 0: the filter's default): what the robot's
  // servos and feet need kept free for their tracking error.
  double zmp_margin_share = 0;
  // The torque the envelope allows at joint speed v while driving (torque
  // and speed of one sign); braking is bounded by the stall torque alone.
  double envelope_torque_nm(double stall_nm, double torque_nm, double speed) const {
    if (no_load_speed_rad_s <= 0 || torque_nm * speed <= 0) return stall_nm;
    return stall_nm * std::max(0.0, 1 - std::abs(speed) / no_load_speed_rad_s);
  }
  // What the check and export allow: the envelope less the torque margin.
  double allowed_torque_nm(double stall_nm, double torque_nm, double speed) const {
    return torque_share * envelope_torque_nm(stall_nm, torque_nm, speed);
  }
  double velocity_limit(const std::string& joint) const {
    const auto it = joint_velocity_rad_s.find(joint);
    return it != joint_velocity_rad_s.end() ? it->second : velocity_limit_rad_s;
  }
};

// Throws tga::InputError naming the field and line.
HardwareLimits load_hardware_limits(const std::string& path);
// hardware.yaml beside the robot's MJCF, else beside its landmark map (a
// third-party MJCF kept elsewhere, its map and limits in models/NAME/), if
// there is one.
std::optional<HardwareLimits> hardware_limits_beside(const std::string& robot_path, const std::string& map_path = "");
// The hardware.yaml hardware_limits_beside reads (empty: none).
std::string hardware_file_beside(const std::string& robot_path, const std::string& map_path = "");

}  // namespace retarget
