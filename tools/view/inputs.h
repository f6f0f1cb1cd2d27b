// What ginga view and ginga render open: a job, a TGA model (danced on
// ginga_mini), a trajectory (on the robot it names) or a raw recording
// (BVH, CSV, JSON or a music-to-dance folder: its TGA-20 stick figure),
// the kind decided by ginga_app::kind_of_input.
#pragma once
#include <cmath>
#include <optional>
#include <string>

#include "tools/app/input_kind.h"
#include "tools/app/job.h"
#include "tools/view/dance_view.h"

namespace ginga_view {

using ginga_app::InputKind;
using ginga_app::kind_of_input;
using ginga_app::name_of;

// What an input names as a job: a job file, or a TGA model (a job dancing
// it for 20 s on the built-in ginga_mini); nullopt for a trajectory or a
// recording.
std::optional<ginga_app::Job> job_of_input(const std::string& path, const std::string& models_dir,
                                           const std::string& scenes_dir);

// The scene for a trajectory's robot: the built-in robot's floor scene
// when the trajectory's robot file is one of them, else the robot file
// itself (resolved from the working folder, then the trajectory's);
// tga::InputError when it is neither there nor given.
std::string scene_of_trajectory(const retarget::TrajectoryFile& trajectory, const std::string& trajectory_path,
                                const std::string& models_dir, const std::string& scenes_dir);

// A raw recording as a show: a floor and its TGA-20 stick figure; beats
// from a beat file or a song (tracked), on the recording's clock, when given.
// audio_offset_s: the song time of the recording's first frame (NaN: a
// music-to-dance config.json, else 0).
DanceShow show_of_recording(const std::string& path, const std::string& beats, const std::string& audio,
                            double audio_offset_s);

struct ShowRequest {
  std::string input, robot, audio, beats;  // robot: a scene MJCF overriding the input's
  double audio_offset_s = NAN;
  std::string models_dir, scenes_dir;
};
// The job of a request (job or model) with --robot (its scene) and --audio
// (danced to the song's beats) applied; nullopt for the other kinds.
std::optional<ginga_app::Job> job_of_request(const ShowRequest& q);
// The show: the job retargeted (seconds of work; says so on stdout), the
// trajectory on its robot, or the recording.
DanceShow show_of_request(const ShowRequest& q, const std::optional<ginga_app::Job>& job);

}  // namespace ginga_view
