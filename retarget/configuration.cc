#include "retarget/configuration.h"

namespace retarget {

Configuration::Configuration(const mjModel* m, const Morphology& robot, const LandmarkMap& map)
    : m_(m), robot_(robot), map_(map), d_(make_data(m)) {
  update(robot.stand_qpos);
}

void Configuration::update(const double* qpos) {
  mju_copy(d_->qpos, qpos, m_->nq);
  mj_kinematics(m_, d_.get());
}

Vec3 Configuration::landmark(int j) const {
  return landmark_position(m_, d_.get(), map_.landmarks[static_cast<size_t>(j)]);
}

}  // namespace retarget
