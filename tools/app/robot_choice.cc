#include "tools/app/robot_choice.h"

#include <algorithm>
#include <filesystem>

#include "retarget/model_files.h"
#include "retarget/robot.h"
#include "tga/error.h"
#include "tga/yaml_util.h"

namespace ginga_app {

namespace fs = std::filesystem;

namespace {

struct RobotFile {  // a folder's robot.yaml: where its MJCF lives (e.g. a shared folder)
  std::string robot, scene;
};

RobotFile read_robot_yaml(const fs::path& folder) {
  const fs::path file = folder / "robot.yaml";
  if (!fs::exists(file)) return {};
  const YAML::Node root = tga::load_yaml(tga::read_file(file.string()), file.string());
  if (!root.IsMap() || !root["robot"])
    throw tga::InputError(file.string(), 0, "expected a map with 'robot' (its MJCF) and 'scene'");
  tga::require_known_keys(root, {"robot", "scene"}, file.string());
  auto path_of = [&](const char* key) {
    if (!root[key]) return std::string();
    const fs::path given = root[key].as<std::string>();
    const std::string p = (given.is_absolute() ? given : (folder / given).lexically_normal()).string();
    if (!fs::exists(p))
      throw tga::InputError(file.string(), tga::yaml_line(root[key]), std::string("field '") + key + "': no file " + p);
    return p;
  };
  return {path_of("robot"), path_of("scene")};
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  return !a.empty() && !b.empty() && fs::equivalent(a, b, ec);
}

// A models/ folder whose robot.yaml names this MJCF (its map lives there).
std::string folder_naming(const std::string& mjcf, const std::string& models_dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(models_dir, ec))
    if (e.is_directory() && fs::exists(e.path() / "robot.yaml") && same_file(read_robot_yaml(e.path()).robot, mjcf))
      return e.path().string();
  return "";
}

// A plane geom on the world body of the compiled model.
bool holds_floor(const std::string& mjcf) {
  const retarget::ModelPtr m = retarget::load_model(mjcf);
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_bodyid[g] == 0 && m->geom_type[g] == mjGEOM_PLANE) return true;
  return false;
}

// The scene includes the robot's MJCF (MJCF includes, parsed).
bool includes(const std::string& scene, const std::string& robot) {
  const std::vector<std::string> files = retarget::model_files(scene);
  return std::any_of(files.begin() + 1, files.end(), [&](const std::string& f) { return same_file(f, robot); });
}

std::string scene_for(const RobotChoice& c, const RobotFile& file, const std::string& scenes_dir) {
  if (!file.scene.empty()) return file.scene;
  const fs::path builtin = fs::path(scenes_dir) / (c.name + "_floor.xml");
  if (fs::exists(builtin)) return builtin.string();
  const fs::path beside = fs::path(c.robot).parent_path() / "scene.xml";
  if (fs::exists(beside) && includes(beside.string(), c.robot)) return beside.string();
  if (holds_floor(c.robot)) return c.robot;
  throw tga::InputError(
      c.robot, 0,
      "no scene with a floor for this robot: put a scene.xml that includes it beside it, or add a floor plane");
}

RobotChoice of_folder(const fs::path& folder, const std::string& scenes_dir) {
  RobotChoice c;
  c.name = folder.filename().string();
  const RobotFile file = read_robot_yaml(folder);
  c.robot = !file.robot.empty() ? file.robot : (folder / (c.name + ".xml")).string();
  if (!fs::exists(c.robot))
    throw tga::InputError(folder.string(), 0, "no " + c.name + ".xml and no robot.yaml naming the robot's MJCF");
  if (fs::exists(folder / "tga_map.yaml")) c.map = (folder / "tga_map.yaml").string();
  c.scene = scene_for(c, file, scenes_dir);
  return c;
}

}  // namespace

RobotChoice resolve_robot(const std::string& spec, const std::string& models_dir, const std::string& scenes_dir) {
  if (fs::is_directory(spec)) return of_folder(fs::path(spec).lexically_normal(), scenes_dir);
  if (fs::is_regular_file(spec)) {
    if (const std::string folder = folder_naming(spec, models_dir); !folder.empty())
      return of_folder(folder, scenes_dir);
    RobotChoice c;
    c.name = fs::path(spec).stem().string(), c.robot = spec;
    c.map = retarget::map_beside(spec);
    c.scene = scene_for(c, {}, scenes_dir);
    return c;
  }
  const fs::path folder = fs::path(models_dir) / spec;
  if (spec.find('/') == std::string::npos && fs::is_directory(folder)) return of_folder(folder, scenes_dir);
  std::string names;
  for (const auto& r : available_robots(models_dir, scenes_dir)) names += (names.empty() ? "" : ", ") + r.name;
  throw tga::InputError(spec, 0,
                        "no such robot: give a name (" + names + "), a folder with a tga_map.yaml, or an MJCF file");
}

std::vector<RobotChoice> available_robots(const std::string& models_dir, const std::string& scenes_dir) {
  std::vector<RobotChoice> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(models_dir, ec)) {
    if (!e.is_directory()) continue;
    try {
      RobotChoice c = of_folder(e.path(), scenes_dir);
      if (!c.map.empty()) out.push_back(std::move(c));
    } catch (const tga::InputError&) {  // a folder without its MJCF at hand (e.g. the shared folder absent)
    }
  }
  std::sort(out.begin(), out.end(), [](const RobotChoice& a, const RobotChoice& b) { return a.name < b.name; });
  return out;
}

}  // namespace ginga_app
