#include "sim/sim.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "retarget/actuator.h"
#include "retarget/balance.h"
#include "retarget/model_files.h"
#include "sim/export.h"
#include "sim/foot_slip.h"
#include "sim/json_file.h"
#include "sim/lowest_point.h"
#include "sim/tracker.h"
#include "tga/error.h"

namespace sim {

void Check::observe(double v, double t, const std::string& why) {
  const bool worse = bound == Bound::at_most ? v > value : v < value;
  if (!worse) return;
  value = v;
  if (!within(v) && first_failure_s < 0) first_failure_s = t, detail = why;
}

namespace {

using retarget::body_name;
using retarget::DataPtr;
using retarget::ModelPtr;

// A duration something lasts without a break.
struct Spell {
  double current = 0, longest = 0, total = 0;
  void add(bool on, double dt) {
    current = on ? current + dt : 0;
    longest = std::max(longest, current);
    total += on ? dt : 0;
  }
};

std::string mm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", 1000 * m);
  return buf;
}

void check_self(const mjModel* m, const std::vector<SelfCollision::Contact>& contacts, double t, Check& self) {
  for (const auto& c : contacts)
    self.observe(c.depth_m, t, [&] {
      return body_name(m, c.body1) + " and " + body_name(m, c.body2) + " collide, penetration " + mm(c.depth_m);
    });
}

// Per joint, the hardware's velocity limit (0: none).
std::vector<double> velocity_limits_of(const mjModel* m, const SimOptions& opt) {
  std::vector<double> out(static_cast<size_t>(m->njnt), 0.0);
  for (int j = 0; j < m->njnt && opt.hardware; ++j) {
    const char* jn = mj_id2name(m, mjOBJ_JOINT, j);
    out[static_cast<size_t>(j)] = opt.hardware->velocity_limit(jn ? jn : "joint " + std::to_string(j));
  }
  return out;
}

// Range excess and velocity share of every limited joint in the state d.
void check_limits(const mjModel* m, const mjData* d, double t, const std::vector<double>& velocity_limits, Check& range,
                  Check& velocity) {
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) continue;
    auto name = [&] {
      const char* jn = mj_id2name(m, mjOBJ_JOINT, j);
      return jn ? std::string(jn) : "joint " + std::to_string(j);
    };
    if (m->jnt_limited[j]) {
      const double q = d->qpos[m->jnt_qposadr[j]];
      range.observe(std::max(m->jnt_range[2 * j] - q, q - m->jnt_range[2 * j + 1]), t,
                    [&] { return name() + " beyond its range"; });
    }
    const double limit = velocity_limits[static_cast<size_t>(j)];
    if (limit > 0) {
      const double v = std::abs(d->qvel[m->jnt_dofadr[j]]);
      velocity.observe(v / limit, t, [&] {
        char buf[96];
        std::snprintf(buf, sizeof buf, " at %.2f rad/s against its %.2f rad/s limit", v, limit);
        return name() + buf;
      });
    }
  }
}

// The time shift (s) that best aligns the tracked joints with the
// reference: the cross-correlation peak within +-max_lag (positive: the
// robot is late).
double best_lag(const std::vector<std::vector<double>>& ref, const std::vector<std::vector<double>>& got, double dt,
                double max_lag) {
  const int n = ref.empty() ? 0 : static_cast<int>(ref[0].size()), k_max = static_cast<int>(max_lag / dt);
  // Centred once: the score is then a plain dot product per lag.
  std::vector<std::vector<double>> r = ref, g = got;
  for (auto* set : {&r, &g})
    for (auto& v : *set) {
      double mean = 0;
      for (double x : v) mean += x / n;
      for (double& x : v) x -= mean;
    }
  // Each lag's score summed in the same order as one lag at a time (joint
  // by joint, t rising), eight consecutive lags per sweep: their sums are
  // independent, so they overlap in the CPU (two to a vector register)
  // instead of waiting on one another. The same scores, bit for bit.
  constexpr int kBlock = 8;
  const int lags = 2 * k_max + 1;
  std::vector<double> by_lag(static_cast<size_t>(lags), 0.0);  // index: lag + k_max
  for (int k0 = -k_max; k0 <= k_max; k0 += kBlock) {
    const int count = std::min(kBlock, k_max - k0 + 1);
    // [lo, hi): where every lag of the block has both samples.
    const int lo = std::max(0, -k0), hi = std::max(lo, std::min(n, n - (k0 + count - 1)));
    double s[kBlock] = {};
    for (size_t j = 0; j < r.size(); ++j) {
      const double* rj = r[j].data();
      const double* gj = g[j].data();
      for (int c = 0; c < count; ++c)
        for (int t = std::max(0, -(k0 + c)); t < std::min({lo, n, n - (k0 + c)}); ++t) s[c] += rj[t] * gj[t + k0 + c];
      if (count == kBlock) {
        double a[kBlock];  // in registers, not the array the edge loops index
        std::copy(s, s + kBlock, a);
        for (int t = lo; t < hi; ++t) {
          const double x = rj[t], *y = gj + t + k0;
          for (int c = 0; c < kBlock; ++c) a[c] += x * y[c];
        }
        std::copy(a, a + kBlock, s);
      } else
        for (int c = 0; c < count; ++c)
          for (int t = lo; t < hi; ++t) s[c] += rj[t] * gj[t + k0 + c];
      for (int c = 0; c < count; ++c)
        for (int t = std::max(hi, -(k0 + c)); t < std::min(n, n - (k0 + c)); ++t) s[c] += rj[t] * gj[t + k0 + c];
    }
    for (int c = 0; c < count; ++c) by_lag[static_cast<size_t>(k0 + c + k_max)] = s[c];
  }
  double best = -INFINITY;
  int best_k = 0;
  // k = 0 first, then 1, -1, 2, -2...: a reference that does not move has no lag.
  for (int i = 0; i < lags; ++i) {
    const int k = (i + 1) / 2 * (i % 2 ? 1 : -1);
    if (by_lag[static_cast<size_t>(k + k_max)] > best) best = by_lag[static_cast<size_t>(k + k_max)], best_k = k;
  }
  return best_k * dt;
}

}  // namespace

