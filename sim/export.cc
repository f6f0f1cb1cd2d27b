#include "sim/export.h"

#include <zip.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "retarget/actuator.h"
#include "retarget/hardware.h"
#include "retarget/model_files.h"
#include "sim/json_file.h"
#include "tga/error.h"
#include "tga/spline.h"

namespace sim {

namespace {

// A check's verdict from its own value, threshold and bound: what the
// report says must follow from what it measured.
bool check_holds(const JsonObject& c) {
  if (!c.has("value")) return false;  // null: undefined, nothing proved
  const double value = c.number("value"), threshold = c.number("threshold");
  const std::string bound = c.string("bound");
  if (bound != "at most" && bound != "at least")
    c.fail("bound", "must be 'at most' or 'at least', not '" + bound + "'");
  return bound == "at most" ? value <= threshold : value >= threshold;
}

// The checks' verdicts recomputed: failed and inconsistent ones named.
void read_checks(const JsonObject& j, CheckReportSummary& r) {
  const nlohmann::json& checks = j.array("checks");
  bool all_hold = !checks.empty();
  for (size_t i = 0; i < checks.size(); ++i) {
    const JsonObject c(checks[i], j.path(), "checks[" + std::to_string(i) + "]");
    const bool holds = check_holds(c);
    all_hold = all_hold && holds;
    const std::string name = c.string("name");
    if (!holds) r.failed.push_back(name);
    if (holds != c.boolean("pass")) r.inconsistent.push_back(name);
  }
  if (all_hold != r.pass) r.inconsistent.push_back("pass");
}

}  // namespace

CheckReportSummary read_check_report(const std::string& path) {
  const nlohmann::json doc =
      read_versioned_json(path, "ginga-check-report", CheckReport::kSchemaVersion, "ginga check report");
  const JsonObject j(doc, path);
  CheckReportSummary r;
  r.path = path;
  r.digest_ok = j.has("digest") && j.string("digest") == report_digest(doc);
  r.kind = j.string("kind");
  if (r.kind == "robust") r.rollouts = static_cast<int>(j.object("robustness").array("rollouts").size());
  r.pass = j.boolean("pass");
  r.robot_sha256 = j.object("robot").string("sha256");
  r.trajectory_sha256 = j.object("trajectory").string("sha256");
  r.scene = j.object("scene").string("file");
  r.scene_sha256 = j.object("scene").string("sha256");
  r.job = j.string_or("job", "");
  if (j.has("hardware")) {
    const JsonObject h = j.object("hardware");
    r.hardware_recorded = true;
    r.hardware_file = h.string("file"), r.hardware_sha256 = h.string("sha256");
  }
  const JsonObject c = j.object("controller");
  r.controller = {c.number("rate_hz"), static_cast<int>(c.integer("latency_periods", 0, 1000000)),
                  c.boolean("feedforward"), c.string("command")};
  r.simulated_s = j.number_or("simulated_s", 0.0);
  read_checks(j, r);
  if (j.has("gains")) {
    const nlohmann::json& gains = j.array("gains");
    for (size_t i = 0; i < gains.size(); ++i) {
      const JsonObject g(gains[i], path, "gains[" + std::to_string(i) + "]");
      PdGain pd;
      pd.name = g.string("actuator");
      pd.kp = g.number("kp"), pd.kd = g.number("kd");
      r.gains.push_back(pd);
    }
  }
  return r;
}

std::string validation_problem(const CheckReportSummary& r, const retarget::TrajectoryFile& t) {
  auto list = [](const std::vector<std::string>& names) {
    std::string out;
    for (const auto& f : names) out += (out.empty() ? "" : ", ") + f;
    return out;
  };
  if (!r.digest_ok) return "the check report was edited after ginga wrote it (its digest does not match)";
  if (!r.inconsistent.empty())
    return "the check report's verdicts do not follow from its values (" + list(r.inconsistent) + ")";
  if (r.kind == "kinematic")
    return "the check report is kinematic only: it proves no balance (run ginga check without --kinematic-only)";
  if (r.kind != "robust")
    return "the check report is a single nominal rollout: export needs the robust check (run ginga check without "
           "--nominal)";
  if (r.rollouts < kMinExportRollouts)
    return "the robust check ran " + std::to_string(r.rollouts) + " rollouts: export needs at least " +
           std::to_string(kMinExportRollouts);
  if (!r.failed.empty()) return "the check report is a FAIL (" + list(r.failed) + ")";
  const std::string digest = retarget::trajectory_digest(t);
  if (digest != r.trajectory_sha256)
    return "the report checked another trajectory (sha256 " + r.trajectory_sha256.substr(0, 16) + "...), this one is " +
           digest.substr(0, 16) + "...";
  if (r.robot_sha256 != t.robot_sha256)
    return "the report checked another robot file (sha256 " + r.robot_sha256.substr(0, 16) + "...)";
  const std::string now = retarget::model_digest(t.robot_path);
  if (now != t.robot_sha256)
    return "the robot file " + t.robot_path +
           " (or a file it includes) changed since the trajectory was made (sha256 " + now.substr(0, 16) + "...)";
  if (r.scene.empty() || !std::filesystem::is_regular_file(r.scene))
    return "the scene the report simulated (" + r.scene + ") is not there to verify";
  if (retarget::model_digest(r.scene) != r.scene_sha256)
    return "the scene " + r.scene + " (or a file it includes) changed since the check";
  return "";
}

std::string hardware_problem(const CheckReportSummary& r, const retarget::HardwareLimits& limits) {
  if (!r.hardware_recorded)
    return "the check report does not record the hardware.yaml it used (an older ginga): check again";
  const std::string used = r.hardware_file.empty() ? "the default limits" : r.hardware_file;
  const std::string& limits_path = limits.path;
  if (limits_path.empty())
    return r.hardware_file.empty() ? "" : "the check used " + used + ", export found no hardware.yaml (give --limits)";
  if (r.hardware_file.empty()) return "the check used the default limits, export is held to " + limits_path;
  const std::string& now = limits.sha256;
  if (now == r.hardware_sha256) return "";
  return "the hardware limits " + limits_path + " (sha256 " + now.substr(0, 16) +
         "...) are not the ones the check used (" + used + ", sha256 " + r.hardware_sha256.substr(0, 16) + "...)" +
         (limits_path == r.hardware_file ? ": the file changed since the check" : "");
}

bool position_only(ExportFormat f) { return f == ExportFormat::unitree_csv || f == ExportFormat::npz; }

std::string controller_problem(const CheckReportSummary& r, ExportFormat format) {
  const std::string needed = retarget::command_kind_name(position_only(format) ? retarget::CommandKind::position_only
                                                                               : retarget::CommandKind::full);
  if (r.controller.command == needed) return "";
  return "this format sends the controller " + needed + " commands, the report certified " + r.controller.command +
         " commands (set controller.command in hardware.yaml to what the robot runs and check again)";
}

std::optional<ExportFormat> parse_export_format(const std::string& s) {
  if (s == "ginga-csv") return ExportFormat::ginga_csv;
  if (s == "unitree-csv") return ExportFormat::unitree_csv;
  if (s == "npz") return ExportFormat::npz;
  if (s == "ros-yaml") return ExportFormat::ros_yaml;
  if (s == "ros-json") return ExportFormat::ros_json;
  return std::nullopt;
}

namespace {

// Resampled at its own knots a natural cubic spline evaluates, knot by knot,
// 1 * y_i + 0 * y_i+1 + 0 * (its curvature terms): y_i bit for bit while
// every y is finite and none is zero (a zero could come back with the other
// sign). Such values are taken as they are, without the spline.
bool spline_returns_knots(const std::vector<double>& knots, const std::vector<double>& times,
                          const Eigen::MatrixXd& values) {
  return knots == times && values.allFinite() && (values.array() != 0).all() &&
         values.cwiseAbs().maxCoeff() < 1e100;  // nor so large that the curvature terms overflow
}

// The qpos rows at the times: retarget::spline_qpos, or the rows themselves
// where it would return them (quaternions sign-aligned and renormalised as it does).
Eigen::MatrixXd resample_qpos(const mjModel* m, const std::vector<double>& knots, Eigen::MatrixXd q,
                              const std::vector<double>& times) {
  if (!spline_returns_knots(knots, times, q)) return retarget::spline_qpos(m, knots, std::move(q), times);
  for (int a : retarget::quaternion_qpos(m)) {
    for (Eigen::Index i = 1; i < q.rows(); ++i)
      if (q.row(i).segment(a, 4).dot(q.row(i - 1).segment(a, 4)) < 0) q.row(i).segment(a, 4) *= -1;
    for (Eigen::Index i = 0; i < q.rows(); ++i) q.row(i).segment(a, 4).normalize();
  }
  return q;
}

}  // namespace

HardwareTrajectory resample_for_hardware(const mjModel* m, const retarget::TrajectoryFile& t, double rate_hz) {
  const auto& src = t.trajectory;
  if (src.frames < 2) throw tga::InputError(t.robot_path, 0, "the trajectory has fewer than 2 frames");
  const int nq = m->nq, nu = m->nu;
  std::vector<double> knots(static_cast<size_t>(src.frames));
  Eigen::MatrixXd q(src.frames, nq);
  for (int f = 0; f < src.frames; ++f) {
    knots[static_cast<size_t>(f)] = f / src.rate_hz;
    for (int c = 0; c < nq; ++c) q(f, c) = src.qpos[static_cast<size_t>(f * nq + c)];
  }
  HardwareTrajectory h;
  h.rate_hz = rate_hz;
  h.nq = nq;
  const double duration = knots.back();
  h.frames = static_cast<int>(std::floor(duration * rate_hz + 1e-9)) + 1;
  for (int f = 0; f < h.frames; ++f) h.time.push_back(std::min(duration, f / rate_hz));
  const Eigen::MatrixXd s = resample_qpos(m, knots, std::move(q), h.time);
  retarget::JointTrajectory jt;
  jt.rate_hz = rate_hz;
  jt.frames = h.frames;
  jt.qpos.resize(static_cast<size_t>(h.frames * nq));
  for (int f = 0; f < h.frames; ++f)
    for (int c = 0; c < nq; ++c) jt.qpos[static_cast<size_t>(f * nq + c)] = s(f, c);
  retarget::fill_derivatives(m, jt);
  h.qpos = jt.qpos;
  Eigen::MatrixXd tau;
  if (static_cast<int>(src.tau_ff.size()) == src.frames * nu) {
    Eigen::MatrixXd tf(src.frames, nu);
    for (int f = 0; f < src.frames; ++f)
      for (int a = 0; a < nu; ++a) tf(f, a) = src.tau_ff[static_cast<size_t>(f * nu + a)];
    tau = spline_returns_knots(knots, h.time, tf) ? tf : tga::NaturalCubicSpline(knots, tf).sample(h.time);
  }
  for (int a = 0; a < nu; ++a) {
    const char* n = mj_id2name(m, mjOBJ_ACTUATOR, a);
    h.joint_names.push_back(n ? n : "actuator" + std::to_string(a));
  }
  for (int f = 0; f < h.frames; ++f)
    for (int a = 0; a < nu; ++a) {
      const int j = m->actuator_trnid[2 * a];
      h.joint_pos.push_back(jt.qpos[static_cast<size_t>(f * nq + m->jnt_qposadr[j])]);
      h.joint_vel.push_back(jt.qvel[static_cast<size_t>(f * m->nv + m->jnt_dofadr[j])]);
      h.joint_acc.push_back(jt.qacc[static_cast<size_t>(f * m->nv + m->jnt_dofadr[j])]);
      h.joint_tau.push_back(tau.size() ? tau(f, a) : 0.0);
    }
  return h;
}

namespace {

// One joint's first violation of each limit, and its RMS torque.
struct JointLimitScan {
  std::string joint;
  double lower = -INFINITY, upper = INFINITY;  // range minus the margin
  double vmax = 0, amax = 0, stall = INFINITY, gear = 1;
  bool pos = false, vel = false, acc = false, tq = false;
  double sq_torque = 0;
};

// A value over what is allowed, as its share ("100.2 % of"): a value just
// over reads as over, not as equal at two decimals.
std::string share_of(double value, double allowed) {
  if (!(allowed > 0)) return "over";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %% of", retarget::share_rounded_up(value, allowed));
  return buf;
}

void scan_frame(JointLimitScan& s, const HardwareTrajectory& h, const retarget::HardwareLimits& lim, size_t i, double t,
                std::vector<std::string>& out) {
  char buf[256];
  const double q = h.joint_pos[i], v = h.joint_vel[i], acc = std::abs(h.joint_acc[i]), tau = s.gear * h.joint_tau[i];
  s.sq_torque += tau * tau;
  if (!s.pos && (q < s.lower || q > s.upper)) {
    std::snprintf(buf, sizeof buf,
                  "%s at %.3f rad (t %.3f s): outside [%.3f, %.3f], its range less the %.3f rad margin",
                  s.joint.c_str(), q, t, s.lower, s.upper, lim.position_margin_rad);
    out.emplace_back(buf), s.pos = true;
  }
  if (!s.vel && s.vmax > 0 && std::abs(v) > s.vmax) {
    std::snprintf(buf, sizeof buf, "%s at %.2f rad/s (t %.3f s): %s the %.2f rad/s allowed (%.0f %% of its limit)",
                  s.joint.c_str(), std::abs(v), t, share_of(std::abs(v), s.vmax).c_str(), s.vmax,
                  100 * lim.velocity_share);
    out.emplace_back(buf), s.vel = true;
  }
  if (!s.acc && s.amax > 0 && acc > s.amax) {
    std::snprintf(buf, sizeof buf, "%s at %.1f rad/s^2 (t %.3f s): over its %.1f rad/s^2 acceleration limit",
                  s.joint.c_str(), acc, t, s.amax);
    out.emplace_back(buf), s.acc = true;
  }
  const double allowed = lim.allowed_torque_nm(s.stall, tau, v);
  if (!s.tq && std::abs(tau) > allowed) {
    std::snprintf(buf, sizeof buf,
                  "%s feed-forward %.2f N m at %.2f rad/s (t %.3f s): %s the %.2f N m allowed (%.0f %% of what the "
                  "servo gives at that speed)",
                  s.joint.c_str(), std::abs(tau), v, t, share_of(std::abs(tau), allowed).c_str(), allowed,
                  100 * lim.torque_share);
    out.emplace_back(buf), s.tq = true;
  }
}

// The data itself: every number finite, the floating base continuous (no
// faster than a dancing robot's base moves) and near where it started.
void scan_data(const mjModel* m, const HardwareTrajectory& h, std::vector<std::string>& out) {
  char buf[200];
  for (size_t i = 0; i < h.qpos.size(); ++i)
    if (!std::isfinite(h.qpos[i])) {
      std::snprintf(buf, sizeof buf, "qpos[%zu] is not finite at t %.3f s", i % static_cast<size_t>(h.nq),
                    h.time[i / static_cast<size_t>(h.nq)]);
      out.emplace_back(buf);
      return;
    }
  const int fj = retarget::free_joint_of(m);
  if (fj < 0) return;
  const int a = m->jnt_qposadr[fj];
  constexpr double kMaxBaseSpeed = 3.0, kMaxTravel = 20.0;  // m/s, m
  const Eigen::Vector3d start(h.qpos[static_cast<size_t>(a)], h.qpos[static_cast<size_t>(a + 1)],
                              h.qpos[static_cast<size_t>(a + 2)]);
  Eigen::Vector3d last = start;
  for (int f = 1; f < h.frames; ++f) {
    const double* q = &h.qpos[static_cast<size_t>(f * h.nq + a)];
    const Eigen::Vector3d p(q[0], q[1], q[2]);
    const double speed = (p - last).norm() * h.rate_hz, travel = (p - start).norm();
    if (speed > kMaxBaseSpeed || travel > kMaxTravel) {
      std::snprintf(buf, sizeof buf,
                    "the floating base jumps at t %.3f s (%.3g m/s, %.3g m from its start): over %.0f m/s or %.0f m",
                    h.time[static_cast<size_t>(f)], speed, travel, kMaxBaseSpeed, kMaxTravel);
      out.emplace_back(buf);
      return;
    }
    last = p;
  }
}

}  // namespace

std::vector<std::string> verify_hardware_limits(const mjModel* m, const HardwareTrajectory& h,
                                                const retarget::HardwareLimits& lim) {
  std::vector<std::string> out;
  scan_data(m, h, out);
  const int nj = static_cast<int>(h.joint_names.size());
  for (int a = 0; a < nj; ++a) {
    const int j = m->actuator_trnid[2 * a];
    const char* jn = mj_id2name(m, mjOBJ_JOINT, j);
    JointLimitScan s;
    s.joint = jn ? jn : h.joint_names[static_cast<size_t>(a)];
    if (m->jnt_limited[j])
      s.lower = m->jnt_range[2 * j] + lim.position_margin_rad,
      s.upper = m->jnt_range[2 * j + 1] - lim.position_margin_rad;
    s.vmax = lim.velocity_share * lim.velocity_limit(s.joint);
    s.amax = lim.acceleration_limit_rad_s2;
    s.stall = retarget::joint_torque_limit_nm(m, a, lim.torque_limit_nm);
    s.gear = m->actuator_gear[6 * a];
    for (int f = 0; f < h.frames; ++f)
      scan_frame(s, h, lim, static_cast<size_t>(f * nj + a), h.time[static_cast<size_t>(f)], out);
    const double rms = h.frames ? std::sqrt(s.sq_torque / h.frames) : 0;
    if (lim.continuous_torque_nm > 0 && rms > lim.continuous_torque_nm) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s feed-forward RMS %.2f N m over the dance: over its %.2f N m continuous torque",
                    s.joint.c_str(), rms, lim.continuous_torque_nm);
      out.emplace_back(buf);
    }
  }
  return out;
}

