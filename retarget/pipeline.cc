#include "retarget/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "retarget/balance.h"
#include "retarget/hardware.h"
#include "retarget/model_files.h"
#include "retarget/pelvis_turn.h"
#include "retarget/torque_limit.h"
#include "tga/beat_source.h"
#include "tga/tga.h"

namespace retarget {

namespace fs = std::filesystem;

namespace {

// The joint ranges the key-poses are solved in, less the hardware's
// position margin (what the check and export require of the result).
Morphology within_margin(Morphology robot, double margin) {
  for (auto& j : robot.joints)
    if (j.upper - j.lower > 4 * margin) j.lower += margin, j.upper -= margin;
  return robot;
}

// The target beats of a synthesis: the request's file or song, else its
// tempo (the model's by default) for q.seconds.
tga::MetricGrid target_grid(const RetargetRequest& q, int B, int resolution, double source_bpm) {
  tga::BeatList beats;
  if (!q.beats.empty()) {
    beats = tga::is_audio_file(q.beats) ? tga::track_beats_from_audio(q.beats, NAN, B).beats
                                        : tga::read_beat_file(q.beats, std::nullopt);
    // --seconds honoured: the beats from the downbeat up to that length (whole bars, at least one).
    const auto first = beats.times.begin() + beats.downbeat;
    auto last = std::upper_bound(first, beats.times.end(), *first + q.seconds + 1e-9);
    last = std::min(beats.times.end(), std::max(last, first + B + 1));
    const auto kept = static_cast<size_t>(last - beats.times.begin());
    beats.times.resize(kept);
    if (beats.lines.size() > kept) beats.lines.resize(kept);
  } else {
    const double bpm = q.bpm > 0 ? q.bpm : source_bpm;
    beats = tga::beats_for_cycles(bpm, B, std::max(1, static_cast<int>(std::ceil(q.seconds * bpm / 60.0 / B - 1e-9))));
  }
  return tga::make_metric_grid(beats, B, resolution);
}

// Either model's synthesis options from the request.
template <class Options>
Options synthesis_options(const RetargetRequest& q) {
  Options o;
  o.variability = q.variability, o.seed = q.seed;
  return o;
}

// The median beat interval (half a second without beats).
double beat_period(std::vector<double> beats) {
  if (beats.size() < 2) return 0.5;
  for (size_t i = 0; i + 1 < beats.size(); ++i) beats[i] = beats[i + 1] - beats[i];
  beats.pop_back();
  std::nth_element(beats.begin(), beats.begin() + static_cast<std::ptrdiff_t>(beats.size() / 2), beats.end());
  return beats[beats.size() / 2];
}

bool is_choreography_file(const std::string& path) {
  return tga::model_file_format(tga::read_file(path), path) == tga::kChoreographyFormat;
}

// Eq. 7 over the three axes of two paths, and the RMS ratio about their means.
std::pair<double, double> path_correlation(const std::vector<Vec3>& robot, const std::vector<Vec3>& human) {
  Vec3 mr = Vec3::Zero(), mh = Vec3::Zero();
  for (size_t i = 0; i < robot.size(); ++i)
    mr += robot[i] / static_cast<double>(robot.size()), mh += human[i] / static_cast<double>(robot.size());
  double rh = 0, rr = 0, hh = 0;
  for (size_t i = 0; i < robot.size(); ++i) {
    const Vec3 a = robot[i] - mr, b = human[i] - mh;
    rh += a.dot(b), rr += a.squaredNorm(), hh += b.squaredNorm();
  }
  return {rr > 0 && hh > 0 ? rh / std::sqrt(rr * hh) : 0, hh > 0 ? std::sqrt(rr / hh) : 0};
}

}  // namespace

tga::ChoreographyModel rescale_choreography(const tga::ChoreographyModel& in, const Morphology& robot, bool planted) {
  tga::ChoreographyModel out = in;
  for (auto& u : out.units) {
    tga::TgaModel unit;  // W + 1 classes as one "bar" of W + 1 beats, for rescale_model
    unit.beats_per_bar = in.classes() + 1, unit.resolution = 1;
    unit.segment_lengths = in.segment_lengths, unit.centroid_height = in.centroid_height;
    unit.joints = u.joints, unit.centroid_track = u.centroid_track;
    const tga::TgaModel scaled = rescale_model(unit, robot);
    u.joints = scaled.joints, u.centroid_track = scaled.centroid_track;
    out.centroid_height = scaled.centroid_height, out.segment_lengths = scaled.segment_lengths;
  }
  const double legs = in.segment_lengths[tga::kLeftKnee] + in.segment_lengths[tga::kLeftAnkle];
  const double s =
      legs > 0 ? (robot.segment_lengths[tga::kLeftKnee] + robot.segment_lengths[tga::kLeftAnkle]) / legs : 1.0;
  for (auto& u : out.units) {
    u.travel = s * (planted ? Vec3(0, 0, u.travel.z()) : u.travel);
    if (planted) u.turn_rad = 0;
  }
  // The dance starts where the robot stands: its first bar's place is the origin.
  for (auto& d : out.dances) {
    const tga::DanceBar first = d.bars.front();
    const Vec3 origin(first.mean_centroid.x(), first.mean_centroid.y(), 0);
    for (auto& b : d.bars) {
      const Vec3 c = planted ? Vec3(origin.x(), origin.y(), b.mean_centroid.z()) : b.mean_centroid;
      b.mean_centroid = s * (c - origin);
      if (planted) b.heading_rad = first.heading_rad;
    }
  }
  return out;
}

DanceFidelity dance_fidelity(Configuration& robot, const JointTrajectory& tr, const tga::KeyPoses& keys) {
  DanceFidelity f;
  if (keys.times.size() < 2 || tr.frames < 2) return f;
  Eigen::MatrixXd values(static_cast<Eigen::Index>(keys.times.size()), 3 * tga::kTga20JointCount);
  for (size_t i = 0; i < keys.times.size(); ++i)
    for (int j = 0; j < tga::kTga20JointCount; ++j)
      values.block<1, 3>(static_cast<Eigen::Index>(i), 3 * j) =
          (keys.poses[i][static_cast<size_t>(j)] + keys.centroid[i]).transpose();
  const tga::NaturalCubicSpline human(keys.times, values);
  // The human's paths in the robot's axes (forward, left, up), as the IK
  // targets are: the dancer's mean facing from the hips.
  Vec3 left = Vec3::Zero();
  for (const auto& p : keys.poses) left += p[tga::kLeftHip] - p[tga::kRightHip];
  left.z() = 0;
  left.normalize();
  const Vec3 forward = left.cross(Vec3::UnitZ());
  std::vector<double> times;
  std::vector<int> frames;
  const int step = std::max(1, static_cast<int>(std::lround(tr.rate_hz / 50)));
  for (int k = 0; k < tr.frames; k += step) {
    const double t = tr.start_s + k / tr.rate_hz;
    if (t >= keys.times.front() && t <= keys.times.back()) times.push_back(t), frames.push_back(k);
  }
  if (times.size() < 2) return f;
  const Eigen::MatrixXd h = human.sample(times);
  std::array<std::vector<Vec3>, tga::kTga20JointCount> robot_path, human_path;
  const size_t nq = static_cast<size_t>(robot.model()->nq);
  for (size_t i = 0; i < frames.size(); ++i) {
    robot.update(&tr.qpos[static_cast<size_t>(frames[i]) * nq]);
    for (int j = 0; j < tga::kTga20JointCount; ++j) {
      robot_path[static_cast<size_t>(j)].push_back(robot.landmark(j));
      const Vec3 w = h.block<1, 3>(static_cast<Eigen::Index>(i), 3 * j).transpose();
      human_path[static_cast<size_t>(j)].push_back(Vec3(forward.dot(w), left.dot(w), w.z()));
    }
  }
  for (int j = 0; j < tga::kTga20JointCount; ++j)
    std::tie(f.path_r[static_cast<size_t>(j)], f.amplitude_kept[static_cast<size_t>(j)]) =
        path_correlation(robot_path[static_cast<size_t>(j)], human_path[static_cast<size_t>(j)]);
  f.samples = static_cast<int>(times.size());
  return f;
}

namespace {

void note_torque_limit(const TorqueLimitResult& r, JointTrajectory& tr) {
  if (r.passes == 0) return;
  char buf[240];
  if (r.kept_pass == 0) {
    char lowered[80] = "did not lower it";
    if (r.lowest_tried_share < r.peak_share_before)
      std::snprintf(lowered, sizeof lowered, "got it to %.0f %% at the least, not within the limit",
                    100 * r.lowest_tried_share);
    std::snprintf(buf, sizeof buf,
                  "feed-forward torque: peak %.0f %% of what %s may use; %d pass%s of a lower amplitude %s: not "
                  "limited",
                  100 * r.peak_share_before, r.worst_joint.c_str(), r.passes, r.passes == 1 ? "" : "es", lowered);
    tr.scaled.emplace_back(buf);
    return;
  }
  char after[60];
  if (r.kept_pass == r.passes)
    std::snprintf(after, sizeof after, "after %d pass%s", r.passes, r.passes == 1 ? "" : "es");
  else
    std::snprintf(after, sizeof after, "at pass %d of %d, the lowest within what is allowed", r.kept_pass, r.passes);
  std::snprintf(buf, sizeof buf,
                "feed-forward torque: peak %.0f %% of what %s may use, %.0f %% %s; amplitude x %.2f at the least, "
                "%.0f %% of the dance scaled",
                100 * r.peak_share_before, r.worst_joint.c_str(), 100 * r.peak_share_after, after, r.min_gain,
                100 * r.scaled_share);
  tr.scaled.emplace_back(buf);
  if (!r.arms_and_head_gain.empty()) {
    std::snprintf(buf, sizeof buf, "feed-forward torque: the arms and head by their own gain, x %.2f at the least",
                  *std::min_element(r.arms_and_head_gain.begin(), r.arms_and_head_gain.end()));
    tr.scaled.emplace_back(buf);
  }
}

// A stance foot off its target by the check's penetration bound (a sole
// 5 mm into, above or along the floor) is a missed target.
constexpr double kFeetToleranceM = 0.005;

void note_feet_off_target(TrajectoryFile& file) {
  const FeetOffTarget& e = *file.feet;
  if (e.reached()) return;
  char buf[240];
  std::snprintf(
      buf, sizeof buf,
      "feet: a stance foot off its target by up to %.1f mm at %.2f s, over %.0f mm for %.2f s (TARGET NOT MET: a leg "
      "cannot put its foot there, a joint at its range end or the leg at full reach)",
      1000 * e.worst_m, e.worst_at_s, 1000 * e.tolerance_m, e.seconds_over);
  file.scaled.emplace_back(buf);
}

void note_speed_excess(TrajectoryFile& file) {
  const SpeedExcess& e = *file.speed;
  if (e.reached()) return;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "joint speed: %d hinges over the %.2f rad/s the dance is kept under, %.2f s in all; the fastest %s, "
                "%.2f rad/s at %.2f s (TARGET NOT MET: moved faster after the limit, by the fade, the pelvis turn, the "
                "legs' re-solve onto the feet or the balance filter)",
                e.joints_over, e.limit_rad_s, e.joint_seconds_over, e.fastest_joint.c_str(), e.peak_rad_s, e.peak_at_s);
  file.scaled.emplace_back(buf);
}

}  // namespace