double apparent_inertia(const mjModel* m, mjData* d, int dof) {
  // 1 / (M^-1)_ii: column i of M^-1 from the factorised mass matrix (mj_factorM done).
  std::vector<double> e(static_cast<size_t>(m->nv), 0.0), x(static_cast<size_t>(m->nv), 0.0);
  e[static_cast<size_t>(dof)] = 1;
  mj_solveM(m, d, x.data(), e.data(), 1);
  return 1 / x[static_cast<size_t>(dof)];
}

double max_stable_damping(int latency_periods) {
  // The damping loop I dv = -kd T v[k - L] per period: z^(L+1) - z^L + a = 0,
  // a = kd T / I, is stable while a < 2 sin(pi / (2 (2L + 1))) (2 without
  // latency, 1 with one period, 0.618 with two; docs/method.md s.9).
  return 2 * std::sin(M_PI / (2 * (2 * latency_periods + 1)));
}

std::vector<PdGain> pd_gains(const mjModel* m, mjData* d, const std::vector<char>& standing, double control_dt,
                             const SimOptions& opt) {
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_crb(m, d);
  mj_factorM(m, d);  // for the apparent inertias
  // A joint is in stance when a geom the robot stands on is below it: it
  // then carries the rest of the robot, shared between the legs on the floor.
  auto below = [&](int body, int top) {
    for (int b = body; b > 0; b = m->body_parentid[b])
      if (b == top) return true;
    return false;
  };
  std::set<int> legs;  // the root's children that hold a standing geom
  for (int g = 0; g < m->ngeom; ++g) {
    if (!standing[static_cast<size_t>(g)]) continue;
    int b = m->geom_bodyid[g];
    while (m->body_parentid[b] > 0 && m->body_parentid[m->body_parentid[b]] > 0) b = m->body_parentid[b];
    legs.insert(b);
  }
  const double w = 2 * M_PI * opt.natural_frequency_hz, g0 = -m->opt.gravity[2];
  std::vector<PdGain> out(static_cast<size_t>(m->nu));
  for (int a = 0; a < m->nu; ++a) {
    PdGain& pd = out[static_cast<size_t>(a)];
    const char* name = mj_id2name(m, mjOBJ_ACTUATOR, a);
    pd.name = name ? name : "actuator " + std::to_string(a);
    const int j = m->actuator_trnid[2 * a], dof = m->jnt_dofadr[j], body = m->jnt_bodyid[j];
    const double inertia = apparent_inertia(m, d, dof);
    pd.kp = inertia * w * w;
    pd.kd = 2 * opt.damping_ratio * inertia * w;
    bool stance = false;
    for (int g = 0; g < m->ngeom && !stance; ++g)
      stance = standing[static_cast<size_t>(g)] && below(m->geom_bodyid[g], body);
    if (stance && !legs.empty() && (m->jnt_type[j] == mjJNT_HINGE)) {
      // Gravity's toppling stiffness about the axis, k = sum m g (r_z - a_z (a . r))
      // over the bodies it carries.
      const Vec3 p(d->xanchor[3 * j], d->xanchor[3 * j + 1], d->xanchor[3 * j + 2]);
      const Vec3 ax(d->xaxis[3 * j], d->xaxis[3 * j + 1], d->xaxis[3 * j + 2]);
      double k_gravity = 0;
      for (int b = 1; b < m->nbody; ++b) {
        if (below(b, body)) continue;
        const Vec3 r = Vec3(d->xipos[3 * b], d->xipos[3 * b + 1], d->xipos[3 * b + 2]) - p;
        const double mass = m->body_mass[b];
        k_gravity += mass * g0 * (r.z() - ax.z() * ax.dot(r));
      }
      const double n = static_cast<double>(legs.size());
      pd.stance = true;
      pd.kp = std::max(pd.kp, opt.stance_stiffness_factor * k_gravity / n);
      pd.kd = std::max(pd.kd, 2 * opt.damping_ratio * std::sqrt(pd.kp * inertia));
    }
    pd.kd = std::min(pd.kd, max_stable_damping(opt.design_latency_periods) / 2 * inertia / control_dt);
    for (const auto& [joint_or_actuator, given] : opt.gains) {
      const char* jn = mj_id2name(m, mjOBJ_JOINT, j);
      if (joint_or_actuator == pd.name || (jn && joint_or_actuator == jn))
        pd.kp = given.kp, pd.kd = given.kd, pd.from_job = true;
    }
  }
  return out;
}

