// ginga dance: a recording and its music to a checked robot trajectory in
// one call. The run is a job (written first, so `ginga dance --job` and
// `ginga check` replay it): the recording's beats, the TGA model analysed
// from it, synthesis to the song's beats (or the dance's own tempo), the
// retargeting onto the robot and the robust check. Without an amplitude
// given, the largest of kAmplitudeSteps whose robust check passes is kept.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "retarget/pipeline.h"
#include "sim/robustness.h"
#include "tools/app/job.h"
#include "tools/app/robot_choice.h"

namespace ginga_app {

inline constexpr double kAmplitudeSteps[] = {1.0, 0.8, 0.65, 0.5, 0.4, 0.3};

struct DanceRequest {
  std::string recording;                 // BVH, CSV, JSON or a music-to-dance folder
  std::optional<tga::BeatSource> beats;  // none: the song beside the recording, else the motion's own beats
  int beats_per_bar = 4;
  std::string robot = "ginga_mini";  // a name, a folder or an MJCF file (resolve_robot)
  double seconds = 30;
  std::optional<double> amplitude;         // none: searched down kAmplitudeSteps
  std::optional<retarget::FootMode> mode;  // none: the job's default (planted)
  int resolution = 4;
  bool variability = false;
  uint64_t seed = 1;
  std::string output_dir = "ginga-dance";
};

// The song of a recording: audio.* in its music-to-dance folder, or a song
// with the recording's stem beside it; empty when there is none.
std::string song_of_recording(const std::string& recording);

// The job a request runs, its map proposed (and written into the output
// folder) when the robot has none; notes say what was decided.
struct DancePlan {
  ginga_app::Job job;
  std::string job_path;
  std::vector<std::string> notes;
};
DancePlan plan_dance(const DanceRequest& request, const std::string& models_dir, const std::string& scenes_dir);

// One attempt: the job at one amplitude, retargeted and robustly checked.
struct DanceAttempt {
  double amplitude = 1;
  retarget::RetargetRun run;
  sim::CheckReport report;
  std::string missed;  // the retargeting's targets missed, in words (RetargetRun::targets_missed)
  bool targets_met() const { return missed.empty(); }
};

// Called once the recording is analysed (how its beats were found), before
// each attempt (amplitude, attempt index), with the check's rollouts as
// they end, and with each attempt done.
struct DanceAttempt;
struct DanceProgress {
  std::function<void(double amplitude, int attempt)> attempt;
  std::function<void(int done, int total)> rollouts;
  std::function<void(const DanceAttempt&)> attempted;
  std::function<void(const std::vector<std::string>& beat_notes)>
      analysed;  // the recording's beats found, its model made
};

// The job's dance, at its amplitude or (search) at the largest of
// kAmplitudeSteps at or below it that passes; every attempt returned, the
// kept one last.
std::vector<DanceAttempt> run_dance(const ginga_app::Job& job, bool search_amplitude, const DanceProgress& progress);

// The feet's mode of a run in one line: stepping with its number of steps,
// or planted (a choreography: how to make its steps).
std::string feet_line(const DanceAttempt& attempt);

// Where a run's files go: the job's stem in its folder.
struct DanceFiles {
  std::string trajectory, report;
};
DanceFiles dance_files(const std::string& job_path);

}  // namespace ginga_app