void note_amplitude_kept(const BalanceFilterResult& zmp, const std::vector<double>& torque_gain,
                         const std::vector<double>& arms_and_head_gain, TrajectoryFile& file) {
  const int frames = file.trajectory.frames;
  double least = INFINITY, sum = 0;  // of the shares, x the asked after: exact when every share is 1
  for (size_t f = 0; f < static_cast<size_t>(frames); ++f) {
    const double body = (zmp.gain.empty() ? zmp.amplitude : zmp.gain[f]) * (torque_gain.empty() ? 1 : torque_gain[f]);
    const double share = arms_and_head_gain.empty() ? body : std::min(body, arms_and_head_gain[f]);
    least = std::min(least, share), sum += share;
  }
  file.amplitude_kept = file.amplitude_asked * (frames > 0 ? least : 1);
  file.amplitude_kept_mean = file.amplitude_asked * (frames > 0 ? sum / frames : 1);
}

std::string RetargetRun::targets_missed(bool zmp_filter) const {
  std::string out;
  for (const auto& [missed, name] : {std::pair{mode != FootMode::follow && zmp_filter && !file.zmp.reached, "ZMP"},
                                     std::pair{file.speed && !file.speed->reached(), "joint speed"},
                                     std::pair{file.feet && !file.feet->reached(), "feet"}})
    if (missed) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

namespace {

// The dance's key-poses on the robot's scale and the beats they are on:
// synthesised from a choreography or a TGA model on the request's grid,
// or a recording sampled frame by frame (no beats). What the model is
// goes into run.
struct DanceKeys {
  tga::KeyPoses keys;
  std::vector<double> beat_times;
};
DanceKeys dance_keys(const RetargetRequest& q, const Morphology& robot, RetargetRun& run) {
  DanceKeys out;
  const std::string ext = fs::path(q.model_path).extension().string();
  const bool model_file = !q.model_data && (ext == ".yaml" || ext == ".yml");
  if (q.choreography_data || (model_file && is_choreography_file(q.model_path))) {
    const tga::ChoreographyModel scaled =
        rescale_choreography(q.choreography_data ? *q.choreography_data : tga::load_choreography_model(q.model_path),
                             robot, q.mode == FootMode::planted);
    const tga::MetricGrid grid = target_grid(q, scaled.beats_per_bar, scaled.resolution, scaled.source_bpm);
    out.keys = tga::synthesize_choreography(scaled, grid, synthesis_options<tga::ChoreographySynthesisOptions>(q));
    out.beat_times = grid.beat_times;
    run.robot_model = tga::cycle_view(scaled);
    run.file.beats_per_bar = scaled.beats_per_bar;
    run.choreography = true;
  } else if (q.model_data || model_file) {
    const tga::TgaModel model = q.model_data ? *q.model_data : tga::load_tga_model(q.model_path);
    const tga::TgaModel scaled = rescale_model(model, robot);
    const tga::MetricGrid grid = target_grid(q, model.beats_per_bar, model.resolution, model.source_bpm);
    out.keys = tga::synthesize_key_poses(scaled, grid, synthesis_options<tga::SynthesisOptions>(q));
    out.beat_times = grid.beat_times;
    run.robot_model = scaled;
    run.file.beats_per_bar = model.beats_per_bar;
  } else {  // a recording: frame by frame, for comparison with the model
    tga::Recording rec = tga::import_motion(q.model_path, tga::ImportOptions{}).tga20;
    const int frames = std::min(rec.frames(), static_cast<int>(std::lround(q.seconds * rec.frame_rate_hz)) + 1);
    rec.positions.resize(static_cast<size_t>(frames) * tga::kTga20JointCount);
    out.keys = key_poses_of_recording(rec, robot, q.frame_rate_hz);
  }
  return out;
}

// What the trajectory file says of its robot and its source.
void describe_source(const RetargetRequest& q, const RobotModel& model, const std::string& robot_sha256,
                     const std::string& map_path, const DanceKeys& dance, FootMode mode, TrajectoryFile& f) {
  f.robot_path = q.robot;
  f.robot_sha256 = robot_sha256;  // the file and every file it includes or loads
  f.robot_name = model.morphology.name;
  f.qpos_names = qpos_names(model.m);
  f.actuator_names = actuator_names(model.m);
  f.nq = model.m->nq;
  f.nv = model.m->nv;
  f.mode = kFootModeNames.name(mode);
  f.seed = q.seed;
  f.amplitude_asked = q.amplitude;
  f.map_path = map_path;
  f.variability = q.variability;
  f.model_path = q.model_label.empty() ? q.model_path : q.model_label;
  f.beat_times = dance.beat_times;
  f.key_times = dance.keys.times;
}

// The joint trajectory through the key-poses at the amplitude asked,
// within the velocity limit, faded in and out, its pelvis turn within
// what the legs follow; stepping, the feet's track it is danced on
// (empty otherwise).
FootTrack shape_trajectory(const RobotModel& model, const std::vector<RobotKeyPose>& poses, const RetargetRequest& q,
                           double velocity_limit, RetargetRun& run) {
  const mjModel* m = model.m;
  const Morphology& robot = model.morphology;
  JointTrajectory& tr = run.file.trajectory;
  tr = joint_trajectory(m, robot, poses, q.rate_hz, velocity_limit, q.amplitude);
  const bool stepping = run.mode == FootMode::stepping;
  if (stepping) run.step_lift_m = step_lift_m(robot);
  // Stepping: the amplitude asked scales the pelvis's sway about the steps,
  // not their travel (the dance's whole path, unscaled, about the feet's).
  if (stepping && q.amplitude != 1)
    pelvis_about_feet(m, root_path(m, joint_trajectory(m, robot, poses, q.rate_hz, velocity_limit, 1)),
                      std::vector<double>(static_cast<size_t>(tr.frames), q.amplitude),
                      foot_track(run.steps, tr, run.step_lift_m, 0), tr);
  fade_in_out(m, tr, q.fade_s);
  FootTrack track;
  if (stepping) track = foot_track(run.steps, tr, run.step_lift_m, q.fade_s);
  // The hip yaw joints carry the pelvis turn: stepping, no further than
  // they reach from the feet; planted, slower than them, with room for the
  // legs' own share of their speed. Its acceleration within what the soles'
  // friction carries (21y): a balance measure, so off with the ZMP filter
  // (the dance checked as it is); the hardware's slew stays.
  if (stepping) keep_turn_within_legs(model, tr, track, 0.8 * velocity_limit);
  if (run.mode == FootMode::planted)
    limit_pelvis_turn(m, robot, tr, 0.8 * velocity_limit,
                      q.zmp_filter ? turn_acceleration_limit(model, BalanceFilterOptions{}.friction_share) : INFINITY);
  return track;
}

// The feet planted (or put on the track), the ZMP filter, the feed-forward
// torques and the hardware's torque limit on file.trajectory; the amplitude
// kept and the notes into the file.
void balance_and_limit(const RobotModel& model, const RetargetRequest& q, const std::optional<HardwareLimits>& hardware,
                       FootMode mode, const FootTrack* track, TrajectoryFile& f) {
  // The ZMP filter may lower the amplitude (its ladder, per frame): the
  // torque limit's passes start from what it kept, with the ladder off.
  bool ladder = true;
  BalanceFilterResult kept;
  const auto balance = [&](JointTrajectory t) {
    BalanceFilterResult zmp;
    if (mode != FootMode::follow) {
      plant_feet(model, t, track);
      BalanceFilterOptions bo;
      if (hardware && hardware->zmp_margin_share > 0) bo.zmp_margin_share = hardware->zmp_margin_share;
      if (!q.zmp_filter || !ladder) bo.amplitude_ladder = false;
      if (!q.zmp_filter) bo.passes = 0;  // measure only
      zmp = balance_filter(model, t, bo, track);
      if (!ladder) zmp.amplitude = kept.amplitude, zmp.mean_amplitude = kept.mean_amplitude, zmp.gain = kept.gain;
    }
    t.tau_ff = feedforward_torques(model, t);
    return Balanced{std::move(t), zmp};
  };
  JointTrajectory shaped = f.trajectory;
  Balanced balanced = balance(shaped);
  ladder = false, kept = balanced.zmp;
  // With the balance filter off the dance is checked as it is: a torque
  // limit would balance it in the filter's place (docs/method.md s.7).
  std::vector<double> torque_gain, arms_and_head_gain;  // the torque limit's, per frame (empty: not limited)
  if (hardware && q.zmp_filter) {
    const Balanced unlimited = balanced;
    const ArmsAndHead arms_and_head = arms_and_head_apart(model.morphology, track != nullptr);
    if (!kept.gain.empty()) scale_amplitude(model.m, shaped, kept.gain, track, &arms_and_head);
    const TorqueLimitResult torque =
        limit_torque(model.m, *hardware, shaped, balance, balanced, track, arms_and_head.qpos);
    if (unlimited.zmp.reached && !balanced.zmp.reached) {  // kept in torque at the cost of balance: not a trade to make
      balanced = unlimited;
      balanced.trajectory.scaled.emplace_back(
          "feed-forward torque: not limited (the limited dance missed the ZMP target)");
    } else {
      note_torque_limit(torque, balanced.trajectory);
      torque_gain = torque.gain, arms_and_head_gain = torque.arms_and_head_gain;
    }
  }
  f.trajectory = std::move(balanced.trajectory), f.zmp = balanced.zmp;
  note_amplitude_kept(f.zmp, torque_gain, arms_and_head_gain, f);
  f.scaled = f.trajectory.scaled;
}

// Measured on what is written (the fade, the pelvis turn, the legs'
// re-solve and the filter move joints after the velocity limit), and the
// key-poses' own figures.
void measure_written(const RobotModel& model, const std::vector<RobotKeyPose>& poses, double velocity_limit,
                     FootMode mode, const FootTrack* track, TrajectoryFile& f) {
  f.speed = speed_excess(model.morphology, f.trajectory, velocity_limit);
  note_speed_excess(f);
  if (mode != FootMode::follow) {
    f.feet = feet_off_target(model, f.trajectory, track, kFeetToleranceM);
    note_feet_off_target(f);
  }
  f.min_com_margin_mm = poses.empty() || std::isnan(poses.front().com_margin_m) ? NAN : INFINITY;  // planted only
  for (const auto& p : poses) {
    for (int j = 0; j < tga::kTga20JointCount; ++j) {
      f.residual_mean_mm[static_cast<size_t>(j)] +=
          1000 * p.residual_m[static_cast<size_t>(j)] / static_cast<double>(poses.size());
      f.residual_max_mm[static_cast<size_t>(j)] =
          std::max(f.residual_max_mm[static_cast<size_t>(j)], 1000 * p.residual_m[static_cast<size_t>(j)]);
    }
    f.min_com_margin_mm = std::fmin(f.min_com_margin_mm, 1000 * p.com_margin_m);
    f.self_contact_key_poses += p.self_contacts > 0;
    f.max_pelvis_tilt_deg = std::max(f.max_pelvis_tilt_deg, p.pelvis_tilt_rad * 180 / M_PI);
  }
}

}  // namespace

RetargetRun retarget_dance(const RetargetRequest& q) {
  RetargetRun run;
  const auto t0 = std::chrono::steady_clock::now();
  std::string robot_sha256;  // as loaded: a robot file edited during the solve is not the one named
  const ModelPtr m = load_model_with_digest(q.robot, robot_sha256);
  const std::string map_path = q.map.empty() ? map_beside(q.robot) : q.map;
  if (map_path.empty()) throw tga::InputError(q.robot, 0, "no tga_map.yaml beside the robot: give --map FILE");
  const LandmarkMap map = load_landmark_map(map_path, m.get());
  const std::optional<HardwareLimits> hardware = hardware_limits_beside(q.robot, map_path);
  const Morphology robot =
      within_margin(describe_robot(m.get(), map, q.robot), hardware ? hardware->position_margin_rad : 0);
  const RobotModel model{m.get(), robot, map};
  run.mode = q.mode;
  DanceKeys dance = dance_keys(q, robot, run);
  RetargetOptions ro;
  ro.mode = run.mode;
  if (ro.mode == FootMode::stepping) run.steps = dance_steps(model, dance.keys, beat_period(dance.beat_times));
  const auto poses = retarget_key_poses(model, dance.keys, ro, &run.steps);
  const double solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  TrajectoryFile& f = run.file;
  describe_source(q, model, robot_sha256, map_path, dance, ro.mode, f);
  // The velocity limit: the request's, within the hardware's (with its margin).
  double velocity_limit = q.velocity_limit;
  if (hardware && hardware->velocity_limit_rad_s > 0)
    velocity_limit = std::min(velocity_limit, hardware->velocity_share * hardware->velocity_limit_rad_s);
  const FootTrack track = shape_trajectory(model, poses, q, velocity_limit, run);
  const FootTrack* steps = ro.mode == FootMode::stepping ? &track : nullptr;
  balance_and_limit(model, q, hardware, ro.mode, steps, f);
  measure_written(model, poses, velocity_limit, ro.mode, steps, f);
  Configuration state(model);
  run.fidelity = dance_fidelity(state, f.trajectory, dance.keys);
  run.key_poses = static_cast<int>(poses.size());
  run.seconds_per_key_pose = solve_s / std::max<size_t>(1, poses.size());
  run.forced = dance.keys.forced;
  run.keys = std::move(dance.keys);
  return run;
}

}  // namespace retarget
