#include "tga/choreography.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tga/error.h"

namespace tga {

namespace {

Eigen::Matrix3d turn_about_z(double rad) { return Eigen::AngleAxisd(rad, Vec3::UnitZ()).toRotationMatrix(); }

double wrap_angle(double a) { return std::remainder(a, 2 * M_PI); }

// Facing from the hips: with the body facing f, left - right = z x f.
Vec3 hips_left(const std::vector<Vec3>& pose) { return pose[kLeftHip] - pose[kRightHip]; }

// One bar's W + 1 key-poses at the given instants (the closing downbeat last).
ScoreBar score_bar(const Recording& rec, const std::vector<double>& times) {
  ScoreBar bar;
  bar.start_s = times.front(), bar.end_s = times.back();
  std::vector<std::vector<Vec3>> raw(times.size());
  Vec3 left = Vec3::Zero();
  for (size_t k = 0; k < times.size(); ++k) {
    positions_at(rec, times[k], raw[k]);
    left += hips_left(raw[k]);
  }
  const Vec3 facing = left.cross(Vec3::UnitZ());
  bar.heading_rad = std::atan2(facing.y(), facing.x());
  const Eigen::Matrix3d back = turn_about_z(-bar.heading_rad);
  std::vector<Vec3> centroid(times.size(), Vec3::Zero());
  for (size_t k = 0; k < times.size(); ++k) {
    for (const Vec3& p : raw[k]) centroid[k] += p / kTga20JointCount;
    if (k + 1 < times.size()) bar.mean_centroid += centroid[k] / static_cast<double>(times.size() - 1);
  }
  bar.poses.resize(times.size());
  for (size_t k = 0; k < times.size(); ++k) {
    for (int j = 0; j < kTga20JointCount; ++j) bar.poses[k][static_cast<size_t>(j)] = back * (raw[k][static_cast<size_t>(j)] - centroid[k]);
    bar.centroid.push_back(back * (centroid[k] - bar.mean_centroid));
  }
  return bar;
}

// The class spheres of one joint over a unit's occurrences: LDA within the
// unit (paper 2.2); a class LDA empties keeps all its points, since a
// unit's classes cannot be bridged from a cycle's neighbours.
JointTopology unit_topology(const std::vector<Vec3>& points, const std::vector<int>& labels, int classes) {
  JointTopology t = summarise_classes(points, labels, classes);
  for (int m = 0; m < classes; ++m) {
    ClassSphere& c = t.classes[static_cast<size_t>(m)];
    if (c.present()) continue;
    std::vector<Vec3> own;
    for (size_t i = 0; i < points.size(); ++i)
      if (labels[i] == m) own.push_back(points[i]);
    for (const Vec3& x : own) c.centroid += x / static_cast<double>(own.size());
    for (const Vec3& x : own) c.radius += (x - c.centroid).norm() / static_cast<double>(own.size());
    c.kept = c.points;
  }
  return t;
}

// A unit seen once has no spread across occurrences: its radius is the
// local variability, how far the joint moves in a quarter of a grid step
// (half the central difference over two steps), the displacement a timing
// jitter of that size would make.
void local_variability_radii(JointTopology& t) {
  const size_t n = t.classes.size();
  for (size_t m = 0; m < n; ++m) {
    const size_t a = m == 0 ? 0 : m - 1, b = m + 1 == n ? m : m + 1;
    t.classes[m].radius = (t.classes[b].centroid - t.classes[a].centroid).norm() / (4.0 * static_cast<double>(b - a));
  }
}

struct BarRef {
  const Score* score;
  size_t bar;
};

MovementUnit summarise_unit(const std::vector<BarRef>& occurrences, int classes) {
  MovementUnit u;
  u.occurrences = static_cast<int>(occurrences.size());
  std::vector<int> labels;
  std::array<std::vector<Vec3>, kTga20JointCount> joints;
  std::vector<Vec3> centroid;
  int moves = 0;
  for (const BarRef& o : occurrences) {
    const ScoreBar& b = o.score->bars[o.bar];
    for (int m = 0; m < classes; ++m) {
      labels.push_back(m);
      for (int j = 0; j < kTga20JointCount; ++j) joints[static_cast<size_t>(j)].push_back(b.poses[static_cast<size_t>(m)][static_cast<size_t>(j)]);
      centroid.push_back(b.centroid[static_cast<size_t>(m)]);
    }
    if (o.bar + 1 < o.score->bars.size()) {
      const ScoreBar& next = o.score->bars[o.bar + 1];
      u.turn_rad += wrap_angle(next.heading_rad - b.heading_rad);
      u.travel += turn_about_z(-b.heading_rad) * (next.mean_centroid - b.mean_centroid);
      ++moves;
    }
  }
  if (moves > 0) u.turn_rad /= moves, u.travel /= moves;
  for (int j = 0; j < kTga20JointCount; ++j) u.joints[static_cast<size_t>(j)] = unit_topology(joints[static_cast<size_t>(j)], labels, classes);
  u.centroid_track = unit_topology(centroid, labels, classes);
  if (u.occurrences == 1) {
    for (auto& t : u.joints) local_variability_radii(t);
    local_variability_radii(u.centroid_track);
  }
  return u;
}

// The unit's key-poses (class centroids), W + 1 of them.
std::vector<Pose> unit_poses(const MovementUnit& u) {
  std::vector<Pose> p(u.joints[0].classes.size());
  for (size_t m = 0; m < p.size(); ++m)
    for (int j = 0; j < kTga20JointCount; ++j) p[m][static_cast<size_t>(j)] = u.joints[static_cast<size_t>(j)].classes[m].centroid;
  return p;
}

// The RMS joint distance of two key-pose lists; INFINITY as soon as it
// must exceed `bound`.
double pose_distance(const std::vector<Pose>& a, const std::vector<Pose>& b, double bound = INFINITY) {
  const double n = static_cast<double>(a.size() * kTga20JointCount), limit = bound * bound * n;
  double s = 0;
  for (size_t m = 0; m < a.size(); ++m) {
    for (int j = 0; j < kTga20JointCount; ++j) s += (a[m][static_cast<size_t>(j)] - b[m][static_cast<size_t>(j)]).squaredNorm();
    if (s > limit) return INFINITY;
  }
  return std::sqrt(s / n);
}

// The mean of a bar's key-poses: the RMS distance of two means is a lower
// bound of the bars' distance (a mean of squares is at least the square of
// the mean), so most units are ruled out at 1/(W+1) of the cost.
Pose mean_pose(const std::vector<Pose>& poses) {
  Pose m;
  m.fill(Vec3::Zero());
  for (const Pose& p : poses)
    for (int j = 0; j < kTga20JointCount; ++j) m[static_cast<size_t>(j)] += p[static_cast<size_t>(j)] / static_cast<double>(poses.size());
  return m;
}

// Eq. 7 over paired pose lists: every (joint, axis) channel centred on its
// own mean, one correlation over all.
double pose_correlation(const std::vector<Pose>& a, const std::vector<Pose>& b) {
  if (a.empty()) return 0;
  double sab = 0, saa = 0, sbb = 0;
  for (int j = 0; j < kTga20JointCount; ++j) {
    Vec3 ma = Vec3::Zero(), mb = Vec3::Zero();
    for (size_t i = 0; i < a.size(); ++i) ma += a[i][static_cast<size_t>(j)], mb += b[i][static_cast<size_t>(j)];
    ma /= static_cast<double>(a.size()), mb /= static_cast<double>(a.size());
    for (size_t i = 0; i < a.size(); ++i) {
      const Vec3 da = a[i][static_cast<size_t>(j)] - ma, db = b[i][static_cast<size_t>(j)] - mb;
      sab += da.dot(db), saa += da.squaredNorm(), sbb += db.squaredNorm();
    }
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0;
}

}  // namespace

Score make_score(const Recording& rec, const MetricGrid& grid) {
  check_grid_inside(rec, grid, grid.beat_times.empty() ? 0 : grid.beat_times.back(), "the choreography analysis");
  Score s;
  s.beats_per_bar = grid.beats_per_bar, s.resolution = grid.resolution, s.bpm = grid.mean_bpm(), s.source = rec.source.path;
  const auto lengths = tga20_segment_lengths(rec);
  for (int j = 1; j < kTga20JointCount; ++j) s.segment_lengths[static_cast<size_t>(j)] = lengths[static_cast<size_t>(j)].mean;
  const size_t W = static_cast<size_t>(grid.classes());
  for (size_t c = 0; c < static_cast<size_t>(grid.cycles); ++c) {
    std::vector<double> times(grid.times.begin() + static_cast<long>(c * W), grid.times.begin() + static_cast<long>((c + 1) * W));
    times.push_back(grid.beat_times[(c + 1) * static_cast<size_t>(grid.beats_per_bar)]);
    s.bars.push_back(score_bar(rec, times));
    s.centroid_height += s.bars.back().mean_centroid.z() / grid.cycles;
  }
  return s;
}

double bar_distance(const ScoreBar& a, const ScoreBar& b) { return pose_distance(a.poses, b.poses); }

double join_distance(const std::vector<const Score*>& scores) {
  Pose mean{};
  mean.fill(Vec3::Zero());
  size_t n = 0;
  for (const Score* s : scores)
    for (const ScoreBar& b : s->bars)
      for (const Pose& p : b.poses) {
        for (int j = 0; j < kTga20JointCount; ++j) mean[static_cast<size_t>(j)] += p[static_cast<size_t>(j)];
        ++n;
      }
  if (n == 0) return 0;
  for (Vec3& m : mean) m /= static_cast<double>(n);
  double var = 0;
  for (const Score* s : scores)
    for (const ScoreBar& b : s->bars)
      for (const Pose& p : b.poses)
        for (int j = 0; j < kTga20JointCount; ++j) var += (p[static_cast<size_t>(j)] - mean[static_cast<size_t>(j)]).squaredNorm();
  return kJoinShare * std::sqrt(var / static_cast<double>(n * kTga20JointCount));
}

int ChoreographyModel::bars() const {
  int n = 0;
  for (const Dance& d : dances) n += static_cast<int>(d.bars.size());
  return n;
}

int ChoreographyModel::numbers_stored() const {
  return static_cast<int>(units.size()) * ((kTga20JointCount + 1) * (classes() + 1) * 4 + 5) + 5 * bars();
}

ChoreographyModel analyse_choreography(const std::vector<Score>& scores, const std::string& style, double join_m) {
  if (scores.empty()) throw InputError(style, 0, "no recording to analyse");
  ChoreographyModel model;
  model.style = style;
  model.beats_per_bar = scores[0].beats_per_bar, model.resolution = scores[0].resolution;
  std::vector<const Score*> all;
  for (const Score& s : scores) {
    if (s.beats_per_bar != model.beats_per_bar || s.resolution != model.resolution)
      throw InputError(s.source, 0, "its bar or resolution differs from the first recording's");
    all.push_back(&s);
  }
  model.join_distance_m = join_m > 0 ? join_m : join_distance(all);
  std::vector<std::vector<BarRef>> members;
  std::vector<Pose> exemplar_means;
  std::vector<std::vector<int>> unit_of(scores.size());
  double frames = 0;
  for (size_t si = 0; si < scores.size(); ++si) {
    const Score& s = scores[si];
    const double weight = static_cast<double>(s.bars.size());
    frames += weight;
    model.source_bpm += s.bpm * weight, model.centroid_height += s.centroid_height * weight;
    for (int j = 0; j < kTga20JointCount; ++j) model.segment_lengths[static_cast<size_t>(j)] += s.segment_lengths[static_cast<size_t>(j)] * weight;
    for (size_t b = 0; b < s.bars.size(); ++b) {
      int best = -1;
      double best_d = model.join_distance_m;
      const Pose mean = mean_pose(s.bars[b].poses);
      for (size_t u = 0; u < members.size(); ++u) {
        if (pose_distance({mean}, {exemplar_means[u]}, best_d) > best_d) continue;
        const double d = pose_distance(s.bars[b].poses, members[u][0].score->bars[members[u][0].bar].poses, best_d);
        if (d <= best_d) best_d = d, best = static_cast<int>(u);
      }
      if (best < 0) best = static_cast<int>(members.size()), members.emplace_back(), exemplar_means.push_back(mean);
      members[static_cast<size_t>(best)].push_back({&s, b});
      unit_of[si].push_back(best);
    }
  }
  model.source_bpm /= frames, model.centroid_height /= frames;
  for (double& l : model.segment_lengths) l /= frames;
  for (const auto& m : members) model.units.push_back(summarise_unit(m, model.classes() + 1));
  for (size_t si = 0; si < scores.size(); ++si) {
    Dance d;
    d.source = scores[si].source;
    for (size_t b = 0; b < scores[si].bars.size(); ++b) {
      const ScoreBar& sb = scores[si].bars[b];
      d.bars.push_back({unit_of[si][b], sb.heading_rad, sb.mean_centroid});
      if (b + 1 < scores[si].bars.size()) model.units[static_cast<size_t>(unit_of[si][b])].successors.push_back(unit_of[si][b + 1]);
    }
    model.dances.push_back(std::move(d));
  }
  return model;
}

VocabularyFit explain_bars(const ChoreographyModel& vocab, const Score& other) {
  if (other.beats_per_bar != vocab.beats_per_bar || other.resolution != vocab.resolution)
    throw InputError(other.source, 0, "its bar or resolution differs from the vocabulary's");
  std::vector<std::vector<Pose>> exemplars;
  for (const MovementUnit& u : vocab.units) exemplars.push_back(unit_poses(u));
  VocabularyFit fit;
  std::vector<Pose> bars, units;
  for (const ScoreBar& b : other.bars) {
    int best = 0;
    double best_d = INFINITY;
    for (size_t u = 0; u < exemplars.size(); ++u) {
      const double d = pose_distance(b.poses, exemplars[u]);
      if (d < best_d) best_d = d, best = static_cast<int>(u);
    }
    fit.unit.push_back(best), fit.distance_m.push_back(best_d);
    if (best_d > vocab.join_distance_m) continue;
    ++fit.matched;
    bars.insert(bars.end(), b.poses.begin(), b.poses.end());
    units.insert(units.end(), exemplars[static_cast<size_t>(best)].begin(), exemplars[static_cast<size_t>(best)].end());
  }
  fit.matched_r = pose_correlation(bars, units);
  return fit;
}

// ---- Which model fits.

std::string_view dance_model_kind_name(DanceModelKind kind) { return kind == DanceModelKind::cycle ? "cycle" : "choreography"; }

namespace {

// The score's key-poses in the recording's frame (heading turned back), W per bar.
std::vector<Pose> score_poses(const Score& s) {
  std::vector<Pose> out;
  for (const ScoreBar& b : s.bars) {
    const Eigen::Matrix3d turn = turn_about_z(b.heading_rad);
    for (int m = 0; m < s.classes(); ++m) {
      Pose p;
      for (int j = 0; j < kTga20JointCount; ++j) p[static_cast<size_t>(j)] = turn * b.poses[static_cast<size_t>(m)][static_cast<size_t>(j)];
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace

ModelEvidence decide_model(const Score& s, const TgaModel& cycle, const ChoreographyModel& choreo) {
  ModelEvidence e;
  e.bars = static_cast<int>(s.bars.size()), e.units = static_cast<int>(choreo.units.size());
  for (const Dance& d : choreo.dances)  // several recordings: the units this one dances
    if (d.source == s.source && choreo.dances.size() > 1) {
      std::vector<int> used;
      for (const DanceBar& b : d.bars) used.push_back(b.unit);
      std::sort(used.begin(), used.end());
      e.units = static_cast<int>(std::unique(used.begin(), used.end()) - used.begin());
    }
  const std::vector<Pose> poses = score_poses(s);
  const size_t W = static_cast<size_t>(s.classes());
  e.self_similarity_r = -1;
  for (int p = 1; p <= 4 && static_cast<size_t>(p + 1) <= s.bars.size(); ++p) {
    const size_t lag = static_cast<size_t>(p) * W;
    const std::vector<Pose> a(poses.begin(), poses.end() - static_cast<long>(lag)), b(poses.begin() + static_cast<long>(lag), poses.end());
    const double r = pose_correlation(a, b);
    if (r > e.self_similarity_r) e.self_similarity_r = r, e.period_bars = p;
  }
  int points = 0, kept = 0, empty = 0, classes = 0;
  for (const auto& j : cycle.joints)
    for (const auto& c : j.classes) points += c.points, kept += c.kept, empty += !c.present(), ++classes;
  e.lda_kept_share = points ? static_cast<double>(kept) / points : 0;
  e.chance_share = 1.0 / static_cast<double>(cycle.classes());
  e.empty_class_share = classes ? static_cast<double>(empty) / classes : 0;
  const TgaModel bridged = bridge_missing_classes(cycle);
  std::vector<Pose> centroids;
  for (size_t i = 0; i < poses.size(); ++i) {
    Pose p;
    for (int j = 0; j < kTga20JointCount; ++j) p[static_cast<size_t>(j)] = bridged.joints[static_cast<size_t>(j)].classes[i % W].centroid;
    centroids.push_back(p);
  }
  e.cycle_r = pose_correlation(centroids, poses);
  const bool cyclic = e.self_similarity_r >= kCyclicSelfSimilarity && e.lda_kept_share >= kCyclicKeptOverChance * e.chance_share;
  e.kind = cyclic ? DanceModelKind::cycle : DanceModelKind::choreography;
  return e;
}

std::string ModelEvidence::line() const {
  char buf[400];
  const char* head = kind == DanceModelKind::cycle ? "cyclic: the TGA cycle model fits" : "a choreography";
  if (kind == DanceModelKind::cycle)
    std::snprintf(buf, sizeof buf, "%s (cycle model r %.2f; r %.2f one period of %d bar%s later; LDA keeps %.2fx chance; %.0f %% classes empty)",
                  head, cycle_r, self_similarity_r, period_bars, period_bars > 1 ? "s" : "", lda_kept_share / chance_share, 100 * empty_class_share);
  else
    std::snprintf(buf, sizeof buf, "%s: %d bars, %d units; cycle model r would be %.2f (r %.2f at its best period of %d bar%s; LDA keeps %.2fx chance; "
                  "%.0f %% classes empty)", head, bars, units, cycle_r, self_similarity_r, period_bars, period_bars > 1 ? "s" : "",
                  lda_kept_share / chance_share, 100 * empty_class_share);
  return buf;
}

}  // namespace tga