namespace {

// Rows of `width` numbers, one per frame, appended to `out`.
void read_rows(const JsonObject& j, const std::string& key, int frames, int width, std::vector<double>& out) {
  const nlohmann::json& rows = j.array(key);
  if (static_cast<long long>(rows.size()) != frames)
    j.fail(key, "must hold " + std::to_string(frames) + " rows (frames), not " + std::to_string(rows.size()));
  out.reserve(out.size() + rows.size() * static_cast<size_t>(width));
  for (size_t f = 0; f < rows.size(); ++f) {
    const std::string row = key + "[" + std::to_string(f) + "]";
    if (!rows[f].is_array() || static_cast<int>(rows[f].size()) != width)
      j.fail(row, "must be an array of " + std::to_string(width) + " numbers");
    for (const auto& v : rows[f]) {
      if (!v.is_number()) j.fail(row, "must hold numbers only");
      out.push_back(v.get<double>());
    }
  }
}

}  // namespace

retarget::TrajectoryFile read_trajectory_json(const std::string& path) {
  const nlohmann::json doc =
      read_versioned_json(path, "ginga-trajectory", retarget::TrajectoryFile::kSchemaVersion, "ginga trajectory");
  const JsonObject j(doc, path);
  constexpr long long kMaxInt = std::numeric_limits<int>::max();
  retarget::TrajectoryFile t;
  const JsonObject robot = j.object("robot"), source = j.object("source");
  t.robot_path = robot.string("file");
  t.robot_sha256 = robot.string("sha256");
  t.robot_name = robot.string("name");
  t.nq = static_cast<int>(robot.integer("nq", 1, kMaxInt));
  t.nv = static_cast<int>(robot.integer("nv", 0, kMaxInt));
  t.qpos_names = robot.strings("qpos_names");
  t.mode = source.string("mode");
  t.seed = source.unsigned_integer("seed");
  t.amplitude_asked = source.number_or("amplitude", 1.0);
  t.map_path = source.string_or("map", "");
  if (j.has("report") && j.object("report").has("zmp")) {
    const JsonObject z = j.object("report").object("zmp");
    t.zmp.amplitude = z.number_or("amplitude", 1.0), t.zmp.reached = z.boolean_or("reached", true);
    t.zmp.mean_amplitude = z.number_or("amplitude_mean", t.zmp.amplitude);
  }
  // A trajectory written before report.amplitude_kept: not known (its
  // torque limit's gain was not recorded), NaN (null in the check report).
  t.amplitude_kept = NAN, t.amplitude_kept_mean = NAN;
  if (j.has("report") && j.object("report").has("amplitude_kept")) {
    const JsonObject kept = j.object("report").object("amplitude_kept");
    t.amplitude_kept = kept.number("least"), t.amplitude_kept_mean = kept.number("mean");
  }
  t.trajectory.rate_hz = j.number("rate_hz");
  t.trajectory.start_s = j.number("start_s");
  t.trajectory.frames = static_cast<int>(j.integer("frames", 1, kMaxInt));
  t.beat_times = j.numbers("beat_times");
  t.beats_per_bar = j.has("beats_per_bar") ? static_cast<int>(j.integer("beats_per_bar", 0, kMaxInt)) : 0;
  t.key_times = j.numbers("key_pose_times");
  // Bounded before the rows are read: the work the header implies.
  retarget::validate_trajectory_file(t, path);
  read_rows(j, "qpos", t.trajectory.frames, t.nq, t.trajectory.qpos);
  read_rows(j, "qvel", t.trajectory.frames, t.nv, t.trajectory.qvel);
  read_rows(j, "qacc", t.trajectory.frames, t.nv, t.trajectory.qacc);
  if (j.has("tau_ff")) {
    t.actuator_names = j.strings("actuator_names");
    read_rows(j, "tau_ff", t.trajectory.frames, static_cast<int>(t.actuator_names.size()), t.trajectory.tau_ff);
  }
  retarget::validate_trajectory_file(t, path);
  return t;
}

