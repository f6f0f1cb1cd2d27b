// Job files (YAML, scenes/*.yaml): a dance source, a robot, the
// retargeting parameters and the simulator's physics and gains, so a run
// can be named and repeated (ginga retarget --job, check, sweep, dance,
// view). The format: docs/formats.md#jobs.
#pragma once
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "retarget/retarget.h"
#include "tga/beat_source.h"
#include "tga/enum_names.h"

namespace ginga_app {

// zmp: the ZMP filter (planted mode); off: the ZMP measured only.
enum class BalanceSetting { zmp, off };
inline constexpr tga::EnumNames<BalanceSetting, 2> kBalanceSettingNames{
    {{{BalanceSetting::zmp, "zmp"}, {BalanceSetting::off, "off"}}}};

// The simulator's integrator and constraint solver, by MuJoCo's names
// ("Euler", "RK4", "implicit"; "PGS", "CG", "Newton").
enum class Integrator { euler, rk4, implicit };
enum class Solver { pgs, cg, newton };
inline constexpr tga::EnumNames<Integrator, 3> kIntegratorNames{
    {{{Integrator::euler, "Euler"}, {Integrator::rk4, "RK4"}, {Integrator::implicit, "implicit"}}}};
inline constexpr tga::EnumNames<Solver, 3> kSolverNames{
    {{{Solver::pgs, "PGS"}, {Solver::cg, "CG"}, {Solver::newton, "Newton"}}}};

struct Job {
  std::string path;
  // The dance: exactly one of a built-in reference dancer, a TGA model, or
  // a recording (with its beats, or none to retarget it frame by frame).
  std::string reference;  // "samba" | "charleston"
  std::string model, recording;
  // A recording's beats: a beat file or its song (`beats`), estimated from
  // the motion, or (neither given) a constant tempo `bpm` from `downbeat`
  // (NaN: the motion's own phase at that tempo).
  std::string beats;
  double bpm = 0;  // the tempo danced (0: the dance's own); a recording's own without beats
  double downbeat_s = NAN;
  double audio_offset_s = NAN;  // song time of the recording's first frame (NaN: its config.json, else 0)
  bool estimate_beats = false, sync_clock = true;
  int beats_per_bar = 4;  // a recording's meter (with its beats or song)
  double seconds = 15;
  int resolution = 4;
  bool variability = false;
  uint64_t seed = 1;
  double amplitude = 1;  // the dance scaled about its mean pose before balancing
  // The robot.
  std::string robot, scene, map;  // paths resolved against the job's folder
  retarget::FootMode mode = retarget::FootMode::planted;
  BalanceSetting balance = BalanceSetting::zmp;
  double control_rate_hz = 500;
  double velocity_limit_rad_s = 6;
  // Simulation (ginga check): physics over the scene's own (0 / none: keep
  // the scene's) and PD gains per joint or actuator name: [kp, kd].
  double timestep_s = 0;
  std::optional<Integrator> integrator;
  std::optional<Solver> solver;
  int solver_iterations = 0;
  std::map<std::string, std::pair<double, double>> gains;
};

// Throws tga::InputError naming the field and line: unknown keys (with the
// closest valid one), values of the wrong type, out of range or not finite.
Job load_job(const std::string& path);

// The job as a file load_job reads back (paths relative to the file's
// folder when under it); written by ginga dance to replay its run.
std::string format_job(const Job& job, const std::string& path);

// A recording's beat source; nullopt when the job retargets it frame by
// frame (no beats).
std::optional<tga::BeatSource> beat_source_of_job(const Job& job);

// Job files, with YAML lists (`jobs: [a.yaml, ...]`, paths relative to the
// list) replaced by the files they name.
std::vector<std::string> expand_job_lists(const std::vector<std::string>& paths);

}  // namespace ginga_app
