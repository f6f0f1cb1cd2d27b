// ginga_mini loaded for a test: model, map and morphology.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "retarget/robot.h"

namespace test_util {

struct MiniRobot {
  std::string path = std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/ginga_mini.xml";
  retarget::ModelPtr m = retarget::load_model(path);
  retarget::LandmarkMap map =
      retarget::load_landmark_map(std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/tga_map.yaml", m.get());
  retarget::Morphology mo = retarget::describe_robot(m.get(), map, path);
  retarget::RobotModel model() const { return {m.get(), mo, map}; }
  // The stand pose with the pelvis 20 mm low and the legs bent (hips and
  // ankles -0.4 rad, knees 0.8): the stand's straight knees are the legs'
  // solve's singular start, where lowering the pelvis has no gradient
  // (docs/method.md s.8.4).
  std::vector<double> bent_stand() const {
    std::vector<double> q = mo.stand_qpos;
    q[static_cast<size_t>(m->jnt_qposadr[mo.free_joint] + 2)] -= 0.02;
    for (const std::string side : {"l_", "r_"})
      for (const auto& [joint, rad] :
           {std::pair{"hip_pitch", -0.4}, std::pair{"knee", 0.8}, std::pair{"ankle_pitch", -0.4}})
        q[static_cast<size_t>(m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, (side + joint).c_str())])] = rad;
    return q;
  }
};

}  // namespace test_util
