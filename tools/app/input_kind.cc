#include "tools/app/input_kind.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tga/error.h"

namespace ginga_app {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

InputKind kind_of_yaml(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(tga::read_file(path));
  } catch (const YAML::Exception& e) {
    throw tga::InputError(path, e.mark.line + 1, "not YAML: " + e.msg);
  }
  if (!root.IsMap()) throw tga::InputError(path, 0, "expected a job or a TGA model (a YAML mapping)");
  if (!root["format"]) return InputKind::job;
  const std::string format = root["format"].as<std::string>("");
  if (format == "ginga-tga-model") return InputKind::tga_model;
  if (format == "ginga-choreography-model")
    throw tga::InputError(path, root["format"].Mark().line + 1,
                          "a choreography model: retarget it first (ginga retarget MODEL), then check or view the "
                          "trajectory");
  throw tga::InputError(path, root["format"].Mark().line + 1,
                        "field 'format': '" + format + "' is neither a job nor a TGA model (ginga-tga-model)");
}

InputKind kind_of_json(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(tga::read_file(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw tga::InputError(path, 0, "not JSON: a syntax error at byte " + std::to_string(e.byte));
  } catch (const nlohmann::json::exception&) {
    throw tga::InputError(path, 0, "not JSON ginga can read: a number out of range (e.g. 1e999) or invalid text");
  }
  if (!j.is_object() || !j.contains("format")) return InputKind::recording;
  if (!j["format"].is_string())
    throw tga::InputError(path, 0, "field 'format' must be a string (a trajectory's is 'ginga-trajectory')");
  const std::string format = j["format"].get<std::string>();
  if (format == "ginga-trajectory") return InputKind::trajectory;
  throw tga::InputError(
      path, 0, "field 'format': '" + format + "' is not a ginga trajectory (nor a job, a model or a recording)");
}

}  // namespace

const char* name_of(InputKind kind) {
  switch (kind) {
    case InputKind::job: return "job";
    case InputKind::tga_model: return "TGA model";
    case InputKind::trajectory: return "trajectory";
    case InputKind::recording: return "recording";
  }
  return "?";
}

InputKind kind_of_input(const std::string& path) {
  if (fs::is_directory(path)) return InputKind::recording;
  tga::require_regular_file(path);
  const std::string ext = lower_extension(path);
  if (ext == ".yaml" || ext == ".yml") return kind_of_yaml(path);
  if (ext == ".json") return kind_of_json(path);
  if (ext == ".bvh" || ext == ".csv") return InputKind::recording;
  throw tga::InputError(path, 0,
                        "not a ginga input: give a job or model (.yaml), a trajectory (.json), or a recording (.bvh "
                        ".csv .json, a folder)");
}

}  // namespace ginga_app