namespace {

std::string num(double v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.9g", v);
  return std::string(buf, static_cast<size_t>(n));
}

// Shortest text that reads back to the same double (ginga's own CSV is exact).
std::string exact(double v) {
  char buf[32];
  for (int digits = 15; digits <= 17; ++digits) {
    const int n = std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v || digits == 17) return std::string(buf, static_cast<size_t>(n));
  }
  return buf;
}

// A .npy (format 1.0) of little-endian doubles with the given shape.
std::string npy(const std::vector<double>& data, const std::vector<size_t>& shape) {
  std::string dims;  // as numpy writes them: (), (n,), (a, b)
  for (size_t i = 0; i < shape.size(); ++i) dims += (i ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) dims += ",";
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" + dims + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01', out += '\x00';
  const uint16_t len = static_cast<uint16_t>(header.size());
  out += static_cast<char>(len & 0xff), out += static_cast<char>(len >> 8);
  out += header;
  out.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(double));
  return out;
}

// A zip (stored) of named members, in memory, with libzip.
std::string zip_of(const std::vector<std::pair<std::string, std::string>>& members) {
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* buffer = zip_source_buffer_create(nullptr, 0, 0, &error);
  zip_t* archive = buffer ? zip_open_from_source(buffer, ZIP_TRUNCATE, &error) : nullptr;
  if (!archive) throw std::runtime_error(std::string("libzip: ") + zip_error_strerror(&error));
  zip_source_keep(buffer);
  for (const auto& [name, bytes] : members) {
    zip_source_t* s = zip_source_buffer(archive, bytes.data(), bytes.size(), 0);
    if (!s || zip_file_add(archive, name.c_str(), s, ZIP_FL_OVERWRITE) < 0)
      throw std::runtime_error(std::string("libzip: ") + zip_strerror(archive));
  }
  if (zip_close(archive) < 0) throw std::runtime_error(std::string("libzip: ") + zip_strerror(archive));
  std::string out;
  if (zip_source_open(buffer) < 0) throw std::runtime_error("libzip: cannot read the archive back");
  zip_source_seek(buffer, 0, SEEK_END);
  out.resize(static_cast<size_t>(zip_source_tell(buffer)));
  zip_source_seek(buffer, 0, SEEK_SET);
  zip_source_read(buffer, out.data(), out.size());
  zip_source_close(buffer);
  zip_source_free(buffer);
  return out;
}

}  // namespace

