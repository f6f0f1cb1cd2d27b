// One state of a robot (RobotModel, robot.h), as mink's Configuration
// holds model and data: its own mjData; update(qpos) sets the joints and
// runs the kinematics, then landmarks and bodies are read off. Replaces
// the hand-written qpos copy followed by mj_kinematics.
#pragma once
#include <mujoco/mujoco.h>

#include <vector>

#include "retarget/robot.h"

namespace retarget {

class Configuration {
 public:
  // The robot in its stand pose; the model outlives the configuration.
  explicit Configuration(const RobotModel& robot);

  // The joints set to qpos (m->nq values) and the kinematics run.
  void update(const double* qpos);
  void update(const std::vector<double>& qpos) { update(qpos.data()); }

  // World position of TGA-20 landmark j in the current state.
  Vec3 landmark(int j) const;

  const RobotModel& robot() const { return robot_; }
  const mjModel* model() const { return robot_.m; }
  // The state, for MuJoCo's functions beyond the kinematics (Jacobians,
  // collisions, COM): they read what update() computed.
  mjData* data() { return d_.get(); }
  const mjData* data() const { return d_.get(); }

 private:
  RobotModel robot_;
  DataPtr d_;
};

}  // namespace retarget
