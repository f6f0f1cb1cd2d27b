// Job files (YAML, scenes/*.yaml): a dance source, a robot and the
// parameters, so a run can be named and repeated (ginga retarget --job;
// later ginga check and ginga view).
#pragma once
#include <cstdint>
#include <optional>
#include <string>

namespace retarget {

struct Job {
  std::string path;
  // The dance: exactly one of a built-in reference dancer, a TGA model, or
  // a recording (with its beats, or none to retarget it frame by frame).
  std::string reference;  // "samba" | "charleston"
  std::string model, recording, beats;
  double bpm = 0;         // 0: the dance's own tempo
  double seconds = 15;
  int resolution = 4;
  bool variability = false;
  uint64_t seed = 1;
  // The robot.
  std::string robot, scene, map;  // paths resolved against the job's folder
  std::string mode = "planted";
  double control_rate_hz = 500;
  double velocity_limit_rad_s = 6;
};

// Throws tga::InputError naming the field and line.
Job load_job(const std::string& path);

}  // namespace retarget
