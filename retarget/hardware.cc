#include "retarget/hardware.h"

#include <filesystem>

#include "retarget/retarget.h"
#include "tga/error.h"
#include "tga/yaml_util.h"

namespace retarget {

namespace {

HardwareLimits read_hardware_limits(const std::string& path) {
  const std::string text = tga::read_file(path);
  const YAML::Node root = tga::load_yaml(text, path);
  if (!root.IsMap())
    throw tga::InputError(path, 0,
                          "expected hardware limits: a map (robot, control_rate_hz, joint_velocity_limit_rad_s, ...)");
  HardwareLimits h;
  h.path = path;
  h.sha256 = sha256_hex(text);
  auto number = [&](const YAML::Node& n, const std::string& field, double lo, double hi) {
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      throw tga::InputError(path, tga::yaml_line(n), "field '" + field + "': expected a number");
    }
    if (!(v >= lo && v <= hi)) throw tga::InputError(path, tga::yaml_line(n), "field '" + field + "': out of range");
    return v;
  };
  tga::require_known_keys(
      root,
      {"robot", "control_rate_hz", "joint_velocity_limit_rad_s", "joint_acceleration_limit_rad_s2", "torque_limit_nm",
       "continuous_torque_nm", "no_load_speed_rad_s", "margins", "controller", "balance"},
      path);
  if (root["robot"]) h.robot = root["robot"].as<std::string>();
  if (root["joint_acceleration_limit_rad_s2"])
    h.acceleration_limit_rad_s2 =
        number(root["joint_acceleration_limit_rad_s2"], "joint_acceleration_limit_rad_s2", 1e-3, 1e6);
  if (root["continuous_torque_nm"])
    h.continuous_torque_nm = number(root["continuous_torque_nm"], "continuous_torque_nm", 1e-6, 1e6);
  if (root["no_load_speed_rad_s"])
    h.no_load_speed_rad_s = number(root["no_load_speed_rad_s"], "no_load_speed_rad_s", 1e-3, 1000);
  if (root["control_rate_hz"]) h.control_rate_hz = number(root["control_rate_hz"], "control_rate_hz", 1, 100000);
  if (const YAML::Node v = root["joint_velocity_limit_rad_s"]) {
    if (v.IsMap()) {
      for (const auto& kv : v) {
        const std::string joint = kv.first.as<std::string>();
        const double lim = number(kv.second, "joint_velocity_limit_rad_s." + joint, 1e-3, 1000);
        if (joint == "default")
          h.velocity_limit_rad_s = lim;
        else
          h.joint_velocity_rad_s[joint] = lim;
      }
    } else {
      h.velocity_limit_rad_s = number(v, "joint_velocity_limit_rad_s", 1e-3, 1000);
    }
  }
  if (const YAML::Node t = root["torque_limit_nm"]) {
    if (!(t.IsScalar() && t.as<std::string>() == "from_actuators"))
      h.torque_limit_nm = number(t, "torque_limit_nm", 1e-6, 1e6);
  }
  if (const YAML::Node c = root["controller"]) {
    tga::require_known_keys(c, {"latency_periods", "feedforward", "command"}, path, "controller.");
    if (c["latency_periods"])
      h.latency_periods = static_cast<int>(number(c["latency_periods"], "controller.latency_periods", 0, 100));
    if (const YAML::Node f = c["feedforward"]) {
      const std::string v = f.as<std::string>();
      if (v != "true" && v != "false")
        throw tga::InputError(path, tga::yaml_line(f), "field 'controller.feedforward': expected true or false");
      h.feedforward = v == "true";
    }
    if (const YAML::Node k = c["command"]) {
      const std::string v = k.as<std::string>();
      if (v != "full" && v != "position")
        throw tga::InputError(path, tga::yaml_line(k), "field 'controller.command': expected full or position");
      h.command = v == "full" ? CommandKind::full : CommandKind::position_only;
    }
  }
  if (const YAML::Node m = root["margins"]) {
    tga::require_known_keys(m, {"position_rad", "velocity_share", "torque_share"}, path, "margins.");
    if (m["position_rad"]) h.position_margin_rad = number(m["position_rad"], "margins.position_rad", 0, 1);
    if (m["velocity_share"]) h.velocity_share = number(m["velocity_share"], "margins.velocity_share", 0.01, 1);
    if (m["torque_share"]) h.torque_share = number(m["torque_share"], "margins.torque_share", 0.01, 1);
  }
  if (const YAML::Node b = root["balance"]) {
    tga::require_known_keys(b, {"zmp_margin_share"}, path, "balance.");
    if (b["zmp_margin_share"])
      h.zmp_margin_share = number(b["zmp_margin_share"], "balance.zmp_margin_share", 0.01, 0.95);
  }
  return h;
}

}  // namespace

HardwareLimits load_hardware_limits(const std::string& path) {
  return tga::with_yaml_errors(path, [&] { return read_hardware_limits(path); });
}

const char* command_kind_name(CommandKind kind) {
  return kind == CommandKind::full ? "position+velocity+torque" : "position";
}

std::string hardware_file_beside(const std::string& robot_path, const std::string& map_path) {
  for (const std::string& beside : {robot_path, map_path}) {
    if (beside.empty()) continue;
    const std::filesystem::path p = std::filesystem::path(beside).parent_path() / "hardware.yaml";
    if (std::filesystem::exists(p)) return p.string();
  }
  return "";
}

std::optional<HardwareLimits> hardware_limits_beside(const std::string& robot_path, const std::string& map_path) {
  const std::string file = hardware_file_beside(robot_path, map_path);
  if (file.empty()) return std::nullopt;
  return load_hardware_limits(file);
}

}  // namespace retarget