namespace {

// The reference itself must be physically consistent: on the floor (its
// lowest floor-colliding point within the tolerance of the floor, but for
// brief flights), the base upright and at a standing height.
std::vector<Check> reference_checks(const mjModel* m_in, const retarget::TrajectoryFile& tf,
                                    const CheckThresholds& th) {
  const int fj = retarget::free_joint_of(m_in);
  if (fj < 0) return {};
  const int rq = m_in->jnt_qposadr[fj];
  const auto& tr = tf.trajectory;
  // The lowest point needs the bodies and geoms only: mj_kinematics on a
  // copy without sites (on the humanoids as many as geoms) places the same
  // geoms, bit for bit; the site arrays stay unused in the copy's buffer.
  const ModelPtr no_sites(mj_copyModel(nullptr, m_in));
  no_sites->nsite = 0;
  const mjModel* m = no_sites.get();
  DataPtr d = retarget::make_data(m);
  const int stand = mj_name2id(m, mjOBJ_KEY, "stand");
  retarget::put_on_floor(m, d.get(), stand >= 0 ? m->key_qpos + stand * m->nq : m->qpos0);
  const double stand_height = d->qpos[rq + 2];
  const double lift = retarget::put_on_floor(m, d.get(), tr.qpos.data());
  Check airborne("reference on the floor", Bound::at_most, th.max_reference_airborne_s, "s");
  Check tilt("reference tilt", Bound::at_most, th.max_torso_tilt_rad, "rad");
  Check height("reference root height", Bound::at_least, th.min_root_height_share, "share");
  Spell off;
  const double dt = 1 / tr.rate_hz;
  // The same minimum as lowest_geom_z, every frame, placing only the bodies
  // that can hold it (the feet's chains first: those it stands on in the
  // first frame).
  const std::vector<char> standing = standing_geoms(m, d.get());
  std::vector<int> feet;
  for (int g = 0; g < m->ngeom; ++g)
    if (standing[static_cast<size_t>(g)]) feet.push_back(m->geom_bodyid[g]);
  LowestPoint lowest_point(m, feet);
  for (int f = 0; f < tr.frames; ++f) {
    const double t = f * dt, *q = &tr.qpos[static_cast<size_t>(f * m->nq)];
    const double lowest = lowest_point(q) + lift;
    off.add(std::abs(lowest) > th.reference_floor_tolerance_m, dt);
    airborne.observe(off.current, t, [&] { return "its lowest point " + mm(lowest) + " from the floor"; });
    const double w = q[rq + 3], x = q[rq + 4], y = q[rq + 5], z = q[rq + 6], n2 = w * w + x * x + y * y + z * z;
    tilt.observe(std::acos(std::clamp(1 - 2 * (x * x + y * y) / n2, -1.0, 1.0)), t, "the base tilted from upright");
    height.observe((q[rq + 2] + lift) / stand_height, t, "the base below the robot's standing height");
  }
  return {airborne, tilt, height};
}

// The reference on the controller's time grid against hardware.yaml, by
// the function export applies: a pass here is a pass there at that rate.
Check hardware_check(const mjModel* m, const retarget::TrajectoryFile& tf, const SimOptions& opt) {
  Check c("hardware limits", Bound::at_most, 0, "count");
  if (!opt.hardware) {
    c.detail = "no hardware.yaml beside the robot: only the MJCF's limits checked";
    return c;
  }
  const HardwareTrajectory h = resample_for_hardware(m, tf, opt.hardware->control_rate_hz);
  const std::vector<std::string> violations = verify_hardware_limits(m, h, *opt.hardware);
  c.value = static_cast<double>(violations.size());
  for (const auto& v : violations) c.detail += (c.detail.empty() ? "" : "; ") + v;
  // No first time: each violation carries its own in the detail.
  return c;
}

// The dynamic checks, folded over the tracker's control periods.
struct DynamicChecks {
  explicit DynamicChecks(const mjModel* m, const SimOptions& o)
      : m(m),
        opt(o),
        th(o.thresholds),
        slip(o.thresholds.max_tipping_s),
        velocity_limits(velocity_limits_of(m, o)),
        saturated(static_cast<size_t>(m->nu)),
        beyond_envelope(static_cast<size_t>(m->nu)) {}
  const mjModel* m;
  const SimOptions& opt;
  const CheckThresholds& th;
  Check root_height{"root height", Bound::at_least, th.min_root_height_share, "share"};
  Check tilt{"torso tilt", Bound::at_most, th.max_torso_tilt_rad, "rad"};
  Check floor{"floor contact", Bound::at_most, 0, "s"};
  Check foot_slip{"foot slip", Bound::at_most, th.max_foot_slip_m, "m"};
  Check penetration{"penetration", Bound::at_most, th.max_penetration_m, "m"};
  Check cop_edge{"CoP on the edge", Bound::at_most, th.max_tipping_s, "s"};
  Check com_outside{"COM outside", Bound::at_most, th.max_outside_s, "s"};
  Check flight{"no foot on the floor", Bound::at_most, th.max_tipping_s, "s"};
  Check base_position{"base position", Bound::at_most, th.max_base_position_error_m, "m"};
  Check base_orientation{"base orientation", Bound::at_most, th.max_base_orientation_error_rad, "rad"};
  Check self{"self-collision", Bound::at_most, 0, "m"};
  Check range{"joint range", Bound::at_most, th.max_joint_excess_rad, "rad"};
  Check velocity{"joint velocity", Bound::at_most, 1, "share"};
  Check torque{"torque saturation", Bound::at_most, th.max_saturation_s, "s"};
  Check envelope{"torque-speed envelope", Bound::at_most, th.max_saturation_s, "s"};
  Check health{"numerical health", Bound::at_most, 0, "count"};
  FootSlip slip;
  std::vector<double> velocity_limits;
  Spell floor_spell, cop_spell, com_spell, flight_spell;
  std::vector<Spell> saturated, beyond_envelope;
  double min_cop = INFINITY, min_com = INFINITY, max_penetration = 0, peak_share = 0;

