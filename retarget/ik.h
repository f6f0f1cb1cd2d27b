// Inverse kinematics for key-poses: weighted landmark position targets,
// posture regularisation, hard joint limits; damped least squares on
// MuJoCo's Jacobians (no general-purpose solver).
#pragma once
#include <array>
#include <vector>

#include "retarget/configuration.h"

namespace retarget {

// A point fixed in a body's frame (e.g. the side of a foot, to hold it flat).
struct PointTarget {
  int body = -1;
  Vec3 offset = Vec3::Zero();
  Vec3 position = Vec3::Zero();  // world frame
  double weight = 1;
};

struct IkTargets {
  std::array<Vec3, tga::kTga20JointCount> position;    // world frame
  std::array<double, tga::kTga20JointCount> weight{};  // 0: not a target
  std::vector<PointTarget> points;
};

struct IkOptions {
  int max_iterations = 200;
  double damping = 1e-4;         // Levenberg-Marquardt lambda (m^2)
  double posture_weight = 1e-4;  // pull towards the posture qpos (per rad^2)
  double tolerance = 1e-7;       // stop when the step is this small (rad)
  // ... or when a step lowers the cost by less than this share of it: with
  // targets the robot cannot all reach, the last steps only creep along a
  // valley (C_2 onto ginga_h: 200 iterations for sub-millimetre changes).
  double cost_tolerance = 0;
  bool move_root = false;  // solve the floating base too (else it stays where q_init has it)
  // Local minima (an arm folded the other way, a joint parked at its
  // limit): if a landmark stays further than this from its target, restart
  // from jittered copies of q_init (a fixed seed: results are repeatable).
  double restart_above_m = 1e-4;
  int restarts = 8;
  // Only these joints move (indices into Morphology::joints); empty: all.
  std::vector<int> only_joints;
};

struct IkResult {
  std::vector<double> qpos;
  std::array<double, tga::kTga20JointCount> residual_m{};  // distance to each target (0 if unweighted)
  int iterations = 0;                                      // in the attempt kept
  int attempts = 0;
};

// Starts from q_init (nq values); posture: the qpos the regulariser pulls
// towards. Limited joints are projected into their range after every step,
// so the result never leaves it, whatever the targets. `config` is the
// solve's scratch state; it is left at the result.
IkResult solve_ik(Configuration& config, const IkTargets& targets, const std::vector<double>& q_init,
                  const std::vector<double>& posture, const IkOptions& options = {});

}  // namespace retarget