std::string format_export(const mjModel* m, const HardwareTrajectory& h, ExportFormat format, ExportMetadata& meta,
                          bool vel, bool tau) {
  const int nj = static_cast<int>(h.joint_names.size()), nq = h.nq;
  const int fj = retarget::free_joint_of(m), root_q = fj >= 0 ? m->jnt_qposadr[fj] : -1;
  std::string out;
  switch (format) {
    case ExportFormat::ginga_csv: {
      out = "# ginga export (ginga-csv v1)" +
            std::string(meta.validated ? "" : " UNVALIDATED: " + meta.unvalidated_reason) + "\n";
      out += "# robot " + meta.robot_file + " sha256 " + meta.robot_sha256 + "; trajectory sha256 " +
             meta.trajectory_sha256 + "\n";
      out += "# " + num(h.rate_hz) +
             " Hz; radians, rad/s, N m; joints in actuator order; metadata in the .meta.json sidecar\n";
      out += "time";
      for (const auto& n : h.joint_names) out += "," + n;
      if (vel)
        for (const auto& n : h.joint_names) out += "," + n + "_vel";
      if (tau)
        for (const auto& n : h.joint_names) out += "," + n + "_tau_ff";
      out += "\n";
      for (int f = 0; f < h.frames; ++f) {
        out += exact(h.time[static_cast<size_t>(f)]);
        for (int a = 0; a < nj; ++a) out += "," + exact(h.joint_pos[static_cast<size_t>(f * nj + a)]);
        if (vel)
          for (int a = 0; a < nj; ++a) out += "," + exact(h.joint_vel[static_cast<size_t>(f * nj + a)]);
        if (tau)
          for (int a = 0; a < nj; ++a) out += "," + exact(h.joint_tau[static_cast<size_t>(f * nj + a)]);
        out += "\n";
      }
      break;
    }
    case ExportFormat::unitree_csv: {
      // No header (the sidecar holds the order): root x y z, root quaternion
      // x y z w (converted from MuJoCo's w x y z), joint angles.
      if (root_q < 0) throw tga::InputError(meta.robot_file, 0, "unitree-csv needs a floating base (free joint)");
      for (int f = 0; f < h.frames; ++f) {
        const double* q = &h.qpos[static_cast<size_t>(f * nq + root_q)];
        out += num(q[0]) + "," + num(q[1]) + "," + num(q[2]) + "," + num(q[4]) + "," + num(q[5]) + "," + num(q[6]) +
               "," + num(q[3]);
        for (int a = 0; a < nj; ++a) out += "," + num(h.joint_pos[static_cast<size_t>(f * nj + a)]);
        out += "\n";
      }
      break;
    }
    case ExportFormat::npz: {
      // BeyondMimic-style: bodies in model order (world excluded), world
      // frame, quaternions w x y z (MuJoCo's order).
      retarget::DataPtr d = retarget::make_data(m);
      const int nb = m->nbody - 1;
      meta.body_names.clear();
      for (int b = 1; b < m->nbody; ++b) meta.body_names.push_back(retarget::body_name(m, b));
      std::vector<double> pos, quat;
      for (int f = 0; f < h.frames; ++f) {
        mju_copy(d->qpos, &h.qpos[static_cast<size_t>(f * nq)], nq);
        mj_kinematics(m, d.get());
        for (int b = 1; b < m->nbody; ++b) {
          pos.insert(pos.end(), d->xpos + 3 * b, d->xpos + 3 * b + 3);
          quat.insert(quat.end(), d->xquat + 4 * b, d->xquat + 4 * b + 4);
        }
      }
      // Body velocities by central differences of the poses (world frame).
      std::vector<double> lin(pos.size(), 0.0), ang(pos.size(), 0.0);
      const double dt = 1 / h.rate_hz;
      for (int f = 0; f < h.frames; ++f) {
        const int a = std::max(0, f - 1), c = std::min(h.frames - 1, f + 1);
        if (c == a) continue;
        for (int b = 0; b < nb; ++b) {
          for (int k = 0; k < 3; ++k)
            lin[static_cast<size_t>((f * nb + b) * 3 + k)] =
                (pos[static_cast<size_t>((c * nb + b) * 3 + k)] - pos[static_cast<size_t>((a * nb + b) * 3 + k)]) /
                ((c - a) * dt);
          double w_local[3], w_world[3], mat[9];
          mju_subQuat(w_local, &quat[static_cast<size_t>((c * nb + b) * 4)],
                      &quat[static_cast<size_t>((a * nb + b) * 4)]);
          mju_quat2Mat(mat, &quat[static_cast<size_t>((a * nb + b) * 4)]);
          mju_mulMatVec(w_world, mat, w_local, 3, 3);
          for (int k = 0; k < 3; ++k) ang[static_cast<size_t>((f * nb + b) * 3 + k)] = w_world[k] / ((c - a) * dt);
        }
      }
      const size_t T = static_cast<size_t>(h.frames), J = static_cast<size_t>(nj), B = static_cast<size_t>(nb);
      out = zip_of({{"fps.npy", npy({h.rate_hz}, {})},
                    {"joint_pos.npy", npy(h.joint_pos, {T, J})},
                    {"joint_vel.npy", npy(h.joint_vel, {T, J})},
                    {"body_pos_w.npy", npy(pos, {T, B, 3})},
                    {"body_quat_w.npy", npy(quat, {T, B, 4})},
                    {"body_lin_vel_w.npy", npy(lin, {T, B, 3})},
                    {"body_ang_vel_w.npy", npy(ang, {T, B, 3})}});
      break;
    }
    case ExportFormat::ros_yaml:
    case ExportFormat::ros_json: {
      // trajectory_msgs/JointTrajectory: joint_names and points.
      nlohmann::json j;
      j["header"] = {
          {"frame_id", ""},
          {"comment", meta.validated ? "ginga export" : "ginga export UNVALIDATED: " + meta.unvalidated_reason}};
      j["joint_names"] = h.joint_names;
      j["points"] = nlohmann::json::array();
      for (int f = 0; f < h.frames; ++f) {
        const auto row = [&](const std::vector<double>& v) {
          return std::vector<double>(v.begin() + f * nj, v.begin() + (f + 1) * nj);
        };
        const double t = h.time[static_cast<size_t>(f)];
        const int64_t ns = static_cast<int64_t>(std::llround(t * 1e9));
        j["points"].push_back({{"positions", row(h.joint_pos)},
                               {"velocities", row(h.joint_vel)},
                               {"accelerations", row(h.joint_acc)},
                               {"effort", row(h.joint_tau)},
                               {"time_from_start", {{"sec", ns / 1000000000}, {"nanosec", ns % 1000000000}}}});
      }
      if (format == ExportFormat::ros_json) {
        out = j.dump() + "\n";
      } else {
        // Flow-style YAML (JSON is YAML 1.2) with a comment header.
        out = "# trajectory_msgs/JointTrajectory from ginga" + std::string(meta.validated ? "" : " (UNVALIDATED)") +
              "\n" + j.dump(1) + "\n";
      }
      break;
    }
  }
  return out;
}