  void observe(const Tracker& tracker, const ControlStep& s, double dt) {
    const double t = s.t;
    if (!s.healthy)
      return health.observe(1, t, "non-finite state or MuJoCo warning (bad qpos/qvel/qacc/ctrl): the run stops here");
    if (tracker.root_body() >= 0) observe_base(s);
    floor_spell.add(!s.floor_bodies.empty(), dt);
    for (int body : s.floor_bodies)
      floor.observe(floor_spell.total, t, [&] { return "'" + body_name(m, body) + "' touched the floor"; });
    observe_feet(tracker, s, dt);
    if (tracker.root_body() >= 0 && s.dancing) observe_balance(s, dt);
    check_self(m, s.self_contacts, t, self);
    check_limits(m, tracker.data(), t, velocity_limits, range, velocity);
    if (s.dancing) observe_torque(tracker, s, dt);
  }
  void observe_base(const ControlStep& s) {
    root_height.observe(s.root_height_share, s.t, [&] {
      return "the pelvis dropped to " + std::to_string(s.root_height_share) + " of its height";
    });
    tilt.observe(s.torso_tilt_rad, s.t,
                 [&] { return "the pelvis tilted " + std::to_string(s.torso_tilt_rad) + " rad"; });
    base_position.observe(s.base_position_error_m, s.t,
                          [&] { return "the base " + mm(s.base_position_error_m) + " from the reference's"; });
    base_orientation.observe(s.base_orientation_error_rad, s.t, [&] {
      return "the base turned " + std::to_string(s.base_orientation_error_rad) + " rad from the reference's";
    });
  }
  void observe_feet(const Tracker& tracker, const ControlStep& s, double dt) {
    max_penetration = std::max(max_penetration, s.max_penetration_m);
    penetration.observe(s.max_penetration_m, s.t,
                        [&] { return "a foot sank " + mm(s.max_penetration_m) + " into the floor"; });
    slip.lifted_all_but(s.foot_contacts, dt);
    for (const auto& [foot, n] : s.foot_contacts) {
      const int body = foot;  // a lambda captures a variable, not a structured binding
      const double total = slip.observe(body, tracker.sole_point(body), n >= 3, s.dancing, dt);
      foot_slip.observe(total, s.t, [&] { return "'" + body_name(m, body) + "' slipped " + mm(total) + " in all"; });
    }
  }
  void observe_balance(const ControlStep& s, double dt) {
    min_com = std::min(min_com, s.com_margin_m);
    com_spell.add(s.com_margin_m < th.min_com_margin_m, dt);
    com_outside.observe(com_spell.current, s.t, "the COM projection stayed outside the feet's support polygon");
    flight_spell.add(s.normal_force <= 0, dt);
    flight.observe(flight_spell.current, s.t, "no foot on the floor");
    if (s.normal_force <= 0) return;
    min_cop = std::min(min_cop, s.cop_margin_m);
    cop_spell.add(s.cop_margin_m < th.min_cop_margin_m, dt);
    cop_edge.observe(cop_spell.current, s.t,
                     "the centre of pressure stayed on the edge of the support polygon: a foot tips");
  }
  void observe_torque(const Tracker& tracker, const ControlStep& s, double dt) {
    for (int a = 0; a < m->nu; ++a) {
      const size_t i = static_cast<size_t>(a);
      peak_share = std::max(peak_share, s.torque_share[i]);
      saturated[i].add(s.torque_share[i] > 0.995, dt);
      torque.observe(saturated[i].current, s.t,
                     [&] { return retarget::actuator_name(m, a) + " held at its torque limit"; });
      if (!opt.hardware) continue;
      const double allowed =
          opt.hardware->envelope_torque_nm(tracker.torque_limits_nm()[i], s.joint_torque_nm[i], s.joint_speed[i]);
      beyond_envelope[i].add(std::abs(s.joint_torque_nm[i]) > allowed * 1.005, dt);
      envelope.observe(beyond_envelope[i].current, s.t, [&] {
        return retarget::actuator_name(m, a) + " asked more torque than its servo gives at that speed";
      });
    }
  }
  std::vector<Check> checks() const {
    return {root_height,      tilt, floor, foot_slip, penetration, cop_edge, com_outside, flight, base_position,
            base_orientation, self, range, velocity,  torque,      envelope, health};
  }
};

// Per-joint tracking (RMS and worst error) and the beat-sync lag.
struct TrackingChecks {
  explicit TrackingChecks(int nu, const CheckThresholds& th)
      : sq_err(static_cast<size_t>(nu), 0.0),
        max_err(static_cast<size_t>(nu), 0.0),
        ref_q(static_cast<size_t>(nu)),
        got_q(static_cast<size_t>(nu)),
        tracking("tracking", Bound::at_most, th.max_tracking_rms_rad, "rad"),
        sync("beat sync", Bound::at_most, th.max_beat_lag_s, "s") {}
  std::vector<double> sq_err, max_err;
  std::vector<std::vector<double>> ref_q, got_q;
  int samples = 0;
  Check tracking, sync;

