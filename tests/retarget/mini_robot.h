// ginga_mini loaded for a test: model, map and morphology.
#pragma once
#include <string>

#include "retarget/robot.h"

namespace test_util {

struct MiniRobot {
  std::string path = std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/ginga_mini.xml";
  retarget::ModelPtr m = retarget::load_model(path);
  retarget::LandmarkMap map =
      retarget::load_landmark_map(std::string(GINGA_SOURCE_DIR) + "/models/ginga_mini/tga_map.yaml", m.get());
  retarget::Morphology mo = retarget::describe_robot(m.get(), map, path);
  retarget::RobotModel model() const { return {m.get(), mo, map}; }
};

}  // namespace test_util
