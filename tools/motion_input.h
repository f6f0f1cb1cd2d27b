// Command-line options shared by every command that reads motion.
#pragma once
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <string>

#include "tga/glitches.h"
#include "tga/import.h"
#include "tga/meter.h"

namespace ginga_cli {

struct MotionInput {
  std::string units, up, map_path;
  bool keep_first_frame = false;

  void add(CLI::App* cmd) {
    cmd->add_option(
           "--units", units,
           "Length unit of the file: m, cm, mm, in, cmu (default: from the file or guessed from the body's size)")
        ->check(CLI::IsMember({"m", "cm", "mm", "in", "cmu"}));
    cmd->add_option("--up", up, "Up axis of the file: y or z (default: y for BVH/JSON, the file's own for CSV)")
        ->check(CLI::IsMember({"y", "z"}));
    cmd->add_option("--map", map_path,
                    "Skeleton map YAML (source joints -> TGA-20); default: a built-in map, auto-detected")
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

// The tracking glitches of a TGA-20 recording, one line for the user.
inline std::string glitch_summary(const tga::GlitchReport& g, const tga::Recording& rec) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%zu frames (%d next to a joint faster than %.0f m/s, %d where a bone's length jumps by over 5 cm); "
                "fastest joint %.1f m/s",
                g.frames.size(), g.speed_frames, tga::kMaxHumanSpeedMps, g.bone_frames, g.fastest_mps);
  std::string s = buf;
  if (g.fastest_frame >= 0) {
    std::snprintf(buf, sizeof buf, " (%s at %.3f s)", rec.joint_names[static_cast<size_t>(g.fastest_joint)].c_str(),
                  rec.source.start_time_s + g.fastest_frame / rec.frame_rate_hz);
    s += buf;
  }
  return s;
}

// --repair-glitches: the glitched frames of the TGA-20 view replaced by
// interpolation; says how many.
inline void repair_glitches_if(bool repair, tga::Recording& tga20) {
  if (!repair) return;
  const tga::GlitchReport g = tga::find_glitches(tga20);
  const int n = tga::repair_glitches(tga20, g.frames);
  std::printf("glitches: %d of %d frames replaced by interpolation (%s)\n", n, tga20.frames(),
              glitch_summary(g, tga20).c_str());
}

inline std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace ginga_cli