  void observe(const ControlStep& s) {
    if (!s.dancing) return;
    ++samples;
    for (size_t i = 0; i < sq_err.size(); ++i) {
      const double e = std::abs(s.q_ref[i] - s.q[i]);
      sq_err[i] += e * e;
      max_err[i] = std::max(max_err[i], e);
      ref_q[i].push_back(s.q_ref[i]);
      got_q[i].push_back(s.q[i]);
    }
  }
  std::vector<JointTracking> finish(const mjModel* m, double dt, double total, const CheckThresholds& th) {
    std::vector<JointTracking> joints;
    for (int a = 0; a < m->nu; ++a) {
      JointTracking jt;
      jt.actuator = retarget::actuator_name(m, a);
      jt.rms_rad = samples ? std::sqrt(sq_err[static_cast<size_t>(a)] / samples) : 0;
      jt.max_rad = max_err[static_cast<size_t>(a)];
      tracking.observe(jt.rms_rad, total, "worst joint: " + jt.actuator);
      joints.push_back(jt);
    }
    // Beat sync: how late the robot's key-pose instants come against the
    // reference's, which sit on the beat grid.
    const double lag = best_lag(ref_q, got_q, dt, 2 * th.max_beat_lag_s);
    sync.observe(
        std::abs(lag), total,
        "the robot's key-poses come " + std::to_string(static_cast<int>(std::lround(1000 * lag))) + " ms off the beat");
    return joints;
  }
};

CheckReport report_of(std::vector<Check> checks, const CheckThresholds& th, CheckKind kind) {
  CheckReport rep;
  rep.kind = kind;
  rep.thresholds = th;
  rep.checks = std::move(checks);
  for (auto& c : rep.checks) c.finish(), rep.pass = rep.pass && c.pass;
  return rep;
}

std::vector<Check> joined(std::vector<Check> a, const std::vector<Check>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

void apply_controller(const retarget::HardwareLimits& hardware, SimOptions& o) {
  o.latency_periods = hardware.latency_periods;
  o.design_latency_periods = hardware.latency_periods + 2;
  o.feedforward = o.feedforward && hardware.feedforward;
  o.command = hardware.command;
}

namespace {
// The hardware.yaml the options came from, hashed as it was read.
void record_hardware(const SimOptions& opt, CheckReport& rep) {
  if (!opt.hardware || opt.hardware->path.empty()) return;
  rep.hardware_file = opt.hardware->path;
  rep.hardware_sha256 = opt.hardware->sha256;
}
}  // namespace

SimOptions options_for_robot(const std::string& robot_path, const std::string& map_path) {
  SimOptions o;
  o.hardware = retarget::hardware_limits_beside(robot_path, map_path);
  if (o.hardware) apply_controller(*o.hardware, o);
  return o;
}

ReferenceChecks check_reference(const mjModel* m, const retarget::TrajectoryFile& tf, const SimOptions& opt) {
  return {reference_checks(m, tf, opt.thresholds), hardware_check(m, tf, opt)};
}

CheckReport track_and_check(const mjModel* m, const retarget::TrajectoryFile& tf, const SimOptions& opt) {
  return track_and_check(m, tf, opt, check_reference(m, tf, opt));
}

CheckReport track_and_check(const mjModel* m, const retarget::TrajectoryFile& tf, const SimOptions& opt,
                            const ReferenceChecks& ref) {
  Tracker tracker(m, tf, opt);
  const double dt = tracker.control_dt();
  DynamicChecks dyn(m, opt);
  TrackingChecks trk(m->nu, opt.thresholds);
  while (!tracker.finished()) {
    const ControlStep& s = tracker.step();
    trk.observe(s);
    dyn.observe(tracker, s, dt);
    if (!s.healthy) break;
  }
  std::vector<JointTracking> joints = trk.finish(m, dt, tracker.total_s(), opt.thresholds);
  std::vector<Check> checks = joined(ref.reference, dyn.checks());
  checks = joined(std::move(checks), {ref.hardware, trk.tracking, trk.sync});
  if (tracker.root_body() < 0) {
    Check base("floating base", Bound::at_least, 1, "count");
    base.value = 0, base.detail = "a fixed-base robot: the simulation proves no balance";
    checks.push_back(base);
  }
  CheckReport rep = report_of(std::move(checks), opt.thresholds, CheckKind::dynamic);
  rep.feedforward = tracker.feedforward();
  rep.control_rate_hz = 1 / dt;
  rep.latency_periods = opt.latency_periods;
  rep.command = opt.command;
  record_hardware(opt, rep);
  rep.gains = tracker.gains();
  rep.self_collision_detection_copy = tracker.self_collision().uses_detection_copy();
  rep.designed_overlaps = tracker.self_collision().designed_list();
  rep.joints = std::move(joints);
  rep.min_cop_margin_m = std::isfinite(dyn.min_cop) ? dyn.min_cop : NAN;
  rep.min_com_margin_m = std::isfinite(dyn.min_com) ? dyn.min_com : NAN;
  rep.com_outside_s = dyn.com_spell.total;
  rep.tipping_s = dyn.cop_spell.total;
  rep.max_penetration_m = dyn.max_penetration;
  rep.peak_torque_share = dyn.peak_share;
  for (const auto& sp : dyn.saturated) rep.time_at_torque_limit_s = std::max(rep.time_at_torque_limit_s, sp.total);
  rep.simulated_s = tracker.data()->time;
  return rep;
}

CheckReport kinematic_check(const mjModel* m, const retarget::TrajectoryFile& tf, const SimOptions& opt) {
  const auto& tr = tf.trajectory;
  if (tf.nq != m->nq)
    throw tga::InputError(
        tf.robot_path, 0,
        "the scene's robot has nq " + std::to_string(m->nq) + ", the trajectory " + std::to_string(tf.nq));
  DataPtr dp = retarget::make_data(m);
  mjData* d = dp.get();
  const int fj = retarget::free_joint_of(m), root_q = fj >= 0 ? m->jnt_qposadr[fj] : -1;
  const double lift = retarget::put_on_floor(m, d, tr.qpos.data());
  const std::vector<char> foot = standing_geoms(m, d);
  SelfCollision self_collision(m);
  std::vector<SelfCollision::Contact> self_contacts;
  const CheckThresholds& th = opt.thresholds;
  Check floor("floor contact", Bound::at_most, 0, "s"), self("self-collision", Bound::at_most, 0, "m");
  Check range("joint range", Bound::at_most, th.max_joint_excess_rad, "rad"),
      velocity("joint velocity", Bound::at_most, 1, "share");
  Check health("numerical health", Bound::at_most, 0, "count");
  Spell touching;
  const std::vector<double> velocity_limits = velocity_limits_of(m, opt);
  for (int f = 0; f < tr.frames; ++f) {
    const double t = f / tr.rate_hz;
    mju_copy(d->qpos, &tr.qpos[static_cast<size_t>(f * m->nq)], m->nq);
    mju_copy(d->qvel, &tr.qvel[static_cast<size_t>(f * m->nv)], m->nv);
    if (!finite_state(m, d)) {
      health.observe(1, t, "non-finite qpos or qvel in the trajectory");
      break;
    }
    if (root_q >= 0) d->qpos[root_q + 2] += lift;
    mj_fwdPosition(m, d);
    bool touches = false;
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      const int g = m->geom_bodyid[con.geom1] == 0 ? con.geom2 : con.geom1;
      if (m->geom_bodyid[con.geom1] != 0 && m->geom_bodyid[con.geom2] != 0) continue;
      if (foot[static_cast<size_t>(g)]) continue;
      touches = true;
      floor.observe(touching.total + 1 / tr.rate_hz, t, "'" + body_name(m, m->geom_bodyid[g]) + "' touches the floor");
    }
    touching.add(touches, 1 / tr.rate_hz);
    self_collision.contacts(d, self_contacts);
    check_self(m, self_contacts, t, self);
    check_limits(m, d, t, velocity_limits, range, velocity);
  }
  const ReferenceChecks ref = check_reference(m, tf, opt);
  std::vector<Check> checks = joined(ref.reference, {floor, self, range, velocity, ref.hardware, health});
  CheckReport rep = report_of(std::move(checks), th, CheckKind::kinematic);
  record_hardware(opt, rep);
  rep.self_collision_detection_copy = self_collision.uses_detection_copy();
  rep.designed_overlaps = self_collision.designed_list();
  return rep;
}

namespace {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json thresholds_json(const CheckThresholds& t) {
  return {{"min_root_height_share", t.min_root_height_share},
          {"max_torso_tilt_rad", t.max_torso_tilt_rad},
          {"max_foot_slip_m", t.max_foot_slip_m},
          {"max_penetration_m", t.max_penetration_m},
          {"min_cop_margin_m", t.min_cop_margin_m},
          {"max_tipping_s", t.max_tipping_s},
          {"min_com_margin_m", t.min_com_margin_m},
          {"max_outside_s", t.max_outside_s},
          {"max_base_position_error_m", t.max_base_position_error_m},
          {"max_base_orientation_error_rad", t.max_base_orientation_error_rad},
          {"max_reference_airborne_s", t.max_reference_airborne_s},
          {"reference_floor_tolerance_m", t.reference_floor_tolerance_m},
          {"max_joint_excess_rad", t.max_joint_excess_rad},
          {"max_saturation_s", t.max_saturation_s},
          {"max_tracking_rms_rad", t.max_tracking_rms_rad},
          {"max_beat_lag_s", t.max_beat_lag_s}};
}

}  // namespace

const char* check_kind_name(CheckKind k) {
  return k == CheckKind::robust ? "robust" : k == CheckKind::dynamic ? "dynamic" : "kinematic";
}

const char* bound_name(Bound b) { return b == Bound::at_most ? "at most" : "at least"; }

std::string report_digest(const nlohmann::json& report) {
  nlohmann::json copy = report;
  copy.erase("digest");
  return retarget::sha256_hex(copy.dump());
}

std::string format_report_json(const CheckReport& r, const retarget::TrajectoryFile& t, const std::string& scene) {
  nlohmann::json j;
  j["format"] = "ginga-check-report";
  j["version"] = CheckReport::kSchemaVersion;
  j["kind"] = check_kind_name(r.kind);
  j["pass"] = r.pass;
  j["scene"] = {{"file", scene}, {"sha256", r.scene_sha256}};
  j["job"] = r.job;
  j["thresholds"] = thresholds_json(r.thresholds);
  for (const auto& g : r.gains)
    j["gains"].push_back(
        {{"actuator", g.name}, {"kp", g.kp}, {"kd", g.kd}, {"stance", g.stance}, {"from_job", g.from_job}});
  j["robot"] = {{"file", t.robot_path}, {"sha256", t.robot_sha256}};
  j["hardware"] = {{"file", r.hardware_file}, {"sha256", r.hardware_sha256}};
  j["trajectory"] = {
      {"sha256", retarget::trajectory_digest(t)}, {"frames", t.trajectory.frames}, {"rate_hz", t.trajectory.rate_hz}};
  j["seed"] = t.seed;
  j["amplitude"] = {{"asked", t.amplitude_asked}, {"kept", t.amplitude_kept}, {"kept_mean", t.amplitude_kept_mean}};
  j["simulated_s"] = r.simulated_s;
  j["feedforward"] = r.feedforward;
  j["controller"] = {{"rate_hz", r.control_rate_hz},
                     {"latency_periods", r.latency_periods},
                     {"feedforward", r.feedforward},
                     {"command", retarget::command_kind_name(r.command)}};
  j["self_collision"] = {{"detection_copy", r.self_collision_detection_copy},
                         {"designed_overlaps", r.designed_overlaps}};
  j["balance"] = {{"min_cop_margin_m", number_or_null(r.min_cop_margin_m)},
                  {"min_com_margin_m", number_or_null(r.min_com_margin_m)},
                  {"com_outside_s", r.com_outside_s},
                  {"cop_on_edge_s", r.tipping_s},
                  {"max_penetration_m", r.max_penetration_m}};
  j["torque"] = {{"peak_share", r.peak_torque_share}, {"time_at_limit_s", r.time_at_torque_limit_s}};
  for (const auto& jt : r.joints)
    j["tracking"].push_back({{"actuator", jt.actuator}, {"rms_rad", jt.rms_rad}, {"max_rad", jt.max_rad}});
  for (const auto& c : r.checks)
    j["checks"].push_back({{"name", c.name},
                           {"pass", c.pass},
                           {"bound", bound_name(c.bound)},
                           {"value", number_or_null(c.value)},
                           {"threshold", c.threshold},
                           {"unit", c.unit},
                           {"first_failure_s", c.first_failure_s},
                           {"detail", c.detail}});
  if (r.kind == CheckKind::robust) {
    j["robustness"] = {{"seed", r.robustness_seed}, {"rollouts", nlohmann::json::array()}};
    for (const auto& ro : r.rollouts)
      j["robustness"]["rollouts"].push_back(
          {{"index", ro.index}, {"perturbation", ro.perturbation}, {"pass", ro.pass}, {"failed", ro.failed}});
  }
  j["digest"] = report_digest(j);
  return j.dump(2) + "\n";
}

}  // namespace sim
