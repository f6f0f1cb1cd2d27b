#include "retarget/configuration.h"

namespace retarget {

Configuration::Configuration(const RobotModel& robot) : robot_(robot), d_(make_data(robot.m)) {
  update(robot.morphology.stand_qpos);
}

void Configuration::update(const double* qpos) {
  mju_copy(d_->qpos, qpos, robot_.m->nq);
  mj_kinematics(robot_.m, d_.get());
}

Vec3 Configuration::landmark(int j) const { return landmark_position(robot_.m, d_.get(), robot_.landmark(j)); }

}  // namespace retarget
