// The whole retargeting pipeline as one call (ginga retarget, check, sweep,
// the demo): a dance (a TGA model, a job's reference dancer, or a recording
// frame by frame) -> key-poses on the music grid -> the robot's joints ->
// a joint trajectory with planted feet, dynamic balance (ZMP filter),
// fade in/out and feed-forward torques.
#pragma once
#include <optional>
#include <string>

#include "retarget/job.h"
#include "retarget/trajectory_io.h"
#include "tga/analysis.h"
#include "tga/synthesis.h"

namespace retarget {

struct RetargetRequest {
  std::string model, robot, map, beats, mode = "planted";
  std::optional<tga::TgaModel> model_data;  // a model made in memory (a job's reference dancer)
  double bpm = 0, seconds = 15, rate_hz = 500, velocity_limit = 6.0, frame_rate_hz = 50;
  double fade_s = 1.0;  // fade in from rest and out to rest
  double amplitude = 1.0;  // the dance scaled about its mean pose (joint space) before balancing
  bool zmp_filter = true;  // planted mode: the ZMP filter (off: the ZMP is only measured)
  bool variability = false;
  uint64_t seed = 1;
  // The recording the model was analysed from, with its beats (a job's
  // reference dancer or recording): kept to be shown beside the synthesis.
  std::optional<tga::Recording> captured;
  std::vector<double> captured_beat_times;
  std::vector<std::string> beat_notes;  // how the recording's beats were found, for the user
};

struct RetargetRun {
  TrajectoryFile file;
  // Synthesis from a model: the model rescaled to the robot's segments and
  // its key-poses on the beats danced (empty when a recording was
  // retargeted frame by frame).
  std::optional<tga::TgaModel> robot_model;
  tga::KeyPoses keys;
  int key_poses = 0, forced = 0;
  double seconds_per_key_pose = 0;
};

// Throws tga::InputError for bad files.
RetargetRun retarget_dance(const RetargetRequest& request);

// A job's dance as a request: a reference dancer is made and analysed here.
RetargetRequest request_of_job(const Job& job);

}  // namespace retarget
