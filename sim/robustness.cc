#include "sim/robustness.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <random>
#include <thread>

#include "retarget/actuator.h"
#include "retarget/robot_inspect.h"

namespace sim {

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// A push at a random beat of the dance (not in its last 0.2 s), in a random
// horizontal direction, giving the whole robot delta_v in push_duration_s.
void draw_push(std::mt19937_64& rng, const retarget::TrajectoryFile& t, const mjModel* m, double delta_v,
               Disturbance& d) {
  const double duration = (t.trajectory.frames - 1) / t.trajectory.rate_hz;
  std::vector<double> beats;
  for (double b : t.beat_times)
    if (b - t.trajectory.start_s > 0 && b - t.trajectory.start_s < duration - 0.2)
      beats.push_back(b - t.trajectory.start_s);
  if (beats.empty()) beats.push_back(duration / 2);
  d.push_at_s = beats[std::uniform_int_distribution<size_t>(0, beats.size() - 1)(rng)];
  double mass = 0;
  for (int b = 1; b < m->nbody; ++b) mass += m->body_mass[b];
  const double angle = uniform(rng, 0, 2 * M_PI), force = mass * delta_v / d.push_duration_s;
  d.push_force_n[0] = force * std::cos(angle), d.push_force_n[1] = force * std::sin(angle), d.push_force_n[2] = 0;
}

// The robot's height in its rest pose (qpos0): its scale, for
// perturbations that should scale with it.
double rest_height(const mjModel* m) {
  retarget::DataPtr d = retarget::make_data(m);
  mj_kinematics(m, d.get());
  return retarget::standing_height(m, d.get(), retarget::find_collision_feet(m, d.get()));
}

std::string fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// Per check, the rollout with the worst value.
CheckReport worst_of(const std::vector<CheckReport>& runs, const std::vector<Perturbation>& perturbations) {
  CheckReport w = runs.front();
  w.kind = CheckKind::robust;
  for (size_t r = 1; r < runs.size(); ++r) {
    const CheckReport& run = runs[r];
    for (size_t c = 0; c < w.checks.size() && c < run.checks.size(); ++c) {
      Check& worst = w.checks[c];
      const Check& got = run.checks[c];
      const bool worse =
          std::isnan(got.value) || (worst.bound == Bound::at_most ? got.value > worst.value : got.value < worst.value);
      if (worse && !std::isnan(worst.value)) {
        worst = got;
        worst.detail = "rollout " + std::to_string(r) + " (" + perturbations[r].describe() + ")" +
                       (got.detail.empty() ? "" : ": " + got.detail);
      }
    }
    w.min_cop_margin_m = std::fmin(w.min_cop_margin_m, run.min_cop_margin_m);
    w.min_com_margin_m = std::fmin(w.min_com_margin_m, run.min_com_margin_m);
    w.peak_torque_share = std::max(w.peak_torque_share, run.peak_torque_share);
    w.time_at_torque_limit_s = std::max(w.time_at_torque_limit_s, run.time_at_torque_limit_s);
    w.max_penetration_m = std::max(w.max_penetration_m, run.max_penetration_m);
  }
  w.pass = true;
  for (auto& c : w.checks) c.finish(), w.pass = w.pass && c.pass;
  for (size_t r = 0; r < runs.size(); ++r) {
    RolloutSummary s{static_cast<int>(r), perturbations[r].describe(), runs[r].pass, ""};
    for (const auto& c : runs[r].checks)
      if (!c.pass) s.failed += (s.failed.empty() ? "" : ", ") + c.name;
    w.rollouts.push_back(s);
  }
  return w;
}

}  // namespace

std::string Perturbation::describe() const {
  if (index == 0) return "nominal";
  const Disturbance& d = disturbance;
  return "friction x" + fixed(friction, 2) + ", strength x" + fixed(strength, 2) + ", kp x" + fixed(d.kp_scale, 2) +
         ", kd x" + fixed(d.kd_scale, 2) + ", latency +" + std::to_string(d.extra_latency_periods) +
         ", masses and COMs seed " + std::to_string(body_seed) + ", push " +
         fixed(std::hypot(d.push_force_n[0], d.push_force_n[1]), 1) + " N at " + fixed(d.push_at_s, 2) + " s";
}

