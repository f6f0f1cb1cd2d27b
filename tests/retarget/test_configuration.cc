// One robot in one state (retarget/configuration.h): the stand pose at
// first, and landmarks that follow update(qpos).
#include <catch2/catch.hpp>

#include "retarget/configuration.h"

using namespace retarget;

TEST_CASE("A configuration starts in the stand pose and follows update(qpos)", "[configuration]") {
  const std::string path = std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/ginga_mini.xml";
  const ModelPtr m = load_model(path);
  const LandmarkMap map = load_landmark_map(std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/tga_map.yaml", m.get());
  const Morphology robot = describe_robot(m.get(), map, path);
  Configuration c({m.get(), robot, map});
  for (int j = 0; j < tga::kTga20JointCount; ++j)
    CHECK((c.landmark(j) - robot.stand_landmarks[static_cast<size_t>(j)]).norm() < 1e-12);
  // The floating base moved 0.1 m forward and 0.05 m up: every landmark with it.
  std::vector<double> q = robot.stand_qpos;
  const int base = m->jnt_qposadr[robot.free_joint];
  q[static_cast<size_t>(base)] += 0.1, q[static_cast<size_t>(base) + 2] += 0.05;
  c.update(q);
  for (int j = 0; j < tga::kTga20JointCount; ++j)
    CHECK((c.landmark(j) - robot.stand_landmarks[static_cast<size_t>(j)] - Vec3(0.1, 0, 0.05)).norm() < 1e-12);
  // The left knee bent: the left ankle moves, the right one stays.
  for (const auto& joint : robot.joints)
    if (joint.name == "l_knee") q[static_cast<size_t>(joint.qpos)] = 1.0;
  c.update(q);
  CHECK((c.landmark(tga::kLeftAnkle) - robot.stand_landmarks[tga::kLeftAnkle] - Vec3(0.1, 0, 0.05)).norm() > 0.05);
  CHECK((c.landmark(tga::kRightAnkle) - robot.stand_landmarks[tga::kRightAnkle] - Vec3(0.1, 0, 0.05)).norm() < 1e-12);
}
