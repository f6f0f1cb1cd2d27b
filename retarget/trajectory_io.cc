#include "retarget/trajectory_io.h"

#include <nlohmann/json.hpp>

#include <cmath>

#include "tga/error.h"
#include "tga/limits.h"

namespace retarget {

std::vector<std::string> qpos_names(const mjModel* m) {
  std::vector<std::string> out;
  for (int j = 0; j < m->njnt; ++j) {
    const char* n = mj_id2name(m, mjOBJ_JOINT, j);
    const std::string name = n ? n : "joint" + std::to_string(j);
    switch (m->jnt_type[j]) {
      case mjJNT_FREE:
        for (const char* s : {"x", "y", "z", "qw", "qx", "qy", "qz"}) out.push_back(name + "_" + s);
        break;
      case mjJNT_BALL:
        for (const char* s : {"qw", "qx", "qy", "qz"}) out.push_back(name + "_" + s);
        break;
      default: out.push_back(name);
    }
  }
  return out;
}

std::vector<std::string> actuator_names(const mjModel* m) {
  std::vector<std::string> out;
  for (int a = 0; a < m->nu; ++a) {
    const char* n = mj_id2name(m, mjOBJ_ACTUATOR, a);
    out.push_back(n ? n : "actuator" + std::to_string(a));
  }
  return out;
}

namespace {

// A margin in mm, null where undefined (no ZMP, or none measured).
nlohmann::json or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json mm_or_null(double m) { return or_null(1000 * m); }

// report.speed and report.feet (docs/formats.md): null where not measured.
nlohmann::json speed_report(const std::optional<SpeedExcess>& e) {
  if (!e) return nullptr;
  const bool moved = !e->fastest_joint.empty();
  return {{"limit_rad_s", e->limit_rad_s},
          {"joints_over", e->joints_over},
          {"joint_seconds_over", e->joint_seconds_over},
          {"fastest_joint", moved ? nlohmann::json(e->fastest_joint) : nlohmann::json(nullptr)},
          {"peak_rad_s", e->peak_rad_s},
          {"peak_at_s", moved ? nlohmann::json(e->peak_at_s) : nlohmann::json(nullptr)},
          {"reached", e->reached()}};
}
nlohmann::json feet_report(const std::optional<FeetOffTarget>& e) {
  if (!e) return nullptr;
  return {{"tolerance_mm", 1000 * e->tolerance_m},
          {"worst_mm", 1000 * e->worst_m},
          {"worst_at_s", e->worst_at_s},
          {"seconds_over", e->seconds_over},
          {"reached", e->reached()}};
}

}  // namespace

void validate_trajectory_file(const TrajectoryFile& t, const std::string& path) {
  namespace lim = tga::limits;
  const JointTrajectory& tr = t.trajectory;
  lim::require_rate_hz(tr.rate_hz, path, 0, "field 'rate_hz'");
  lim::require_time_s(tr.start_s, path, 0, "field 'start_s'");
  if (tr.frames < 1) throw tga::InputError(path, 0, "field 'frames': expected at least 1");
  lim::require_motion_work(tr.frames / tr.rate_hz, tr.rate_hz, 1, path, "field 'frames'");
  if (t.nq < 1 || t.nv < 0 || t.nq > 100 * lim::kMaxJoints || t.nv > 100 * lim::kMaxJoints)
    throw tga::InputError(
        path, 0,
        "fields 'robot.nq', 'robot.nv': " + std::to_string(t.nq) + ", " + std::to_string(t.nv) + " out of range");
  if (static_cast<int>(t.qpos_names.size()) != t.nq)
    throw tga::InputError(
        path, 0,
        "field 'robot.qpos_names': " + std::to_string(t.qpos_names.size()) + " names for nq " + std::to_string(t.nq));
  if (t.beats_per_bar < 0 || t.beats_per_bar > lim::kMaxBeatsPerBar)
    throw tga::InputError(path, 0, "field 'beats_per_bar': expected 0 .. " + std::to_string(lim::kMaxBeatsPerBar));
  lim::require_range(t.amplitude_asked, 0, 10, path, 0, "field 'source.amplitude'", "", "amplitude limit");
  if (!std::isnan(t.amplitude_kept) || !std::isnan(t.amplitude_kept_mean)) {  // NaN: not recorded (an older file)
    lim::require_range(t.amplitude_kept, 0, 10, path, 0, "field 'report.amplitude_kept.least'", "", "amplitude limit");
    lim::require_range(t.amplitude_kept_mean, 0, 10, path, 0, "field 'report.amplitude_kept.mean'", "",
                       "amplitude limit");
    // Each frame keeps at most the amplitude asked: least <= mean <= asked.
    if (!(t.amplitude_kept <= t.amplitude_kept_mean + 1e-9 && t.amplitude_kept_mean <= t.amplitude_asked + 1e-9))
      throw tga::InputError(path, 0,
                            "field 'report.amplitude_kept': expected least <= mean <= the amplitude asked "
                            "(source.amplitude)");
  }
  auto times = [&](const std::vector<double>& v, const char* field) {
    lim::require_count(static_cast<double>(v.size()), lim::kMaxBeats, path, 0, std::string("field '") + field + "'",
                       "times");
    for (size_t i = 0; i < v.size(); ++i) {
      lim::require_time_s(v[i], path, 0, std::string("field '") + field + "[" + std::to_string(i) + "]'");
      if (i > 0 && !(v[i] > v[i - 1]))
        throw tga::InputError(path, 0, std::string("field '") + field + "': times must increase");
    }
  };
  times(t.beat_times, "beat_times");
  times(t.key_times, "key_pose_times");
  const std::pair<const char*, const std::vector<double>*> rows[] = {
      {"qpos", &tr.qpos}, {"qvel", &tr.qvel}, {"qacc", &tr.qacc}, {"tau_ff", &tr.tau_ff}};
  for (const auto& [name, v] : rows)
    for (size_t i = 0; i < v->size(); ++i)
      if (!std::isfinite((*v)[i]))
        throw tga::InputError(path, 0,
                              std::string("field '") + name + "': value " + std::to_string(i) + " is not finite");
}

void require_matches_robot(const mjModel* m, const TrajectoryFile& t, const std::string& path) {
  if (t.nq != m->nq || t.nv != m->nv)
    throw tga::InputError(path, 0,
                          "the scene's robot has nq " + std::to_string(m->nq) + ", nv " + std::to_string(m->nv) +
                              "; the trajectory " + std::to_string(t.nq) + ", " + std::to_string(t.nv));
  if (t.trajectory.tau_ff.empty()) return;
  const std::vector<std::string> robot = actuator_names(m);
  if (t.actuator_names.size() != robot.size())
    throw tga::InputError(path, 0,
                          "the trajectory's field 'actuator_names': " + std::to_string(t.actuator_names.size()) +
                              " names, this robot has " + std::to_string(robot.size()) + " actuators");
  for (size_t a = 0; a < robot.size(); ++a)
    if (t.actuator_names[a] != robot[a])
      throw tga::InputError(path, 0,
                            "the trajectory's field 'actuator_names[" + std::to_string(a) + "]' is '" +
                                t.actuator_names[a] + "', this robot's actuator " + std::to_string(a) + " is '" +
                                robot[a] + "'");
}

std::string format_trajectory_json(const TrajectoryFile& t) {
  nlohmann::json j;
  j["format"] = "ginga-trajectory";
  j["version"] = TrajectoryFile::kSchemaVersion;
  j["robot"] = {{"file", t.robot_path},
                {"sha256", t.robot_sha256},
                {"name", t.robot_name},
                {"nq", t.nq},
                {"nv", t.nv},
                {"qpos_names", t.qpos_names},
                {"quaternion_order", "wxyz (MuJoCo)"}};
  j["source"] = {{"model", t.model_path},          {"mode", t.mode},   {"variability", t.variability}, {"seed", t.seed},
                 {"amplitude", t.amplitude_asked}, {"map", t.map_path}};
  j["rate_hz"] = t.trajectory.rate_hz;
  j["start_s"] = t.trajectory.start_s;
  j["frames"] = t.trajectory.frames;
  j["beat_times"] = t.beat_times;
  j["beats_per_bar"] = t.beats_per_bar;
  j["key_pose_times"] = t.key_times;
  nlohmann::json res;
  for (int k = 0; k < tga::kTga20JointCount; ++k)
    res[std::string(tga::tga20_name(k))] = {{"mean_mm", t.residual_mean_mm[static_cast<size_t>(k)]},
                                            {"max_mm", t.residual_max_mm[static_cast<size_t>(k)]}};
  j["report"] = {{"landmark_residual", res},
                 {"min_com_margin_mm", t.min_com_margin_mm},
                 {"self_contact_key_poses", t.self_contact_key_poses},
                 {"max_pelvis_tilt_deg", t.max_pelvis_tilt_deg},
                 {"velocity_scaled", t.scaled},
                 {"amplitude_kept", {{"least", t.amplitude_kept}, {"mean", t.amplitude_kept_mean}}},
                 {"zmp",
                  {{"min_margin_before_mm", mm_or_null(t.zmp.zmp_margin_before_m)},
                   {"min_margin_mm", mm_or_null(t.zmp.zmp_margin_after_m)},
                   {"outside_before_s", t.zmp.outside_before_s},
                   {"outside_s", t.zmp.outside_after_s},
                   {"min_margin_at_s", or_null(t.zmp.worst_at_s)},
                   {"load_share_there", or_null(t.zmp.worst_load_share)},
                   {"undefined_s", t.zmp.zmp_undefined_s},
                   {"max_pelvis_shift_mm", 1000 * t.zmp.max_shift_m},
                   {"passes", t.zmp.passes},
                   {"target_mm", 1000 * t.zmp.zmp_margin_target_m},
                   {"amplitude", t.zmp.amplitude},
                   {"amplitude_mean", t.zmp.mean_amplitude},
                   {"friction_use_before", t.zmp.friction_use_before},
                   {"friction_use", t.zmp.friction_use_after},
                   {"reached", t.zmp.reached}}},
                 {"speed", speed_report(t.speed)},
                 {"feet", feet_report(t.feet)}};
  auto rows = [&](const std::vector<double>& v, int width) {
    nlohmann::json a = nlohmann::json::array();
    for (int f = 0; f < t.trajectory.frames; ++f)
      a.push_back(std::vector<double>(v.begin() + f * width, v.begin() + (f + 1) * width));
    return a;
  };
  j["qpos"] = rows(t.trajectory.qpos, t.nq);
  j["qvel"] = rows(t.trajectory.qvel, t.nv);
  j["qacc"] = rows(t.trajectory.qacc, t.nv);
  if (!t.trajectory.tau_ff.empty()) {
    j["actuator_names"] = t.actuator_names;
    j["tau_ff"] = rows(t.trajectory.tau_ff, static_cast<int>(t.actuator_names.size()));
  }
  return j.dump() + "\n";
}

std::string format_trajectory_csv(const TrajectoryFile& t) {
  std::string out = "# ginga trajectory: qpos at " + std::to_string(t.trajectory.rate_hz) + " Hz, robot " +
                    t.robot_path + " (sha256 " + t.robot_sha256 + "), quaternions wxyz\ntime";
  for (const auto& n : t.qpos_names) out += "," + n;
  out += "\n";
  char buf[48];
  for (int f = 0; f < t.trajectory.frames; ++f) {
    int n = std::snprintf(buf, sizeof buf, "%.6f", t.trajectory.start_s + f / t.trajectory.rate_hz);
    out.append(buf, static_cast<size_t>(n));
    for (int c = 0; c < t.nq; ++c) {
      n = std::snprintf(buf, sizeof buf, ",%.9g", t.trajectory.qpos[static_cast<size_t>(f * t.nq + c)]);
      out.append(buf, static_cast<size_t>(n));
    }
    out += "\n";
  }
  return out;
}

std::string trajectory_digest(const TrajectoryFile& t) {
  std::string bytes =
      t.robot_sha256 + "\n" + std::to_string(t.nq) + " " + std::to_string(t.nv) + " " + std::to_string(t.seed) + "\n";
  for (const auto& n : t.qpos_names) bytes += n + ",";
  for (const auto& n : t.actuator_names) bytes += n + ",";
  auto add = [&](const std::vector<double>& v) {
    bytes += "|" + std::to_string(v.size()) + "|";
    bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  };
  add({t.trajectory.rate_hz, t.trajectory.start_s, static_cast<double>(t.trajectory.frames)});
  for (const auto* v :
       {&t.beat_times, &t.key_times, &t.trajectory.qpos, &t.trajectory.qvel, &t.trajectory.qacc, &t.trajectory.tau_ff})
    add(*v);
  return sha256_hex(bytes);
}

}  // namespace retarget
