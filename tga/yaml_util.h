// yaml-cpp with ginga's errors (internal to tga/).
#pragma once
#include <yaml-cpp/yaml.h>

#include <string>

#include "tga/error.h"

namespace tga {

inline int yaml_line(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

inline YAML::Node load_yaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line + 1, "invalid YAML: " + e.msg);
  }
}

}  // namespace tga
