// Synthesis of a choreography (docs/method.md s.5a): the dance's units on
// a target metric grid, continued by a seeded walk or held, joins blended.
#include <algorithm>
#include <cmath>

#include "tga/choreography.h"
#include "tga/error.h"

namespace tga {

namespace {

Eigen::Matrix3d turn_about_z(double rad) { return Eigen::AngleAxisd(rad, Vec3::UnitZ()).toRotationMatrix(); }

// A unit's spheres as a TGA model with W + 1 classes, for draw_key_pose.
TgaModel unit_model(const ChoreographyModel& m, const MovementUnit& u) {
  TgaModel t;
  t.beats_per_bar = m.beats_per_bar, t.resolution = m.resolution;
  t.segment_lengths = m.segment_lengths;
  t.joints = u.joints;
  t.centroid_track = u.centroid_track;
  return t;
}

// A bar's W + 1 key-poses and centroid track in the dance's frame
// (centroid-relative poses, centroid about the standing height).
struct BarKeys {
  std::vector<Pose> poses;
  std::vector<Vec3> centroid;
};

BarKeys bar_keys(const ChoreographyModel& m, const std::vector<TgaModel>& units, const PlannedBar& p, const ChoreographySynthesisOptions& opt,
                 Rng& rng, int& forced) {
  const TgaModel& u = units[static_cast<size_t>(p.bar.unit)];
  const int n = m.classes() + 1;
  const Eigen::Matrix3d turn = turn_about_z(p.bar.heading_rad);
  const Vec3 base = p.bar.mean_centroid - Vec3(0, 0, m.centroid_height);
  BarKeys k;
  for (int c = 0; c < n; ++c) {
    const int cls = p.held ? n - 1 : c;
    Pose pose;
    Vec3 centroid;
    if (opt.variability) {
      forced += draw_key_pose(u, cls, opt.max_attempts, pose, rng);
      centroid = uniform_in_ball(u.centroid_track.classes[static_cast<size_t>(cls)], rng);
    } else {
      for (int j = 0; j < kTga20JointCount; ++j) pose[static_cast<size_t>(j)] = u.joints[static_cast<size_t>(j)].classes[static_cast<size_t>(cls)].centroid;
      centroid = u.centroid_track.classes[static_cast<size_t>(cls)].centroid;
    }
    for (Vec3& x : pose) x = turn * x;
    k.poses.push_back(pose);
    k.centroid.push_back(base + turn * centroid);
  }
  return k;
}

// Joins: the gap between a bar's own closing pose and the next bar's
// downbeat is spread linearly over the bar, so no joint jumps.
void blend_join(BarKeys& bar, const BarKeys& next) {
  const size_t n = bar.poses.size();
  Pose gap;
  for (int j = 0; j < kTga20JointCount; ++j) gap[static_cast<size_t>(j)] = next.poses[0][static_cast<size_t>(j)] - bar.poses[n - 1][static_cast<size_t>(j)];
  const Vec3 centroid_gap = next.centroid[0] - bar.centroid[n - 1];
  for (size_t c = 1; c < n; ++c) {
    const double w = static_cast<double>(c) / static_cast<double>(n - 1);
    for (int j = 0; j < kTga20JointCount; ++j) bar.poses[c][static_cast<size_t>(j)] += w * gap[static_cast<size_t>(j)];
    bar.centroid[c] += w * centroid_gap;
  }
}

}  // namespace

std::vector<PlannedBar> plan_choreography(const ChoreographyModel& m, int bars, const ChoreographySynthesisOptions& opt) {
  if (opt.dance < 0 || static_cast<size_t>(opt.dance) >= m.dances.size() || m.dances[static_cast<size_t>(opt.dance)].bars.empty())
    throw InputError(m.style, 0, "the model has no dance " + std::to_string(opt.dance));
  const Dance& dance = m.dances[static_cast<size_t>(opt.dance)];
  Rng rng(opt.seed);
  std::vector<PlannedBar> plan;
  for (int i = 0; i < bars; ++i) {
    if (static_cast<size_t>(i) < dance.bars.size()) {
      plan.push_back({dance.bars[static_cast<size_t>(i)], false, false});
      continue;
    }
    const PlannedBar& prev = plan.back();
    if (opt.continuation == Continuation::stop || prev.held) {
      plan.push_back({prev.bar, true, false});
      continue;
    }
    const MovementUnit& u = m.units[static_cast<size_t>(prev.bar.unit)];
    DanceBar next;
    // A unit never followed by another (it closed the recording) hands on to the dance's first.
    next.unit = u.successors.empty() ? dance.bars[0].unit
                                     : u.successors[static_cast<size_t>(rng.uniform() * static_cast<double>(u.successors.size()))];
    next.heading_rad = prev.bar.heading_rad + u.turn_rad;
    next.mean_centroid = prev.bar.mean_centroid + turn_about_z(prev.bar.heading_rad) * u.travel;
    plan.push_back({next, false, true});
  }
  return plan;
}

KeyPoses synthesize_choreography(const ChoreographyModel& m, const MetricGrid& grid, const ChoreographySynthesisOptions& opt, int* walked_bars) {
  const std::string src = m.style;
  if (grid.beats_per_bar != m.beats_per_bar || grid.resolution != m.resolution)
    throw InputError(src, 0, "the target grid's bar and resolution differ from the choreography's");
  if (grid.cycles == 0) throw InputError(src, 0, "the target grid has no complete bar");
  const std::vector<PlannedBar> plan = plan_choreography(m, grid.cycles, opt);
  if (walked_bars) *walked_bars = static_cast<int>(std::count_if(plan.begin(), plan.end(), [](const PlannedBar& p) { return p.walked; }));
  Rng rng(opt.seed ^ 0x9e3779b97f4a7c15ULL);  // the draws' own stream: the plan does not shift them
  std::vector<TgaModel> units;
  for (const MovementUnit& u : m.units) units.push_back(unit_model(m, u));
  KeyPoses k;
  k.seed = opt.seed;
  k.forced_per_cycle.assign(static_cast<size_t>(grid.cycles) + 1, 0);
  std::vector<BarKeys> bars;
  for (size_t b = 0; b < plan.size(); ++b) bars.push_back(bar_keys(m, units, plan[b], opt, rng, k.forced_per_cycle[b]));
  for (size_t b = 0; b + 1 < bars.size(); ++b) blend_join(bars[b], bars[b + 1]);
  const size_t W = static_cast<size_t>(m.classes());
  for (size_t b = 0; b < bars.size(); ++b)
    for (size_t c = 0; c < W + (b + 1 == bars.size() ? 1 : 0); ++c) {
      k.poses.push_back(bars[b].poses[c]);
      k.centroid.push_back(bars[b].centroid[c]);
    }
  for (auto& pose : k.poses) keep_bone_lengths(pose, m.segment_lengths);
  k.times = grid.times;
  k.times.push_back(grid.beat_times.back());
  for (int f : k.forced_per_cycle) k.forced += f;
  return k;
}

TgaModel cycle_view(const ChoreographyModel& m) {
  TgaModel t;
  t.style = m.style;
  t.beats_per_bar = m.beats_per_bar, t.resolution = m.resolution;
  t.source_bpm = m.source_bpm, t.cycles = m.bars(), t.centroid_height = m.centroid_height;
  t.source = m.dances.empty() ? m.style : m.dances[0].source;
  t.segment_lengths = m.segment_lengths;
  const MovementUnit& u = m.units.at(0);
  for (int j = 0; j < kTga20JointCount; ++j) {
    t.joints[static_cast<size_t>(j)] = u.joints[static_cast<size_t>(j)];
    t.joints[static_cast<size_t>(j)].classes.resize(static_cast<size_t>(m.classes()));
  }
  t.centroid_track = u.centroid_track;
  t.centroid_track.classes.resize(static_cast<size_t>(m.classes()));
  return t;
}

}  // namespace tga