std::string format_export_metadata(const ExportMetadata& meta, const HardwareTrajectory& h, ExportFormat format,
                                   const std::string& data_sha256) {
  static const char* names[] = {"ginga-csv", "unitree-csv", "npz", "ros-yaml", "ros-json"};
  nlohmann::json j;
  j["format"] = "ginga-export-metadata";
  j["version"] = 1;
  j["data_format"] = names[static_cast<int>(format)];
  j["validated"] = meta.validated;
  if (!meta.validated) j["unvalidated_reason"] = meta.unvalidated_reason;
  j["ginga_version"] = meta.ginga_version;
  j["robot"] = {{"file", meta.robot_file}, {"sha256", meta.robot_sha256}};
  j["trajectory_sha256"] = meta.trajectory_sha256;
  j["check_report"] = {{"file", meta.report_path}, {"failed_checks", meta.failed_checks}};
  j["data_sha256"] = data_sha256;
  j["rate_hz"] = h.rate_hz;
  j["frames"] = h.frames;
  j["joint_names"] = h.joint_names;
  j["joint_order"] = "actuator order of the robot's MJCF";
  j["quaternion_order"] = format == ExportFormat::unitree_csv ? "xyzw (root quaternion columns 4-7)" : "wxyz (MuJoCo)";
  if (format == ExportFormat::unitree_csv)
    j["columns"] = "root x y z, root qx qy qz qw, joint angles in joint_names order; no header";
  if (!meta.body_names.empty()) j["body_names"] = meta.body_names;
  j["units"] = "m, rad, s, N m";
  j["seed"] = meta.seed;
  j["tempo_bpm"] = meta.tempo_bpm;
  j["beat_times"] = meta.beat_times;
  j["limits"] = {{"file", meta.limits.path},
                 {"velocity_limit_rad_s", meta.limits.velocity_limit_rad_s},
                 {"joint_velocity_rad_s", meta.limits.joint_velocity_rad_s},
                 {"torque_limit_nm", meta.limits.torque_limit_nm},
                 {"margins",
                  {{"position_rad", meta.limits.position_margin_rad},
                   {"velocity_share", meta.limits.velocity_share},
                   {"torque_share", meta.limits.torque_share}}}};
  j["control_rate_hz"] = meta.limits.control_rate_hz;
  j["certified_controller"] = {{"rate_hz", meta.controller.rate_hz},
                               {"latency_periods", meta.controller.latency_periods},
                               {"feedforward", meta.controller.feedforward},
                               {"command", meta.controller.command}};
  for (const auto& g : meta.gains) j["pd_gains"].push_back({{"actuator", g.name}, {"kp", g.kp}, {"kd", g.kd}});
  return j.dump(2) + "\n";
}