std::vector<Perturbation> draw_perturbations(const RobustnessOptions& o, const retarget::TrajectoryFile& t,
                                             const mjModel* m) {
  std::vector<Perturbation> out(static_cast<size_t>(std::max(1, o.rollouts)));
  for (size_t i = 1; i < out.size(); ++i) {
    Perturbation& p = out[i];
    std::mt19937_64 rng(o.seed * 1000003u + i);
    p.index = static_cast<int>(i);
    p.friction = uniform(rng, o.friction_min, o.friction_max);
    p.strength = uniform(rng, o.strength_min, 1);
    p.body_seed = rng();
    Disturbance& d = p.disturbance;
    d.kp_scale = uniform(rng, 1 - o.gain_spread, 1 + o.gain_spread);
    d.kd_scale = uniform(rng, 1 - o.gain_spread, 1 + o.gain_spread);
    d.extra_latency_periods = std::uniform_int_distribution<int>(0, o.max_extra_latency_periods)(rng);
    d.position_noise_rad = o.position_noise_rad, d.velocity_noise_rad_s = o.velocity_noise_rad_s;
    d.noise_seed = rng();
    draw_push(rng, t, m, o.push_delta_v_m_s, d);
  }
  return out;
}

retarget::ModelPtr perturbed_model(const mjModel* scene, const Perturbation& p, const RobustnessOptions& o) {
  retarget::ModelPtr m(mj_copyModel(nullptr, scene));
  if (p.index == 0) return m;
  for (int g = 0; g < m->ngeom; ++g) m->geom_friction[3 * g] *= p.friction;
  std::mt19937_64 rng(p.body_seed);
  const double com_offset_m = o.com_offset_share * rest_height(scene);
  for (int b = 1; b < m->nbody; ++b) {
    const double s = uniform(rng, 1 - o.mass_spread, 1 + o.mass_spread);
    m->body_mass[b] *= s;
    for (int i = 0; i < 3; ++i)
      m->body_inertia[3 * b + i] *= s, m->body_ipos[3 * b + i] += uniform(rng, -com_offset_m, com_offset_m);
  }
  for (int a = 0; a < m->nu; ++a) {
    m->actuator_forcerange[2 * a] *= p.strength, m->actuator_forcerange[2 * a + 1] *= p.strength;
    const retarget::ActuatorKind kind = retarget::actuator_model(scene, a).kind;
    double* gain = m->actuator_gainprm + mjNGAIN * a;
    double* bias = m->actuator_biasprm + mjNBIAS * a;
    if (kind == retarget::ActuatorKind::motor) gain[0] *= p.strength;
    if (kind == retarget::ActuatorKind::position_servo)
      gain[0] *= p.disturbance.kp_scale, bias[1] *= p.disturbance.kp_scale, bias[2] *= p.disturbance.kd_scale;
  }
  // The compiler's shortcuts tie geoms and sites to the inertial frame
  // (sameframe 2) and the inertial frame to the body's (body_sameframe):
  // with the centres of mass moved, every frame is placed by its own pose.
  for (int b = 0; b < m->nbody; ++b) m->body_sameframe[b] = 0;
  for (int g = 0; g < m->ngeom; ++g) m->geom_sameframe[g] = 0;
  for (int i = 0; i < m->nsite; ++i) m->site_sameframe[i] = 0;
  retarget::DataPtr d = retarget::make_data(m.get());
  mj_setConst(m.get(), d.get());  // subtree masses and the like, from the new masses
  return m;
}

RobustReport robust_check(const mjModel* scene, const retarget::TrajectoryFile& t, const SimOptions& opt,
                          const RobustnessOptions& o, const std::function<void(int, int)>& progress,
                          const CheckReport* nominal) {
  RobustReport out;
  out.perturbations = draw_perturbations(o, t, scene);
  const int n = static_cast<int>(out.perturbations.size());
  out.rollouts.resize(static_cast<size_t>(n));
  if (nominal) out.rollouts[0] = *nominal;
  // The reference is the same for every rollout: checked once, against the
  // nominal robot's limits.
  const ReferenceChecks reference = check_reference(scene, t, opt);
  std::atomic<int> next{nominal ? 1 : 0};
  int done = nominal ? 1 : 0;
  std::mutex lock;
  std::exception_ptr error;
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) {
      try {
        const Perturbation& p = out.perturbations[static_cast<size_t>(i)];
        const retarget::ModelPtr m = perturbed_model(scene, p, o);
        SimOptions ro = opt;
        ro.disturbance = p.disturbance;
        out.rollouts[static_cast<size_t>(i)] = track_and_check(m.get(), t, ro, reference);
      } catch (...) {
        const std::lock_guard<std::mutex> g(lock);
        if (!error) error = std::current_exception();
      }
      const std::lock_guard<std::mutex> g(lock);
      if (progress) progress(++done, n);
    }
  };
  const int threads =
      std::clamp(o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency()), 1, n);
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  out.worst = worst_of(out.rollouts, out.perturbations);
  out.worst.robustness_seed = o.seed;
  return out;
}

}  // namespace sim
