// The robust certificate: one nominal rollout proves little, so the check
// is a set of seeded, perturbed rollouts (sim-to-sim practice before
// hardware): friction, link masses and centres of mass, actuator strength,
// gains, latency, sensor noise and a push at a beat. All must pass; the
// report gives each check's worst value over the rollouts and the
// perturbation that produced it. One model copy per rollout, run in
// parallel.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "sim/sim.h"

namespace sim {

struct RobustnessOptions {
  int rollouts = 16;  // the first is the nominal run
  uint64_t seed = 1;
  int threads = 0;                                // 0: all cores
  double friction_min = 0.5, friction_max = 1.5;  // x the scene's
  double mass_spread = 0.10;                      // each body's mass x (1 +- this)
  double com_offset_share = 0.005;  // each body's centre of mass moved up to this share of the robot's height, per axis
  double strength_min = 0.85;       // actuator strength x [this, 1]
  double gain_spread = 0.20;        // kp, kd x (1 +- this)
  int max_extra_latency_periods = 2;
  double position_noise_rad = 0.001, velocity_noise_rad_s = 0.02;
  double push_delta_v_m_s = 0.1;  // a 0.1 s push changing the base's speed by this much
};

// One rollout's perturbation, drawn from the options' seed and its index.
struct Perturbation {
  int index = 0;
  double friction = 1, strength = 1;
  uint64_t body_seed = 0;  // masses and COM offsets, drawn per body
  Disturbance disturbance;
  std::string describe() const;  // "friction x0.73, strength x0.91, kp x1.12, ..."
};
std::vector<Perturbation> draw_perturbations(const RobustnessOptions& options,
                                             const retarget::TrajectoryFile& trajectory, const mjModel* scene);

// A copy of the scene with the perturbation's physics (friction, masses,
// COM offsets, actuator strength, servo gains).
retarget::ModelPtr perturbed_model(const mjModel* scene, const Perturbation& p, const RobustnessOptions& options);

struct RobustReport {
  CheckReport worst;  // per check its worst value over the rollouts (detail: which rollout)
  std::vector<Perturbation> perturbations;
  std::vector<CheckReport> rollouts;
};

// progress(done, total) is called (serialised) as each rollout ends.
// nominal: rollout 0 when already run (track_and_check of this trajectory
// on this scene with these options, e.g. a pre-check), taken as it is
// instead of being run again.
RobustReport robust_check(const mjModel* scene, const retarget::TrajectoryFile& trajectory, const SimOptions& options,
                          const RobustnessOptions& robustness, const std::function<void(int, int)>& progress = {},
                          const CheckReport* nominal = nullptr);

}  // namespace sim
