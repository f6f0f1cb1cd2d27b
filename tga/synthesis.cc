#include "tga/synthesis.h"

#include <Eigen/Geometry>
#include <cmath>

#include "tga/error.h"
#include "tga/limits.h"
#include "tga/random.h"

namespace tga {

namespace {

Vec3 unit_random(Rng& rng) {
  const double z = 2 * rng.uniform() - 1, phi = 2 * M_PI * rng.uniform();
  const double s = std::sqrt(std::max(0.0, 1 - z * z));
  return Vec3(s * std::cos(phi), s * std::sin(phi), z);
}

// A point at distance `length` from `from` inside the class sphere: uniform
// over the cap where the sphere of radius `length` around `from` meets the
// ball. Where they do not meet, the segment points at the centroid and the
// joint counts as forced.
Vec3 place_joint(const Vec3& from, double length, const ClassSphere& s, Rng& rng, bool& forced) {
  const Vec3 to_centre = s.centroid - from;
  const double d = to_centre.norm();
  if (d < 1e-12) {  // the centroid is the joint just placed: any direction reaches the ball if length <= radius
    forced = length > s.radius;
    return from + length * unit_random(rng);
  }
  const Vec3 u = to_centre / d;
  if (std::abs(length - d) > s.radius) {
    forced = true;
    return from + length * u;
  }
  forced = false;
  // Cap of angular radius alpha around u: cos(alpha) from the law of cosines.
  const double cos_alpha = std::clamp((length * length + d * d - s.radius * s.radius) / (2 * length * d), -1.0, 1.0);
  const double cos_theta = 1 - rng.uniform() * (1 - cos_alpha);  // uniform in area
  const double sin_theta = std::sqrt(std::max(0.0, 1 - cos_theta * cos_theta));
  const double phi = 2 * M_PI * rng.uniform();
  const Vec3 e1 = (std::abs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(u).normalized();
  const Vec3 e2 = u.cross(e1);
  return from + length * (cos_theta * u + sin_theta * (std::cos(phi) * e1 + std::sin(phi) * e2));
}

// Places the chain's joints after its anchor.
int draw_chain(const TgaModel& m, int cls, const std::vector<int>& chain, std::array<Vec3, kTga20JointCount>& pose,
               Rng& rng) {
  int forced = 0;
  for (size_t k = 1; k < chain.size(); ++k) {
    const int j = chain[k];
    bool f = false;
    pose[static_cast<size_t>(j)] =
        place_joint(pose[static_cast<size_t>(tga20_parent(j))], m.segment_lengths[static_cast<size_t>(j)],
                    m.joints[static_cast<size_t>(j)].classes[static_cast<size_t>(cls)], rng, f);
    forced += f;
  }
  return forced;
}

}  // namespace

Vec3 uniform_in_ball(const ClassSphere& s, Rng& rng) {
  return s.centroid + s.radius * std::cbrt(rng.uniform()) * unit_random(rng);
}

int draw_key_pose(const TgaModel& m, int cls, int max_attempts, std::array<Vec3, kTga20JointCount>& pose, Rng& rng) {
  pose[kRoot] = uniform_in_ball(m.joints[kRoot].classes[static_cast<size_t>(cls)], rng);
  int forced = 0;
  for (const auto& c : tga20_chains()) {
    const std::vector<int>& chain = c.joints;
    std::array<Vec3, kTga20JointCount> best = pose, trial = pose;
    int best_forced = 1 << 30;
    for (int a = 0; a < max_attempts && best_forced > 0; ++a) {
      const int f = draw_chain(m, cls, chain, trial, rng);
      if (f < best_forced) best_forced = f, best = trial;
    }
    for (int j : chain) pose[static_cast<size_t>(j)] = best[static_cast<size_t>(j)];
    forced += best_forced;
  }
  return forced;
}

void keep_bone_lengths(std::array<Vec3, kTga20JointCount>& pose, const std::array<double, kTga20JointCount>& lengths) {
  const std::array<Vec3, kTga20JointCount> given = pose;
  for (const auto& c : tga20_chains())
    for (size_t k = 1; k < c.joints.size(); ++k) {
      const size_t j = static_cast<size_t>(c.joints[k]), p = static_cast<size_t>(tga20_parent(c.joints[k]));
      const Vec3 bone = given[j] - given[p];
      const double n = bone.norm();
      pose[j] = pose[p] + lengths[j] * (n > 1e-12 ? Vec3(bone / n) : Vec3::UnitZ());
    }
  Vec3 mean = Vec3::Zero();
  for (const Vec3& x : pose) mean += x / kTga20JointCount;
  for (Vec3& x : pose) x -= mean;
}

TgaModel bridge_missing_classes(const TgaModel& model, int* bridged) {
  TgaModel out = model;
  int count = 0;
  const int W = model.classes();
  auto bridge = [&](JointTopology& t) {
    const JointTopology src = t;
    if (src.kept_classes() == 0) throw InputError(model.source, 0, "a joint of the model has no kept class");
    for (int m = 0; m < W; ++m) {
      if (src.classes[static_cast<size_t>(m)].present()) continue;
      int before = 1, after = 1;
      while (!src.classes[static_cast<size_t>(((m - before) % W + W) % W)].present()) ++before;
      while (!src.classes[static_cast<size_t>((m + after) % W)].present()) ++after;
      const ClassSphere& a = src.classes[static_cast<size_t>(((m - before) % W + W) % W)];
      const ClassSphere& b = src.classes[static_cast<size_t>((m + after) % W)];
      const double w = static_cast<double>(before) / (before + after);
      ClassSphere& c = t.classes[static_cast<size_t>(m)];
      c.centroid = (1 - w) * a.centroid + w * b.centroid;
      c.radius = (1 - w) * a.radius + w * b.radius;
      ++count;
    }
  };
  for (auto& j : out.joints) bridge(j);
  bridge(out.centroid_track);
  if (bridged) *bridged = count;
  return out;
}

KeyPoses synthesize_key_poses(const TgaModel& model_in, const MetricGrid& grid, const SynthesisOptions& opt) {
  if (grid.beats_per_bar != model_in.beats_per_bar || grid.resolution != model_in.resolution)
    throw InputError(model_in.source, 0, "the target grid's bar and resolution differ from the model's");
  if (grid.cycles == 0) throw InputError(model_in.source, 0, "the target grid has no complete cycle");
  KeyPoses k;
  k.seed = opt.seed;
  const TgaModel m = bridge_missing_classes(model_in, &k.bridged_classes);
  const int W = m.classes();
  Rng rng(opt.seed);
  const size_t n = grid.times.size() + 1;
  k.times = grid.times;
  k.times.push_back(grid.beat_times.back());  // the closing downbeat, class 0 again
  k.poses.resize(n);
  k.centroid.resize(n);
  k.forced_per_cycle.assign(static_cast<size_t>(grid.cycles) + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    const int cls = i + 1 < n ? grid.metric_class[i] : 0;
    const size_t cycle = i / static_cast<size_t>(W);
    auto& pose = k.poses[i];
    if (opt.variability) {
      const int f = draw_key_pose(m, cls, opt.max_attempts, pose, rng);
      k.forced_per_cycle[cycle] += f;
      k.forced += f;
      k.centroid[i] = uniform_in_ball(m.centroid_track.classes[static_cast<size_t>(cls)], rng);
    } else {
      for (int j = 0; j < kTga20JointCount; ++j)
        pose[static_cast<size_t>(j)] = m.joints[static_cast<size_t>(j)].classes[static_cast<size_t>(cls)].centroid;
      if (opt.bones == BoneLengths::kept) keep_bone_lengths(pose, m.segment_lengths);
      k.centroid[i] = m.centroid_track.classes[static_cast<size_t>(cls)].centroid;
    }
  }
  return k;
}

Recording interpolate_key_poses(const KeyPoses& k, const TgaModel& model, double rate_hz) {
  const Eigen::Index n = static_cast<Eigen::Index>(k.times.size());
  Eigen::MatrixXd values(n, 3 * kTga20JointCount);
  const Vec3 lift(0, 0, model.centroid_height);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int j = 0; j < kTga20JointCount; ++j)
      values.block<1, 3>(i, 3 * j) =
          (k.poses[static_cast<size_t>(i)][static_cast<size_t>(j)] + k.centroid[static_cast<size_t>(i)] + lift)
              .transpose();
  const NaturalCubicSpline spline(k.times, values);
  Recording out;
  for (int j = 0; j < kTga20JointCount; ++j) out.joint_names.emplace_back(tga20_name(j));
  out.frame_rate_hz = rate_hz;
  out.source.path = "synthesized from " + model.source;
  out.source.format = "synthesis";
  out.source.frame_rate_hz = rate_hz;
  out.source.start_time_s = k.times.front();
  out.source.units = "m";
  out.source.mapping = "tga20";
  const int frames = static_cast<int>(std::floor((k.times.back() - k.times.front()) * rate_hz + 1e-9)) + 1;
  std::vector<double> t(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) t[static_cast<size_t>(f)] = k.times.front() + f / rate_hz;
  const Eigen::MatrixXd s = spline.sample(t);
  out.positions.resize(static_cast<size_t>(frames) * kTga20JointCount);
  out.source.frames = frames;
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < kTga20JointCount; ++j) out.at(f, j) = s.block<1, 3>(f, 3 * j).transpose();
  return out;
}

BeatList beats_for_cycles(double bpm, int beats_per_bar, int cycles) {
  BeatList b;
  b.source = std::to_string(cycles) + " cycles at " + std::to_string(bpm) + " BPM";
  // Bounded before any allocation: the cycles, and the motion they imply at 100 Hz (docs/formats.md Limits).
  limits::require_bpm(bpm, b.source, 0, "tempo");
  limits::require_count(cycles, limits::kMaxCycles, b.source, 0, "cycles", "cycle limit");
  limits::require_motion_work(cycles * beats_per_bar * 60.0 / bpm, 100, kTga20JointCount, b.source, "cycles");
  for (int i = 0; i <= cycles * beats_per_bar; ++i) b.times.push_back(i * 60.0 / bpm);
  return b;
}

}  // namespace tga
