// Which robot a user means (ginga dance --robot, and the viewer's list):
// a built-in name, a folder with a landmark map, or an MJCF file; with the
// scene it is checked on (a floor under it) and its TGA-20 landmark map.
#pragma once
#include <string>
#include <vector>

namespace ginga_app {

struct RobotChoice {
  std::string name;   // the folder's or the file's name
  std::string robot;  // MJCF retargeted onto
  std::string scene;  // MJCF simulated by the check: the robot on a floor
  std::string map;    // TGA-20 landmark map; empty: none found (propose one)
};

// NAME (models/NAME/), FOLDER (its NAME.xml, or the MJCF its robot.yaml
// names, and its tga_map.yaml) or FILE.xml (a map beside it or in a models/
// folder whose robot.yaml names it). The scene: scenes/NAME_floor.xml, a
// robot.yaml's scene, a scene.xml beside the MJCF that includes it, or the
// MJCF itself when it holds a floor plane. InputError naming what is
// missing.
RobotChoice resolve_robot(const std::string& name_or_path, const std::string& models_dir,
                          const std::string& scenes_dir);

// The robots of models/ that resolve, sorted by name.
std::vector<RobotChoice> available_robots(const std::string& models_dir, const std::string& scenes_dir);

}  // namespace ginga_app