HardwareTrajectory read_ginga_csv(const std::string& path) {
  const std::string text = tga::read_file(path);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  HardwareTrajectory h;
  std::vector<std::string> columns;
  std::vector<std::vector<double>*> target;  // per column after time
  auto ends_with = [](const std::string& s, const std::string& end) {
    return s.size() > end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (columns.empty()) {
      if (cells.empty() || cells[0] != "time")
        throw tga::InputError(path, line_no, "expected the header 'time,<joints>...'");
      columns = cells;
      for (size_t i = 1; i < cells.size(); ++i) {
        if (ends_with(cells[i], "_vel"))
          target.push_back(&h.joint_vel);
        else if (ends_with(cells[i], "_tau_ff"))
          target.push_back(&h.joint_tau);
        else
          target.push_back(&h.joint_pos), h.joint_names.push_back(cells[i]);
      }
      continue;
    }
    if (cells.size() != columns.size())
      throw tga::InputError(path, line_no, "expected " + std::to_string(columns.size()) + " values");
    for (size_t i = 0; i < cells.size(); ++i) {
      char* end = nullptr;
      const double v = std::strtod(cells[i].c_str(), &end);
      if (end == cells[i].c_str() || *end != '\0' || !std::isfinite(v))
        throw tga::InputError(path, line_no, "column '" + columns[i] + "': not a number");
      (i == 0 ? h.time : *target[i - 1]).push_back(v);
    }
    ++h.frames;
  }
  if (h.frames < 1) throw tga::InputError(path, 0, "no data rows");
  h.rate_hz = h.frames > 1 ? (h.frames - 1) / (h.time.back() - h.time.front()) : 0;
  return h;
}

}  // namespace sim
