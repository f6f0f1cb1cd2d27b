// Job files (YAML, scenes/*.yaml): a dance source, a robot and the
// parameters, so a run can be named and repeated (ginga retarget --job;
// later ginga check and ginga view).
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace retarget {

struct Job {
  std::string path;
  // The dance: exactly one of a built-in reference dancer, a TGA model, or
  // a recording (with its beats, or none to retarget it frame by frame).
  std::string reference;  // "samba" | "charleston"
  std::string model, recording, beats;
  double bpm = 0;         // 0: the dance's own tempo
  int beats_per_bar = 4;  // a recording's meter (with its beats or song)
  double seconds = 15;
  int resolution = 4;
  bool variability = false;
  uint64_t seed = 1;
  double amplitude = 1;  // the dance scaled about its mean pose before balancing
  // The robot.
  std::string robot, scene, map;  // paths resolved against the job's folder
  std::string mode = "planted";
  std::string balance = "zmp";  // zmp: the ZMP filter (planted mode); off: measured only
  double control_rate_hz = 500;
  double velocity_limit_rad_s = 6;
  // Simulation (ginga check): physics over the scene's own (0 / empty: keep
  // the scene's) and PD gains per joint or actuator name: [kp, kd].
  double timestep_s = 0;
  std::string integrator, solver;  // Euler | RK4 | implicit; PGS | CG | Newton
  int solver_iterations = 0;
  std::map<std::string, std::pair<double, double>> gains;
};

// Throws tga::InputError naming the field and line.
Job load_job(const std::string& path);

// Job files, with YAML lists (`jobs: [a.yaml, ...]`, paths relative to the
// list) replaced by the files they name.
std::vector<std::string> expand_job_lists(const std::vector<std::string>& paths);

}  // namespace retarget
