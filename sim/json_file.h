// Internal to sim: a ginga JSON file of a given format and schema version.
#pragma once
#include <nlohmann/json.hpp>

#include <string>

#include "tga/error.h"

namespace sim {

// The parsed object; tga::InputError for invalid JSON, another format
// ("not a <what> (format: <format>)") or another version.
inline nlohmann::json read_versioned_json(const std::string& path, const std::string& format, int version, const std::string& what) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(tga::read_file(path));
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range.406 for a number like 1e999
    throw tga::InputError(path, 0, std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_object() || j.value("format", "") != format) throw tga::InputError(path, 0, "not a " + what + " (format: " + format + ")");
  if (j.value("version", 0) != version) throw tga::InputError(path, 0, what + " version " + std::to_string(j.value("version", 0)) + " is not supported");
  return j;
}

}  // namespace sim
