#include "tga/choreography.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <optional>
#include <stdexcept>

#include "tga/error.h"
#include "tga/limits.h"
#include "tga/model_text.h"
#include "tga/unit_index.h"
#include "tga/yaml_util.h"

namespace tga {

namespace {

Eigen::Matrix3d turn_about_z(double rad) { return Eigen::AngleAxisd(rad, Vec3::UnitZ()).toRotationMatrix(); }

double wrap_angle(double a) { return std::remainder(a, 2 * M_PI); }

// Facing from the hips: with the body facing f, left - right = z x f.
Vec3 hips_left(const std::vector<Vec3>& pose) { return pose[kLeftHip] - pose[kRightHip]; }

// A bar's (or half-bar's) key-poses from the raw poses [begin, end] at
// the given instants (the closing downbeat last): its heading from the
// hips, poses centroid-relative and turned by -heading.
ScoreBar score_segment(const std::vector<std::vector<Vec3>>& raw, const std::vector<double>& times, size_t begin,
                       size_t end) {
  ScoreBar bar;
  bar.start_s = times[begin], bar.end_s = times[end];
  Vec3 left = Vec3::Zero();
  for (size_t k = begin; k <= end; ++k) left += hips_left(raw[k]);
  const Vec3 facing = left.cross(Vec3::UnitZ());
  bar.heading_rad = std::atan2(facing.y(), facing.x());
  const Eigen::Matrix3d back = turn_about_z(-bar.heading_rad);
  const size_t n = end - begin + 1;
  std::vector<Vec3> centroid(n, Vec3::Zero());
  for (size_t k = 0; k < n; ++k) {
    for (const Vec3& p : raw[begin + k]) centroid[k] += p / kTga20JointCount;
    if (k + 1 < n) bar.mean_centroid += centroid[k] / static_cast<double>(n - 1);
  }
  bar.poses.resize(n);
  bar.centroid.reserve(n);
  for (size_t k = 0; k < n; ++k) {
    for (int j = 0; j < kTga20JointCount; ++j)
      bar.poses[k][static_cast<size_t>(j)] = back * (raw[begin + k][static_cast<size_t>(j)] - centroid[k]);
    bar.centroid.push_back(back * (centroid[k] - bar.mean_centroid));
  }
  return bar;
}

// One bar's W + 1 key-poses at the given instants, and its halves where
// the meter splits.
ScoreBar score_bar(const Recording& rec, const std::vector<double>& times, bool split) {
  std::vector<std::vector<Vec3>> raw(times.size());
  for (size_t k = 0; k < times.size(); ++k) positions_at(rec, times[k], raw[k]);
  const size_t last = times.size() - 1, mid = last / 2;
  ScoreBar bar = score_segment(raw, times, 0, last);
  if (split) bar.halves = {score_segment(raw, times, 0, mid), score_segment(raw, times, mid, last)};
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

// Local speed of a joint at class m of a unit with n classes (m per
// beat): the central difference of the class centroids (one-sided at the
// ends) over its span in beats.
double local_speed(const JointTopology& t, size_t n, size_t m, int resolution) {
  const size_t a = m == 0 ? 0 : m - 1, b = m + 1 == n ? m : m + 1;
  return (t.classes[b].centroid - t.classes[a].centroid).norm() * resolution / static_cast<double>(b - a);
}

// A unit seen once has no spread across occurrences: its radius is its
// local variability, kLocalVariabilityBeats times the local speed (choreography.h).
void local_variability_radii(MovementUnit& u, int resolution) {
  const size_t n = static_cast<size_t>(u.key_poses(resolution));
  auto radii = [&](JointTopology& t) {
    std::vector<double> r(n);
    for (size_t m = 0; m < n; ++m) r[m] = kLocalVariabilityBeats * local_speed(t, n, m, resolution);
    for (size_t m = 0; m < n; ++m) t.classes[m].radius = r[m];
  };
  for (auto& t : u.joints) radii(t);
  radii(u.centroid_track);
}

// A unit's spheres from its occurrences (bars or half-bars, `key_poses`
// each); turn, travel and successors come from the dances.
MovementUnit summarise_unit(const std::vector<const ScoreBar*>& occurrences, int beats, int key_poses) {
  MovementUnit u;
  u.occurrences = static_cast<int>(occurrences.size());
  u.beats = beats;
  std::vector<int> labels;
  std::array<std::vector<Vec3>, kTga20JointCount> joints;
  std::vector<Vec3> centroid;
  for (const ScoreBar* b : occurrences)
    for (int m = 0; m < key_poses; ++m) {
      labels.push_back(m);
      for (int j = 0; j < kTga20JointCount; ++j)
        joints[static_cast<size_t>(j)].push_back(b->poses[static_cast<size_t>(m)][static_cast<size_t>(j)]);
      centroid.push_back(b->centroid[static_cast<size_t>(m)]);
    }
  for (int j = 0; j < kTga20JointCount; ++j)
    u.joints[static_cast<size_t>(j)] = unit_topology(joints[static_cast<size_t>(j)], labels, key_poses);
  u.centroid_track = unit_topology(centroid, labels, key_poses);
  return u;
}

// Every unit holds W + 1 classes in memory (choreography.h): a half-bar
// unit's closing class repeated.
void pad_classes(MovementUnit& u, int classes) {
  auto pad = [&](JointTopology& t) { t.classes.resize(static_cast<size_t>(classes), t.classes.back()); };
  for (auto& t : u.joints) pad(t);
  pad(u.centroid_track);
}

// The unit's key-poses (class centroids), its own count of them.
std::vector<Pose> unit_poses(const MovementUnit& u, int resolution) {
  std::vector<Pose> p(static_cast<size_t>(u.key_poses(resolution)));
  for (size_t m = 0; m < p.size(); ++m)
    for (int j = 0; j < kTga20JointCount; ++j)
      p[m][static_cast<size_t>(j)] = u.joints[static_cast<size_t>(j)].classes[m].centroid;
  return p;
}

// The RMS joint distance of two key-pose lists; INFINITY as soon as it
// must exceed `bound`.
double pose_distance(const std::vector<Pose>& a, const std::vector<Pose>& b, double bound = INFINITY) {
  const double n = static_cast<double>(a.size() * kTga20JointCount), limit = bound * bound * n;
  double s = 0;
  for (size_t m = 0; m < a.size(); ++m) {
    for (int j = 0; j < kTga20JointCount; ++j)
      s += (a[m][static_cast<size_t>(j)] - b[m][static_cast<size_t>(j)]).squaredNorm();
    if (s > limit) return INFINITY;
  }
  return std::sqrt(s / n);
}

// The RMS joint distance of two poses.
double pose_rms(const Pose& a, const Pose& b) {
  double s = 0;
  for (int j = 0; j < kTga20JointCount; ++j) s += (a[static_cast<size_t>(j)] - b[static_cast<size_t>(j)]).squaredNorm();
  return std::sqrt(s / kTga20JointCount);
}

// The mean of a bar's key-poses: the RMS distance of two means is a lower
// bound of the bars' distance (a mean of squares is at least the square of
// the mean), so most units are ruled out at 1/(W+1) of the cost.
Pose mean_pose(const std::vector<Pose>& poses) {
  Pose m;
  m.fill(Vec3::Zero());
  for (const Pose& p : poses)
    for (int j = 0; j < kTga20JointCount; ++j)
      m[static_cast<size_t>(j)] += p[static_cast<size_t>(j)] / static_cast<double>(poses.size());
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
  s.beats_per_bar = grid.beats_per_bar, s.resolution = grid.resolution, s.bpm = grid.mean_bpm(),
  s.source = rec.source.path;
  const auto lengths = tga20_segment_lengths(rec);
  for (int j = 1; j < kTga20JointCount; ++j)
    s.segment_lengths[static_cast<size_t>(j)] = lengths[static_cast<size_t>(j)].mean;
  const size_t W = static_cast<size_t>(grid.classes());
  const bool split = meter_splits(grid.beats_per_bar);
  s.bars.reserve(static_cast<size_t>(grid.cycles));
  for (size_t c = 0; c < static_cast<size_t>(grid.cycles); ++c) {
    std::vector<double> times(grid.times.begin() + static_cast<long>(c * W),
                              grid.times.begin() + static_cast<long>((c + 1) * W));
    times.push_back(grid.beat_times[(c + 1) * static_cast<size_t>(grid.beats_per_bar)]);
    s.bars.push_back(score_bar(rec, times, split));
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
        for (int j = 0; j < kTga20JointCount; ++j)
          var += (p[static_cast<size_t>(j)] - mean[static_cast<size_t>(j)]).squaredNorm();
  return kJoinShare * std::sqrt(var / static_cast<double>(n * kTga20JointCount));
}

int ChoreographyModel::dance_bars(int dance) const {
  int beats = 0;
  for (const DanceBar& b : dances.at(static_cast<size_t>(dance)).bars)
    beats += units[static_cast<size_t>(b.unit)].beats;
  return beats_per_bar > 0 ? beats / beats_per_bar : 0;
}

int ChoreographyModel::bars() const {
  int n = 0;
  for (size_t d = 0; d < dances.size(); ++d) n += dance_bars(static_cast<int>(d));
  return n;
}

int ChoreographyModel::placed_units() const {
  int n = 0;
  for (const Dance& d : dances) n += static_cast<int>(d.bars.size());
  return n;
}

int ChoreographyModel::numbers_stored() const {
  int n = 5 * placed_units();
  for (const MovementUnit& u : units) n += (kTga20JointCount + 1) * u.key_poses(resolution) * 4 + 6;
  return n;
}

namespace {

// Each unit's successors in the dances, and its mean turn and travel (in
// its heading frame) to the unit that follows it.
void add_transitions(ChoreographyModel& model) {
  std::vector<int> moves(model.units.size(), 0);
  for (const Dance& d : model.dances)
    for (size_t k = 0; k + 1 < d.bars.size(); ++k) {
      const DanceBar &a = d.bars[k], &b = d.bars[k + 1];
      MovementUnit& u = model.units[static_cast<size_t>(a.unit)];
      u.successors.push_back(b.unit);
      u.turn_rad += wrap_angle(b.heading_rad - a.heading_rad);
      u.travel += turn_about_z(-a.heading_rad) * (b.mean_centroid - a.mean_centroid);
      ++moves[static_cast<size_t>(a.unit)];
    }
  for (size_t u = 0; u < model.units.size(); ++u)
    if (moves[u] > 0) model.units[u].turn_rad /= moves[u], model.units[u].travel /= moves[u];
}

// Greedy grouping in order: each segment joins the nearest active group
// whose first member is within `join`, else starts one.
struct Grouping {
  std::vector<std::vector<const ScoreBar*>> members;
  std::vector<int> of;  // per segment, its group
  int reopened = 0;     // segments that started one although a recently closed group was within `join`
};

// Whether a recently closed unit lies within the join distance of segment
// s (`within`): the closed tier's candidates (indexed), or every recently
// closed unit (exhaustive).
template <typename Within>
bool next_to_closed(UnitIndex& index, size_t s, const Within& within) {
  for (const UnitIndex::Candidate& c : index.candidates(s, UnitIndex::Tier::closed))
    if (within(static_cast<size_t>(c.unit))) return true;
  return false;
}
template <typename Within>
bool next_to_closed(const ActiveUnits& active, const Within& within) {
  const std::deque<int>& closed = active.recently_closed();
  return std::any_of(closed.begin(), closed.end(), [&](int u) { return within(static_cast<size_t>(u)); });
}

Grouping group_segments(const std::vector<const ScoreBar*>& segments, double join, UnitSearch search,
                        int active_units) {
  Grouping g;
  std::vector<Pose> exemplar_means;
  std::vector<const std::vector<Pose>*> poses;
  for (const ScoreBar* s : segments) poses.push_back(&s->poses);
  std::optional<UnitIndex> index;
  if (search == UnitSearch::indexed) index.emplace(poses, join);
  ActiveUnits active(active_units);
  for (size_t i = 0; i < segments.size(); ++i) {
    const ScoreBar* s = segments[i];
    int best = -1;
    double best_d = join;
    const Pose mean = mean_pose(s->poses);
    auto distance = [&](size_t u, double limit) -> double {  // INFINITY when more than `limit`
      if (pose_rms(mean, exemplar_means[u]) > limit) return INFINITY;
      return pose_distance(s->poses, g.members[u][0]->poses, limit);
    };
    auto consider = [&](size_t u) {
      const double d = distance(u, best_d);
      if (d <= best_d) best_d = d, best = static_cast<int>(u);
    };
    auto within = [&](size_t u) { return distance(u, join) <= join; };
    if (index) {  // the same units in the same order, less those the bound rules out
      for (const UnitIndex::Candidate& c : index->candidates(i))
        if (!UnitIndex::rules_out(c.bound_m, best_d)) consider(static_cast<size_t>(c.unit));
    } else {
      for (int u : active.units()) consider(static_cast<size_t>(u));
    }
    if (best < 0) {
      if (!active.recently_closed().empty())
        g.reopened += index ? next_to_closed(*index, i, within) : next_to_closed(active, within);
      best = static_cast<int>(g.members.size()), g.members.emplace_back(), exemplar_means.push_back(mean);
      if (index) index->add(i, best);
    }
    const ActiveUnits::Change change = active.dance(best, i);
    if (index && change.closed >= 0) index->close(change.closed);
    if (index && change.forgotten >= 0) index->forget(change.forgotten);
    g.members[static_cast<size_t>(best)].push_back(s);
    g.of.push_back(best);
  }
  return g;
}

// The dances as sequences of segments and provisional unit ids (bar
// groups first, then half-bar groups): a bar whose group is its own and
// whose halves' groups are not their own is danced as its two halves.
struct Sequences {
  std::vector<std::vector<int>> unit;
  std::vector<std::vector<const ScoreBar*>> segment;
};

Sequences dance_sequences(const std::vector<Score>& scores, const Grouping& whole, const Grouping& half) {
  Sequences q;
  const int n_whole = static_cast<int>(whole.members.size());
  size_t i = 0, h = 0;  // the next bar's index in `whole`, its first half's in `half`
  auto recurs = [&](size_t k) { return half.members[static_cast<size_t>(half.of[k])].size() >= 2; };
  for (const Score& s : scores) {
    q.unit.emplace_back(), q.segment.emplace_back();
    for (const ScoreBar& b : s.bars) {
      const int w = whole.of[i++];
      const bool halves = b.halves.size() == 2;
      const bool split = halves && whole.members[static_cast<size_t>(w)].size() == 1 && recurs(h) && recurs(h + 1);
      if (split)
        for (size_t k = 0; k < 2; ++k)
          q.unit.back().push_back(n_whole + half.of[h + k]), q.segment.back().push_back(&b.halves[k]);
      else
        q.unit.back().push_back(w), q.segment.back().push_back(&b);
      h += halves ? 2 : 0;
    }
  }
  return q;
}

}  // namespace

ChoreographyModel analyse_choreography(const std::vector<Score>& scores, const std::string& style, double join_m,
                                       UnitSearch search, int active_units) {
  if (scores.empty()) throw InputError(style, 0, "no recording to analyse");
  if (active_units < 1) throw std::invalid_argument("analyse_choreography: active_units must be at least 1");
  ChoreographyModel model;
  model.style = style;
  model.active_units = active_units;
  model.beats_per_bar = scores[0].beats_per_bar, model.resolution = scores[0].resolution;
  std::vector<const Score*> all;
  std::vector<const ScoreBar*> bars, halves;
  double frames = 0;
  for (const Score& s : scores) {
    if (s.beats_per_bar != model.beats_per_bar || s.resolution != model.resolution)
      throw InputError(s.source, 0, "its bar or resolution differs from the first recording's");
    all.push_back(&s);
    const double weight = static_cast<double>(s.bars.size());
    frames += weight;
    model.source_bpm += s.bpm * weight, model.centroid_height += s.centroid_height * weight;
    for (int j = 0; j < kTga20JointCount; ++j)
      model.segment_lengths[static_cast<size_t>(j)] += s.segment_lengths[static_cast<size_t>(j)] * weight;
    for (const ScoreBar& b : s.bars) {
      bars.push_back(&b);
      if (!meter_splits(model.beats_per_bar) || b.halves.size() != 2) continue;
      for (const ScoreBar& h : b.halves) halves.push_back(&h);
    }
  }
  model.source_bpm /= frames, model.centroid_height /= frames;
  for (double& l : model.segment_lengths) l /= frames;
  model.join_distance_m = join_m > 0 ? join_m : join_distance(all);
  const Grouping whole = group_segments(bars, model.join_distance_m, search, active_units);
  const Grouping half = group_segments(halves, model.join_distance_m, search, active_units);
  model.reopened_bars = whole.reopened, model.reopened_halves = half.reopened;
  const Sequences q = dance_sequences(scores, whole, half);
  // Units numbered by first appearance; groups no dance uses are dropped.
  const size_t n_whole = whole.members.size();
  std::vector<int> id(n_whole + half.members.size(), -1);
  const int B = model.beats_per_bar, half_beats = B / 2;
  for (const auto& seq : q.unit)
    for (int g : seq) {
      if (id[static_cast<size_t>(g)] >= 0) continue;
      id[static_cast<size_t>(g)] = static_cast<int>(model.units.size());
      const bool is_half = static_cast<size_t>(g) >= n_whole;
      const int beats = is_half ? half_beats : B;
      model.units.push_back(summarise_unit(
          is_half ? half.members[static_cast<size_t>(g) - n_whole] : whole.members[static_cast<size_t>(g)], beats,
          beats * model.resolution + 1));
    }
  for (MovementUnit& u : model.units) {
    if (u.occurrences == 1) local_variability_radii(u, model.resolution);
    pad_classes(u, model.classes() + 1);
  }
  for (size_t si = 0; si < scores.size(); ++si) {
    Dance d;
    d.source = scores[si].source;
    const auto& seq = q.unit[si];
    const auto& seg = q.segment[si];
    for (size_t k = 0; k < seq.size(); ++k)
      d.bars.push_back({id[static_cast<size_t>(seq[k])], seg[k]->heading_rad, seg[k]->mean_centroid});
    model.dances.push_back(std::move(d));
  }
  add_transitions(model);
  return model;
}

std::string closed_units_note(const ChoreographyModel& m) {
  if (m.reopened_bars + m.reopened_halves == 0) return "";
  const std::string halves = meter_splits(m.beats_per_bar) ? " and " + std::to_string(m.reopened_halves) +
                                                                 (m.reopened_halves == 1 ? " half-bar" : " half-bars")
                                                           : "";
  char buf[300];
  std::snprintf(buf, sizeof buf,
                "%d bar%s%s began a new unit within %.0f mm of one of the %d units closed last (a unit closes once %d "
                "others were danced after it): the vocabulary holds duplicates",
                m.reopened_bars, m.reopened_bars == 1 ? "" : "s", halves.c_str(), 1000 * m.join_distance_m,
                m.active_units, m.active_units);
  return buf;
}

namespace {

// The nearest unit of `beats` beats to a segment: its index (-1 when none) and distance.
std::pair<int, double> nearest_unit(const std::vector<std::vector<Pose>>& exemplars, const ChoreographyModel& vocab,
                                    const ScoreBar& segment, int beats) {
  std::pair<int, double> best{-1, INFINITY};
  for (size_t u = 0; u < exemplars.size(); ++u) {
    if (vocab.units[u].beats != beats) continue;
    const double d = pose_distance(segment.poses, exemplars[u], best.second);
    if (d < best.second) best = {static_cast<int>(u), d};
  }
  return best;
}

}  // namespace

VocabularyFit explain_bars(const ChoreographyModel& vocab, const Score& other) {
  if (other.beats_per_bar != vocab.beats_per_bar || other.resolution != vocab.resolution)
    throw InputError(other.source, 0, "its bar or resolution differs from the vocabulary's");
  std::vector<std::vector<Pose>> exemplars;
  for (const MovementUnit& u : vocab.units) exemplars.push_back(unit_poses(u, vocab.resolution));
  VocabularyFit fit;
  std::vector<Pose> bars, units;
  auto add = [&](const ScoreBar& segment, int unit) {
    bars.insert(bars.end(), segment.poses.begin(), segment.poses.end());
    units.insert(units.end(), exemplars[static_cast<size_t>(unit)].begin(), exemplars[static_cast<size_t>(unit)].end());
  };
  const int B = vocab.beats_per_bar;
  for (const ScoreBar& b : other.bars) {
    const auto [whole, d_whole] = nearest_unit(exemplars, vocab, b, B);
    std::pair<int, double> first{-1, INFINITY}, second{-1, INFINITY};
    if (b.halves.size() == 2)
      first = nearest_unit(exemplars, vocab, b.halves[0], B / 2),
      second = nearest_unit(exemplars, vocab, b.halves[1], B / 2);
    const double d_halves = std::sqrt((first.second * first.second + second.second * second.second) / 2);
    const bool halves = d_halves < d_whole;
    fit.unit.push_back(halves ? first.first : whole), fit.second_half.push_back(halves ? second.first : -1);
    fit.distance_m.push_back(halves ? d_halves : d_whole);
    if (fit.distance_m.back() > vocab.join_distance_m) continue;
    ++fit.matched;
    if (!halves) {
      add(b, whole);
      continue;
    }
    add(b.halves[0], first.first), add(b.halves[1], second.first);
  }
  fit.matched_r = pose_correlation(bars, units);
  return fit;
}

// ---- Which model fits.

std::string_view dance_model_kind_name(DanceModelKind kind) {
  return kind == DanceModelKind::cycle ? "cycle" : "choreography";
}

namespace {

// The score's key-poses in the recording's frame (heading turned back), W per bar.
std::vector<Pose> score_poses(const Score& s) {
  std::vector<Pose> out;
  for (const ScoreBar& b : s.bars) {
    const Eigen::Matrix3d turn = turn_about_z(b.heading_rad);
    for (int m = 0; m < s.classes(); ++m) {
      Pose p;
      for (int j = 0; j < kTga20JointCount; ++j)
        p[static_cast<size_t>(j)] = turn * b.poses[static_cast<size_t>(m)][static_cast<size_t>(j)];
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
    const std::vector<Pose> a(poses.begin(), poses.end() - static_cast<long>(lag)),
        b(poses.begin() + static_cast<long>(lag), poses.end());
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
    for (int j = 0; j < kTga20JointCount; ++j)
      p[static_cast<size_t>(j)] = bridged.joints[static_cast<size_t>(j)].classes[i % W].centroid;
    centroids.push_back(p);
  }
  e.cycle_r = pose_correlation(centroids, poses);
  const bool cyclic =
      e.self_similarity_r >= kCyclicSelfSimilarity && e.lda_kept_share >= kCyclicKeptOverChance * e.chance_share;
  e.kind = cyclic ? DanceModelKind::cycle : DanceModelKind::choreography;
  return e;
}

std::string ModelEvidence::line() const {
  char buf[400];
  const char* head = kind == DanceModelKind::cycle ? "cyclic: the TGA cycle model fits" : "a choreography";
  if (kind == DanceModelKind::cycle)
    std::snprintf(
        buf, sizeof buf,
        "%s (cycle model r %.2f; r %.2f one period of %d bar%s later; LDA keeps %.2fx chance; %.0f %% classes empty)",
        head, cycle_r, self_similarity_r, period_bars, period_bars > 1 ? "s" : "", lda_kept_share / chance_share,
        100 * empty_class_share);
  else
    std::snprintf(buf, sizeof buf,
                  "%s: %d bars, %d units; cycle model r would be %.2f (r %.2f at its best period of %d bar%s; LDA "
                  "keeps %.2fx chance; "
                  "%.0f %% classes empty)",
                  head, bars, units, cycle_r, self_similarity_r, period_bars, period_bars > 1 ? "s" : "",
                  lda_kept_share / chance_share, 100 * empty_class_share);
  return buf;
}

// Synthesis of a choreography (docs/method.md s.5a): the dance's units on
// a target metric grid, continued by a seeded walk or held, joins blended.

namespace {

// A unit's spheres as a TGA model with W + 1 classes, for draw_key_pose.
TgaModel unit_model(const ChoreographyModel& m, const MovementUnit& u) {
  TgaModel t;
  t.beats_per_bar = m.beats_per_bar, t.resolution = m.resolution;
  t.segment_lengths = m.segment_lengths;
  t.joints = u.joints;
  t.centroid_track = u.centroid_track;
  return t;
}

// A placed unit's key-poses (W + 1 for a bar, W/2 + 1 for a half-bar)
// and centroid track in the dance's frame (centroid-relative poses,
// centroid about the standing height).
struct BarKeys {
  std::vector<Pose> poses;
  std::vector<Vec3> centroid;
};

BarKeys bar_keys(const ChoreographyModel& m, const std::vector<TgaModel>& units, const PlannedUnit& p,
                 const ChoreographySynthesisOptions& opt, Rng& rng, int& forced) {
  const TgaModel& u = units[static_cast<size_t>(p.bar.unit)];
  const int n = m.units[static_cast<size_t>(p.bar.unit)].key_poses(m.resolution);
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
      for (int j = 0; j < kTga20JointCount; ++j)
        pose[static_cast<size_t>(j)] = u.joints[static_cast<size_t>(j)].classes[static_cast<size_t>(cls)].centroid;
      centroid = u.centroid_track.classes[static_cast<size_t>(cls)].centroid;
    }
    for (Vec3& x : pose) x = turn * x;
    k.poses.push_back(pose);
    k.centroid.push_back(base + turn * centroid);
  }
  return k;
}

// Joins: the gap between a unit's own closing pose and the next unit's
// downbeat is spread linearly over the unit, so no joint jumps.
void blend_join(BarKeys& bar, const BarKeys& next) {
  const size_t n = bar.poses.size();
  Pose gap;
  for (int j = 0; j < kTga20JointCount; ++j)
    gap[static_cast<size_t>(j)] = next.poses[0][static_cast<size_t>(j)] - bar.poses[n - 1][static_cast<size_t>(j)];
  const Vec3 centroid_gap = next.centroid[0] - bar.centroid[n - 1];
  for (size_t c = 1; c < n; ++c) {
    const double w = static_cast<double>(c) / static_cast<double>(n - 1);
    for (int j = 0; j < kTga20JointCount; ++j) bar.poses[c][static_cast<size_t>(j)] += w * gap[static_cast<size_t>(j)];
    bar.centroid[c] += w * centroid_gap;
  }
}

}  // namespace

namespace {

// The walk's next unit after `prev`: drawn among its observed successors
// that fit where it starts (mid-bar: a half-bar unit); none fitting, a
// unit never followed (it closed the recording) hands on to the dance's
// first, and at mid-bar to the dance's first second half.
int next_unit(const ChoreographyModel& m, const Dance& dance, int prev, bool mid_bar, Rng& rng) {
  const int half = m.beats_per_bar / 2;
  std::vector<int> fitting;
  for (int s : m.units[static_cast<size_t>(prev)].successors)
    if (!mid_bar || m.units[static_cast<size_t>(s)].beats == half) fitting.push_back(s);
  if (!fitting.empty()) return fitting[static_cast<size_t>(rng.uniform() * static_cast<double>(fitting.size()))];
  if (!mid_bar) return dance.bars[0].unit;
  int beats = 0;
  for (const DanceBar& b : dance.bars) {
    if (beats % m.beats_per_bar != 0) return b.unit;
    beats += m.units[static_cast<size_t>(b.unit)].beats;
  }
  throw InputError(m.style, 0, "the dance has no half-bar unit to continue a half bar with");
}

}  // namespace

std::vector<PlannedUnit> plan_choreography(const ChoreographyModel& m, int bars,
                                           const ChoreographySynthesisOptions& opt) {
  if (opt.dance < 0 || static_cast<size_t>(opt.dance) >= m.dances.size() ||
      m.dances[static_cast<size_t>(opt.dance)].bars.empty())
    throw InputError(m.style, 0, "the model has no dance " + std::to_string(opt.dance));
  const Dance& dance = m.dances[static_cast<size_t>(opt.dance)];
  Rng rng(opt.seed);
  std::vector<PlannedUnit> plan;
  const int total = bars * m.beats_per_bar;
  for (int beats = 0; beats < total; beats += m.units[static_cast<size_t>(plan.back().bar.unit)].beats) {
    if (plan.size() < dance.bars.size()) {
      plan.push_back({dance.bars[plan.size()], false, false});
      continue;
    }
    const PlannedUnit& prev = plan.back();
    if (opt.continuation == Continuation::stop || prev.held) {
      plan.push_back({prev.bar, true, false});
      continue;
    }
    const MovementUnit& u = m.units[static_cast<size_t>(prev.bar.unit)];
    DanceBar next;
    next.unit = next_unit(m, dance, prev.bar.unit, beats % m.beats_per_bar != 0, rng);
    next.heading_rad = prev.bar.heading_rad + u.turn_rad;
    next.mean_centroid = prev.bar.mean_centroid + turn_about_z(prev.bar.heading_rad) * u.travel;
    plan.push_back({next, false, true});
  }
  return plan;
}

KeyPoses synthesize_choreography(const ChoreographyModel& m, const MetricGrid& grid,
                                 const ChoreographySynthesisOptions& opt, int* walked_bars) {
  const std::string src = m.style;
  if (grid.beats_per_bar != m.beats_per_bar || grid.resolution != m.resolution)
    throw InputError(src, 0, "the target grid's bar and resolution differ from the choreography's");
  if (grid.cycles == 0) throw InputError(src, 0, "the target grid has no complete bar");
  const std::vector<PlannedUnit> plan = plan_choreography(m, grid.cycles, opt);
  Rng rng(opt.seed ^ 0x9e3779b97f4a7c15ULL);  // the draws' own stream: the plan does not shift them
  std::vector<TgaModel> units;
  for (const MovementUnit& u : m.units) units.push_back(unit_model(m, u));
  KeyPoses k;
  k.seed = opt.seed;
  k.forced_per_cycle.assign(static_cast<size_t>(grid.cycles) + 1, 0);
  std::vector<BarKeys> placed;
  int beats = 0, walked = 0;
  for (const PlannedUnit& p : plan) {
    const size_t bar = static_cast<size_t>(beats / m.beats_per_bar);
    walked += p.walked && beats % m.beats_per_bar == 0;
    placed.push_back(bar_keys(m, units, p, opt, rng, k.forced_per_cycle[bar]));
    beats += m.units[static_cast<size_t>(p.bar.unit)].beats;
  }
  if (walked_bars) *walked_bars = walked;
  for (size_t b = 0; b + 1 < placed.size(); ++b) blend_join(placed[b], placed[b + 1]);
  k.poses.reserve(grid.times.size() + 1), k.centroid.reserve(grid.times.size() + 1);
  for (size_t b = 0; b < placed.size(); ++b)
    for (size_t c = 0; c + (b + 1 == placed.size() ? 0 : 1) < placed[b].poses.size(); ++c) {
      k.poses.push_back(placed[b].poses[c]);
      k.centroid.push_back(placed[b].centroid[c]);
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

// The choreography model file (YAML; docs/formats.md). Numbers carry 17
// significant digits, so a model reads back bit for bit.

namespace {

std::string vec(const Vec3& v) {
  return "[" + exact_number(v.x()) + ", " + exact_number(v.y()) + ", " + exact_number(v.z()) + "]";
}

// One class per line: [x, y, z, radius, points, kept], the unit's own `count`.
void emit_classes(std::string& out, const JointTopology& t, size_t count, const std::string& indent) {
  for (size_t m = 0; m < count; ++m) {
    const ClassSphere& c = t.classes[m];
    out += indent + "- [" + exact_number(c.centroid.x()) + ", " + exact_number(c.centroid.y()) + ", " +
           exact_number(c.centroid.z()) + ", " + exact_number(c.radius) + ", " + std::to_string(c.points) + ", " +
           std::to_string(c.kept) + "]\n";
  }
}

void emit_unit(std::string& out, const MovementUnit& u, int resolution) {
  const size_t n = static_cast<size_t>(u.key_poses(resolution));
  out += "  - occurrences: " + std::to_string(u.occurrences) + "\n    beats: " + std::to_string(u.beats) +
         "\n    turn_rad: " + exact_number(u.turn_rad) + "\n    travel_m: " + vec(u.travel) + "\n    successors: [";
  for (size_t i = 0; i < u.successors.size(); ++i) out += (i ? ", " : "") + std::to_string(u.successors[i]);
  out += "]\n    joints:\n";
  emit_per_joint(out, "      ", [&](int j) { emit_classes(out, u.joints[static_cast<size_t>(j)], n, "        "); });
  out += "    centroid_track:\n";
  emit_classes(out, u.centroid_track, n, "      ");
}

struct Reader {
  const std::string& src;
  YAML::Node require(const YAML::Node& parent, const std::string& key, const std::string& field) const {
    if (const YAML::Node n = parent[key]) return n;
    throw InputError(src, yaml_line(parent), "missing field '" + field + "'");
  }
  template <typename T>
  static const char* kind() {
    return std::is_same_v<T, int> ? "an integer" : std::is_same_v<T, double> ? "a number" : "a string";
  }
  template <typename T>
  T as(const YAML::Node& n, const std::string& field) const {
    T v{};
    if (!n.IsScalar() || !YAML::convert<T>::decode(n, v))
      throw InputError(src, yaml_line(n), "field '" + field + "': expected " + kind<T>());
    if constexpr (std::is_same_v<T, double>)
      if (!std::isfinite(v)) throw InputError(src, yaml_line(n), "field '" + field + "': not a finite number");
    return v;
  }
  template <typename T>
  T value(const YAML::Node& parent, const std::string& key, const std::string& field) const {
    return as<T>(require(parent, key, field), field);
  }
  // A value that must pass `ok`, else "field 'F': expected ...".
  template <typename T, typename Ok>
  T checked(const YAML::Node& parent, const std::string& key, const std::string& field, Ok ok,
            const std::string& expected) const {
    T v = value<T>(parent, key, field);  // not const: returned by move
    if (!ok(v)) throw InputError(src, yaml_line(parent[key]), "field '" + field + "': expected " + expected);
    return v;
  }
  YAML::Node list(const YAML::Node& n, size_t size, const std::string& field) const {
    if (!n.IsSequence() || (size > 0 && n.size() != size))
      throw InputError(src, yaml_line(n),
                       "field '" + field + "': expected a list" + (size > 0 ? " of " + std::to_string(size) : ""));
    return n;
  }
  Vec3 vec3(const YAML::Node& n, const std::string& field) const {
    list(n, 3, field);
    return Vec3(as<double>(n[0], field), as<double>(n[1], field), as<double>(n[2], field));
  }
  int index(const YAML::Node& n, int count, const std::string& field) const {
    const int i = as<int>(n, field);
    if (i < 0 || i >= count)
      throw InputError(src, yaml_line(n),
                       "field '" + field + "': expected a unit index 0.." + std::to_string(count - 1));
    return i;
  }
  JointTopology spheres(const YAML::Node& n, int count, const std::string& field) const {
    list(n, static_cast<size_t>(count), field);
    JointTopology t;
    for (int m = 0; m < count; ++m) {
      const std::string f = field + "[" + std::to_string(m) + "]";
      const YAML::Node e = list(n[static_cast<size_t>(m)], 6, f);
      ClassSphere c;
      c.centroid = Vec3(as<double>(e[0], f), as<double>(e[1], f), as<double>(e[2], f));
      c.radius = as<double>(e[3], f);
      c.points = as<int>(e[4], f), c.kept = as<int>(e[5], f);
      if (c.radius < 0 || c.points < 1 || c.kept < 1 || c.kept > c.points)
        throw InputError(src, yaml_line(e), "field '" + f + "': expected radius >= 0 and 1 <= kept <= points");
      t.classes.push_back(c);
    }
    return t;
  }
  // Version 1 units are bars; version 2 units carry their beats, B or
  // (where the meter splits) B/2.
  MovementUnit unit(const YAML::Node& n, const ChoreographyModel& m, int version, int units,
                    const std::string& field) const {
    MovementUnit u;
    u.occurrences = value<int>(n, "occurrences", field + ".occurrences");
    if (u.occurrences < 1)
      throw InputError(src, yaml_line(n["occurrences"]), "field '" + field + ".occurrences': expected >= 1");
    const int B = m.beats_per_bar;
    u.beats = version == 1
                  ? B
                  : checked<int>(
                        n, "beats", field + ".beats", [&](int b) { return b == B || (meter_splits(B) && b == B / 2); },
                        std::to_string(B) + (meter_splits(B) ? " or " + std::to_string(B / 2) : ""));
    const int classes = u.key_poses(m.resolution);
    u.turn_rad = value<double>(n, "turn_rad", field + ".turn_rad");
    u.travel = vec3(require(n, "travel_m", field + ".travel_m"), field + ".travel_m");
    for (const auto& s : list(require(n, "successors", field + ".successors"), 0, field + ".successors"))
      u.successors.push_back(index(s, units, field + ".successors"));
    const YAML::Node joints = require(n, "joints", field + ".joints");
    for (int j = 0; j < kTga20JointCount; ++j) {
      const std::string name(tga20_name(j)), f = field + ".joints." + name;
      u.joints[static_cast<size_t>(j)] = spheres(require(joints, name, f), classes, f);
    }
    u.centroid_track =
        spheres(require(n, "centroid_track", field + ".centroid_track"), classes, field + ".centroid_track");
    pad_classes(u, m.classes() + 1);
    return u;
  }
  // Bar aligned: a bar unit starts on a downbeat, the dance ends on one.
  void check_alignment(const YAML::Node& n, const ChoreographyModel& m, const Dance& d,
                       const std::string& field) const {
    int beats = 0;
    for (size_t i = 0; i < d.bars.size(); ++i) {
      const int b = m.units[static_cast<size_t>(d.bars[i].unit)].beats;
      if (b == m.beats_per_bar && beats % m.beats_per_bar != 0)
        throw InputError(src, yaml_line(n["bars"][i]),
                         "field '" + field + ".bars[" + std::to_string(i) + "]': a bar unit starting mid-bar");
      beats += b;
    }
    if (beats % m.beats_per_bar != 0)
      throw InputError(src, yaml_line(n["bars"]), "field '" + field + ".bars': the dance ends mid-bar");
  }
  Dance dance(const YAML::Node& n, int units, const std::string& field) const {
    Dance d;
    d.source = value<std::string>(n, "source", field + ".source");
    const YAML::Node bars = list(require(n, "bars", field + ".bars"), 0, field + ".bars");
    for (size_t i = 0; i < bars.size(); ++i) {
      const std::string f = field + ".bars[" + std::to_string(i) + "]";
      const YAML::Node b = list(bars[i], 5, f);
      d.bars.push_back({index(b[0], units, f), as<double>(b[1], f),
                        Vec3(as<double>(b[2], f), as<double>(b[3], f), as<double>(b[4], f))});
    }
    if (d.bars.empty())
      throw InputError(src, yaml_line(n), "field '" + field + ".bars': a dance needs at least one bar");
    return d;
  }
};

}  // namespace

std::string format_choreography_model(const ChoreographyModel& m) {
  std::string out =
      "# ginga choreography model: movement units (TGA class spheres over W + 1 key-poses, the last the\n"
      "# closing downbeat; per class [x, y, z, radius, points, kept], m, centroid-relative, in the bar's heading\n"
      "# frame, z up) and the dances as bars [unit, heading_rad, centroid x, y, z].\n";
  out += std::string("format: ") + kChoreographyFormat +
         "\nversion: " + std::to_string(ChoreographyModel::kSchemaVersion) + "\n";
  out += "style: " + yaml_quoted(m.style) + "\nbeats_per_bar: " + std::to_string(m.beats_per_bar) +
         "\nresolution: " + std::to_string(m.resolution) + "\nclasses: " + std::to_string(m.classes()) +
         "\nsource_bpm: " + exact_number(m.source_bpm) + "\ncentroid_height_m: " + exact_number(m.centroid_height) +
         "\njoin_distance_m: " + exact_number(m.join_distance_m) + "\nactive_units: " + std::to_string(m.active_units) +
         "\n" + format_segment_lengths(m.segment_lengths);
  out += "units:\n";
  for (const MovementUnit& u : m.units) emit_unit(out, u, m.resolution);
  out += "dances:\n";
  for (const Dance& d : m.dances) {
    out += "  - source: " + yaml_quoted(d.source) + "\n    bars:\n";
    for (const DanceBar& b : d.bars)
      out += "      - [" + std::to_string(b.unit) + ", " + exact_number(b.heading_rad) + ", " +
             exact_number(b.mean_centroid.x()) + ", " + exact_number(b.mean_centroid.y()) + ", " +
             exact_number(b.mean_centroid.z()) + "]\n";
  }
  return out;
}

std::string model_file_format(const std::string& text, const std::string& src) {
  const YAML::Node root = load_yaml(text, src);
  if (!root.IsMap() || !root["format"]) throw InputError(src, 0, "not a ginga model (no 'format' field)");
  return Reader{src}.as<std::string>(root["format"], "format");
}

ChoreographyModel parse_choreography_model(const std::string& text, const std::string& src) {
  const YAML::Node root = load_yaml(text, src);
  if (!root.IsMap()) throw InputError(src, 0, "not a ginga choreography model (expected a YAML map)");
  const Reader r{src};
  r.checked<std::string>(
      root, "format", "format", [](const std::string& f) { return f == kChoreographyFormat; },
      std::string("'") + kChoreographyFormat + "'");
  const int version = r.value<int>(root, "version", "version");
  if (version < 1 || version > ChoreographyModel::kSchemaVersion)
    throw InputError(src, yaml_line(root["version"]),
                     "choreography model version " + std::to_string(version) +
                         " is not supported (this ginga reads versions 1 to " +
                         std::to_string(ChoreographyModel::kSchemaVersion) + ")");
  ChoreographyModel m;
  m.style = r.value<std::string>(root, "style", "style");
  // Bounded before beats_per_bar x resolution is formed (no int overflow).
  m.beats_per_bar = r.checked<int>(
      root, "beats_per_bar", "beats_per_bar", [](int b) { return b >= 1 && b <= limits::kMaxBeatsPerBar; },
      "1 .. " + std::to_string(limits::kMaxBeatsPerBar));
  m.resolution = r.checked<int>(
      root, "resolution", "resolution", [](int x) { return x == 1 || x == 2 || x == 4 || x == 8; }, "1, 2, 4 or 8");
  r.checked<int>(
      root, "classes", "classes", [&](int c) { return c == m.classes(); },
      "beats_per_bar * resolution = " + std::to_string(m.classes()));
  // The same bounds as the cycle model's (a tempo of 1e300 made a grid of -nan).
  m.source_bpm = r.value<double>(root, "source_bpm", "source_bpm");
  limits::require_bpm(m.source_bpm, src, yaml_line(root["source_bpm"]), "field 'source_bpm'");
  m.centroid_height = r.value<double>(root, "centroid_height_m", "centroid_height_m");
  limits::require_length_m(m.centroid_height, src, yaml_line(root["centroid_height_m"]), "field 'centroid_height_m'");
  m.join_distance_m = r.value<double>(root, "join_distance_m", "join_distance_m");
  limits::require_length_m(m.join_distance_m, src, yaml_line(root["join_distance_m"]), "field 'join_distance_m'");
  // Versions 1 and 2 do not say: kActiveUnits, what ginga grouped with
  // since the active vocabulary began (before it, with all units: the same
  // units for any vocabulary of at most kActiveUnits).
  if (version >= 3)
    m.active_units = r.checked<int>(
        root, "active_units", "active_units", [](int n) { return n >= 1; }, "an integer >= 1");
  const YAML::Node seg = r.require(root, "segment_lengths_m", "segment_lengths_m");
  for (int j = 1; j < kTga20JointCount; ++j) {
    const std::string name(tga20_name(j));
    m.segment_lengths[static_cast<size_t>(j)] = r.checked<double>(
        seg, name, "segment_lengths_m." + name, [](double l) { return l >= 0; }, ">= 0");
  }
  const YAML::Node units = r.list(r.require(root, "units", "units"), 0, "units");
  if (units.size() == 0) throw InputError(src, yaml_line(units), "field 'units': a model needs at least one unit");
  for (size_t u = 0; u < units.size(); ++u)
    m.units.push_back(r.unit(units[u], m, version, static_cast<int>(units.size()), "units[" + std::to_string(u) + "]"));
  const YAML::Node dances = r.list(r.require(root, "dances", "dances"), 0, "dances");
  for (size_t d = 0; d < dances.size(); ++d) {
    const std::string field = "dances[" + std::to_string(d) + "]";
    m.dances.push_back(r.dance(dances[d], static_cast<int>(units.size()), field));
    r.check_alignment(dances[d], m, m.dances.back(), field);
  }
  if (m.dances.empty()) throw InputError(src, yaml_line(dances), "field 'dances': a model needs at least one dance");
  return m;
}

ChoreographyModel load_choreography_model(const std::string& path) {
  return parse_choreography_model(read_file(path), path);
}

}  // namespace tga
