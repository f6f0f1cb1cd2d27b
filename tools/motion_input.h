// Command-line options shared by every command that reads motion.
#pragma once
#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

#include "tga/import.h"

namespace ginga_cli {

struct MotionInput {
  std::string units, up, map_path;
  bool keep_first_frame = false;

  void add(CLI::App* cmd) {
    cmd->add_option("--units", units, "Length unit of the file: m, cm, mm, in, cmu (default: from the file or guessed from the body's size)")
        ->check(CLI::IsMember({"m", "cm", "mm", "in", "cmu"}));
    cmd->add_option("--up", up, "Up axis of the file: y or z (default: y for BVH/JSON, the file's own for CSV)")
        ->check(CLI::IsMember({"y", "z"}));
    cmd->add_option("--map", map_path, "Skeleton map YAML (source joints -> TGA-20); default: a built-in map, auto-detected")
        ->check(CLI::ExistingFile);
    cmd->add_flag("--keep-first-frame", keep_first_frame, "Keep frame 0 even when it is an added rest pose");
  }

  tga::ImportOptions options(double rate_hz) const {
    tga::ImportOptions o;
    if (!units.empty()) o.units = tga::parse_length_unit(units);
    if (!up.empty()) o.up = up == "y" ? tga::UpAxis::y : tga::UpAxis::z;
    o.map_path = map_path;
    o.rate_hz = rate_hz;
    o.keep_first_frame = keep_first_frame;
    return o;
  }
};

inline std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace ginga_cli
