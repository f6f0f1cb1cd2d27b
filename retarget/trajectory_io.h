// The trajectory file ginga hands to simulation and hardware: JSON (all of
// it) and CSV (time + qpos).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "retarget/balance.h"
#include "retarget/retarget.h"

namespace retarget {

struct TrajectoryFile {
  static constexpr int kSchemaVersion = 1;
  std::string robot_path, robot_sha256, robot_name;
  std::vector<std::string> qpos_names;      // nq names (free joint: x y z qw qx qy qz)
  std::vector<std::string> actuator_names;  // the order of tau_ff
  int nq = 0, nv = 0;
  std::string mode;  // planted | follow
  uint64_t seed = 0;
  bool variability = false;
  std::string model_path, map_path;  // the dance model (or recording) and the landmark map it was retargeted with
  std::vector<double> beat_times, key_times;
  int beats_per_bar = 0;  // 0: not known (beat_times[0] is a downbeat when known)
  std::vector<std::string> scaled;
  std::array<double, tga::kTga20JointCount> residual_mean_mm{}, residual_max_mm{};
  double min_com_margin_mm = 0;
  int self_contact_key_poses = 0;  // key-poses left touching themselves after avoidance
  double max_pelvis_tilt_deg = 0;
  BalanceFilterResult zmp;     // the ZMP filter's before and after (follow mode: not run)
  double amplitude_asked = 1;  // the request's
  // The share of the dance's motion about its mean pose kept: per frame,
  // amplitude_asked x the ZMP ladder's gain x the torque limit's gain
  // (note_amplitude_kept); the least and the mean over the frames.
  double amplitude_kept = 1, amplitude_kept_mean = 1;
  // The written trajectory against the retargeting's targets beside the
  // ZMP's (docs/formats.md, report.speed and report.feet): its hinges
  // against the velocity limit it is kept under, its stance feet against
  // their targets (none: not measured; the feet in follow mode).
  std::optional<SpeedExcess> speed;
  std::optional<FeetOffTarget> feet;
  JointTrajectory trajectory;
};

// A trajectory as read from `path`, within docs/formats.md's limits: rate
// 1 .. 10000 Hz, at least one frame, a bounded duration, one name per
// qpos, finite numbers throughout, beat times increasing. InputError
// naming the field otherwise.
void validate_trajectory_file(const TrajectoryFile& t, const std::string& path);
// The trajectory was made for this robot's layout: nq, nv and, when it
// carries feed-forward torques, the robot's actuator names in order (a
// mismatch is a wrong input, exit 2, not a failed check).
void require_matches_robot(const mjModel* m, const TrajectoryFile& t, const std::string& path);

std::vector<std::string> qpos_names(const mjModel* m);
std::vector<std::string> actuator_names(const mjModel* m);
std::string format_trajectory_json(const TrajectoryFile& t);
std::string format_trajectory_csv(const TrajectoryFile& t);
// SHA-256 of what the trajectory is (robot hash, names, timing, beats,
// seed, qpos/qvel/qacc/tau_ff bytes), not of its text: equal for a file and
// the same trajectory read back; any edit to the numbers changes it.
std::string trajectory_digest(const TrajectoryFile& t);

}  // namespace retarget
