// The whole retargeting pipeline as one call (ginga retarget, check, sweep,
// the demo): a dance (a TGA model, a job's reference dancer, or a recording
// frame by frame) -> key-poses on the music grid -> the robot's joints ->
// a joint trajectory with planted feet, dynamic balance (ZMP filter),
// fade in/out and feed-forward torques.
#pragma once
#include <array>
#include <optional>
#include <string>

#include "retarget/configuration.h"
#include "retarget/retarget.h"
#include "retarget/trajectory_io.h"
#include "tga/analysis.h"
#include "tga/choreography.h"
#include "tga/synthesis.h"

namespace retarget {

struct RetargetRequest {
  // The dance's file: a TGA model, a choreography model or a recording
  // (empty: a dance made in memory, model_data or choreography_data). Its
  // label names the dance for the user and in the trajectory's source
  // (empty: the path).
  std::string model_path, model_label;
  std::string robot, map, beats;
  FootMode mode = FootMode::planted;
  std::optional<tga::TgaModel> model_data;                  // a model made in memory (a job's reference dancer)
  std::optional<tga::ChoreographyModel> choreography_data;  // a job's recording when a choreography fits it
  double bpm = 0, seconds = 15, rate_hz = 500, velocity_limit = 6.0, frame_rate_hz = 50;
  double fade_s = 1.0;     // fade in from rest and out to rest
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

// How much of the dance the robot keeps, per TGA-20 landmark: the
// correlation (Eq. 7 over the three axes) of the robot's landmark path
// with the scaled human's key-poses splined, and the amplitude kept (RMS
// about the mean path, robot over human), both at 50 Hz over the dance.
struct DanceFidelity {
  std::array<double, tga::kTga20JointCount> path_r{}, amplitude_kept{};
  int samples = 0;
};

struct RetargetRun {
  TrajectoryFile file;
  // Synthesis from a model: the model rescaled to the robot's segments and
  // its key-poses on the beats danced (empty when a recording was
  // retargeted frame by frame).
  std::optional<tga::TgaModel> robot_model;
  tga::KeyPoses keys;
  int key_poses = 0, forced = 0;
  bool choreography = false;  // the model was a choreography (its units rescaled like a cycle's classes)
  DanceFidelity fidelity;
  double seconds_per_key_pose = 0;
  FootMode mode = FootMode::planted;  // the mode danced (the request's, or the one chosen)
  ContactSchedule steps;              // stepping: the dance's steps
  double step_lift_m = 0;             // stepping: how high a swing lifts the foot
  // The retargeting's targets it missed, in words ("ZMP, joint speed,
  // feet"; the ZMP's only with the filter on; the speed and the feet as
  // file.speed and file.feet measured them): empty when all are met.
  std::string targets_missed(bool zmp_filter) const;
};

// The amplitude kept (docs/formats.md, the trajectory's report): per
// frame, everything that scaled the dance about its mean pose, the
// amplitude asked x min(the body's share, the arms' and head's), the
// body's the ZMP ladder's gain (zmp.gain, or zmp.amplitude for every frame
// when it is empty) x the torque limit's gain, the arms' and head's their
// own torque gain (stepping); an empty gain is all 1. file's
// amplitude_kept is the least over the frames, amplitude_kept_mean the
// mean.
void note_amplitude_kept(const BalanceFilterResult& zmp, const std::vector<double>& torque_gain,
                         const std::vector<double>& arms_and_head_gain, TrajectoryFile& file);

// Throws tga::InputError for bad files. A model file is a TGA cycle model
// or a choreography model (by its format field).
RetargetRun retarget_dance(const RetargetRequest& request);

// Every movement unit's spheres rescaled to the robot's segments as
// rescale_model does a cycle's classes; the dance's travel with the legs.
// Planted feet: the dance faces its first bar's way on the spot (turns and
// travel need steps: the other modes keep them).
tga::ChoreographyModel rescale_choreography(const tga::ChoreographyModel& model, const Morphology& robot, bool planted);

// The fidelity of a joint trajectory to the key-poses it was made from
// (the robot's state is moved along the trajectory).
DanceFidelity dance_fidelity(Configuration& robot, const JointTrajectory& trajectory, const tga::KeyPoses& keys);

}  // namespace retarget
