// One robot in one state, as mink's Configuration: the model, its own
// mjData, the morphology and the landmark map; update(qpos) sets the
// joints and runs the kinematics, then landmarks and bodies are read off.
// Replaces the hand-written qpos copy followed by mj_kinematics (started in
// dance_fidelity; the IK, planting and balance still pass m, Morphology
// and LandmarkMap side by side).
#pragma once
#include <mujoco/mujoco.h>

#include <vector>

#include "retarget/robot.h"

namespace retarget {

class Configuration {
 public:
  // The robot in its stand pose; m, robot and map outlive it.
  Configuration(const mjModel* m, const Morphology& robot, const LandmarkMap& map);

  // The joints set to qpos (m->nq values) and the kinematics run.
  void update(const double* qpos);
  void update(const std::vector<double>& qpos) { update(qpos.data()); }

  // World position of TGA-20 landmark j in the current state.
  Vec3 landmark(int j) const;

  const mjModel* model() const { return m_; }
  const mjData* data() const { return d_.get(); }
  const Morphology& robot() const { return robot_; }
  const LandmarkMap& map() const { return map_; }

 private:
  const mjModel* m_;
  const Morphology& robot_;
  const LandmarkMap& map_;
  DataPtr d_;
};

}  // namespace retarget
