#include "retarget/steps.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tga/error.h"

namespace retarget {

namespace {

using Vec2 = Eigen::Vector2d;

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

double lowest(const FootSample& s) { return std::min(s.ankle.z(), s.toe.z()); }

// A foot's lowest point at sample i above the floor there (floor_z: the
// lower foot's, as the body's bounce moves both).
double height(const std::vector<FootSample>& foot, const std::vector<double>& floor_z, int i) {
  return lowest(foot[static_cast<size_t>(i)]) - floor_z[static_cast<size_t>(i)];
}

using Ranges = std::vector<std::pair<int, int>>;

// How far the foot's contact point has moved from where it was at sample
// `from`, over the samples added: of the ankle (the heel) and the toe the
// one that moved less, as the point a planted foot turns about does not
// slide (a foot rolling heel to toe keeps its toe down, one landing on its
// heel keeps its heel). Grown a sample at a time, so a stance's growth
// reads each sample once.
class ContactTravel {
 public:
  ContactTravel(const std::vector<FootSample>& foot, int from) : foot_(foot), first_(foot[static_cast<size_t>(from)]) {}
  double with(int i) const {  // the travel were sample i added
    const FootSample& s = foot_[static_cast<size_t>(i)];
    return std::min(std::max(ankle_, (s.ankle - first_.ankle).head<2>().norm()),
                    std::max(toe_, (s.toe - first_.toe).head<2>().norm()));
  }
  void add(int i) {
    const FootSample& s = foot_[static_cast<size_t>(i)];
    ankle_ = std::max(ankle_, (s.ankle - first_.ankle).head<2>().norm());
    toe_ = std::max(toe_, (s.toe - first_.toe).head<2>().norm());
  }

 private:
  const std::vector<FootSample>& foot_;
  const FootSample& first_;
  double ankle_ = 0, toe_ = 0;
};

// The contact point's travel over samples [a, b] from where it was at a.
double contact_travel(const std::vector<FootSample>& foot, int a, int b) {
  ContactTravel travel(foot, a);
  for (int i = a + 1; i < b; ++i) travel.add(i);
  return b > a ? travel.with(b) : 0;
}

// Whether the foot's contact point moves from sample i to j slower than
// would take it out of the radius within a minimum stance: a foot moving
// faster is coming down or lifting off, not yet (or no longer) on the floor.
bool settled(const std::vector<double>& t, const std::vector<FootSample>& foot, int i, int j, const StepOptions& o) {
  return contact_travel(foot, i, j) * o.min_stance_s <=
         o.still_radius_m * (t[static_cast<size_t>(j)] - t[static_cast<size_t>(i)]);
}

// Stances as index ranges [first, last] of the samples (docs/method.md
// s.8.4): the foot low (with hysteresis) and its contact point within
// still_radius_m of where it was when it came down (settled at both ends),
// for at least min_stance_s. A foot that slides on the floor is down while
// it stays within the radius: a slide across the floor is danced as short
// steps.
Ranges raw_stances(const std::vector<double>& t, const std::vector<FootSample>& foot,
                   const std::vector<double>& floor_z, const StepOptions& o) {
  const int n = static_cast<int>(t.size());
  Ranges out;
  for (int a = 0; a < n;) {
    if (height(foot, floor_z, a) >= (a == 0 ? o.low_off_m : o.low_on_m) ||
        (a + 1 < n && !settled(t, foot, a, a + 1, o))) {
      ++a;
      continue;
    }
    int b = a;
    ContactTravel travel(foot, a);
    while (b + 1 < n && height(foot, floor_z, b + 1) <= o.low_off_m && travel.with(b + 1) <= o.still_radius_m)
      travel.add(++b);
    while (b > a && !settled(t, foot, b - 1, b, o)) --b;
    if (t[static_cast<size_t>(b)] - t[static_cast<size_t>(a)] >= o.min_stance_s) {
      out.emplace_back(a, b);
      a = b + 1;
    } else {
      ++a;
    }
  }
  return out;
}

// Where a long swing (from, to) is cut: the key-pose where the foot is
// lowest (below low_on_m all count as down: there where its contact point
// moves least), among those that leave both sides between min_swing_s and
// max_swing_s long, else at least min_swing_s; -1 where none does. `tail`:
// the swing runs to the dance's end, which the stance cut there is held
// to (no swing after it).
int swing_cut(int from, int to, bool tail, const std::vector<double>& t, const std::vector<FootSample>& foot,
              const std::vector<double>& floor_z, const StepOptions& o) {
  const auto at = [&](int i) { return t[static_cast<size_t>(i)]; };
  const auto low = [&](int k) { return std::max(o.low_on_m, height(foot, floor_z, k)); };
  const auto speed = [&](int k) { return contact_travel(foot, k - 1, k + 1) / (at(k + 1) - at(k - 1)); };
  const auto worse = [&](int i, int j) { return low(i) != low(j) ? low(i) > low(j) : speed(i) > speed(j); };
  const auto fits = [&](int i, bool within_cap) {
    const double before = at(i) - at(from), after = tail ? o.min_swing_s : at(to) - at(i);
    return std::min(before, after) >= o.min_swing_s &&
           (!within_cap || std::max(before, tail ? 0.0 : after) <= o.max_swing_s);
  };
  int cut = -1;
  for (int pass = 0; pass < 2 && cut < 0; ++pass)
    for (int i = from + 1; i < to; ++i)
      if (fits(i, pass == 0) && (cut < 0 || worse(cut, i))) cut = i;
  return cut;
}

// The stance cut at key-pose `cut` of the swing (from, to): held while the
// contact point stays within the radius, then to at least min_stance_s,
// each side keeping a whole swing (`tail`: none after it).
std::pair<int, int> cut_stance(int cut, int from, int to, bool tail, const std::vector<double>& t,
                               const std::vector<FootSample>& foot, const StepOptions& o) {
  const auto at = [&](int i) { return t[static_cast<size_t>(i)]; };
  const auto room_before = [&](int a) { return a > from && at(a) - at(from) >= o.min_swing_s; };
  const auto room_after = [&](int b) { return tail ? b <= to : b < to && at(to) - at(b) >= o.min_swing_s; };
  int a = cut, b = cut;
  while (room_before(a - 1) && contact_travel(foot, a - 1, b) <= o.still_radius_m) --a;
  ContactTravel travel(foot, a);
  for (int i = a + 1; i <= b; ++i) travel.add(i);
  while (room_after(b + 1) && travel.with(b + 1) <= o.still_radius_m) travel.add(++b);
  while (at(b) - at(a) < o.min_stance_s) {  // towards the side with more room
    const bool earlier = room_before(a - 1), later = room_after(b + 1);
    if (!earlier && !later) break;
    if (earlier && (!later || at(a) - at(from) > at(to) - at(b)))
      --a;
    else
      ++b;
  }
  return {a, b};
}

// A swing longer than max_swing_s is a stance the test missed (the dancer
// does not hold a foot in the air for seconds): it is cut into a stance
// (swing_cut, cut_stance) until no swing is longer, where there is room for
// a stance of min_stance_s with a whole swing beside it (docs/method.md
// s.8.4). A foot the dancer first puts down late swings from the stand at
// the start (foot_stances), one last lifted early swings to the end (its
// last stance is held there), and one never found down swings throughout:
// each is cut the same way.
void cap_swings(Ranges& ranges, const std::vector<double>& t, const std::vector<FootSample>& foot,
                const std::vector<double>& floor_z, const StepOptions& o) {
  const int last = static_cast<int>(t.size()) - 1;
  for (size_t k = 0; k <= ranges.size();) {
    const bool tail = k == ranges.size();
    const int from = k ? ranges[k - 1].second : 0, to = tail ? last : ranges[k].first;
    const double room = (tail ? 1 : 2) * o.min_swing_s + o.min_stance_s,
                 span = t[static_cast<size_t>(to)] - t[static_cast<size_t>(from)];
    const int cut =
        to - from >= 2 && span > o.max_swing_s && span >= room ? swing_cut(from, to, tail, t, foot, floor_z, o) : -1;
    if (cut < 0) {
      ++k;
      continue;
    }
    ranges.insert(ranges.begin() + static_cast<std::ptrdiff_t>(k), cut_stance(cut, from, to, tail, t, foot, o));
  }
}

// The mean ankle place over samples [a, b], and the yaw of the foot's
// mean direction on the floor (toe from ankle, flattened): a foot pointed
// down is short on the floor and turns it little, where the mean of its
// toe's directions read it up to half a turn off (docs/method.md s.8.4,
// Footprints).
Footprint mean_footprint(const std::vector<FootSample>& foot, int a, int b) {
  Footprint out;
  Vec2 along = Vec2::Zero();
  for (int i = a; i <= b; ++i) {
    const FootSample& s = foot[static_cast<size_t>(i)];
    out.at += s.ankle.head<2>() / (b - a + 1), along += (s.toe - s.ankle).head<2>();
  }
  out.yaw_rad = std::atan2(along.y(), along.x());
  return out;
}

// One foot's stances as sample ranges, long swings cut (never down, in a
// dance too short to cut: one range, danced on the spot).
Ranges stance_ranges(const std::vector<double>& t, const std::vector<FootSample>& foot,
                     const std::vector<double>& floor_z, const StepOptions& o) {
  Ranges ranges = raw_stances(t, foot, floor_z, o);
  cap_swings(ranges, t, foot, floor_z, o);
  if (ranges.empty()) ranges.emplace_back(0, static_cast<int>(t.size()) - 1);
  return ranges;
}

// Where each foot's footprints go on the robot: the dancer's moved by an
// offset. A foot down at the start moves from its stand footprint as the
// dancer's foot moves from its first (a stamp in place lands where it
// stood); a foot first down later by the mean offset of the feet down at
// the start, so the travel between the feet is the dancer's (a foot first
// found down after the dancer travelled steps there); with neither down at
// the start, the dancer's ankles at the first key-pose onto the stand's.
std::array<Vec2, 2> footprint_offsets(const std::array<std::vector<FootSample>, 2>& feet,
                                      const std::array<Ranges, 2>& ranges, const StepOptions& o) {
  std::array<Vec2, 2> offset;
  Vec2 down_sum = Vec2::Zero();
  int down = 0;
  for (size_t f = 0; f < 2; ++f) {
    if (ranges[f].front().first > 0) continue;
    offset[f] = o.stand[f].at - mean_footprint(feet[f], 0, ranges[f].front().second).at;
    down_sum += offset[f], ++down;
  }
  const Vec2 shared =
      down ? Vec2(down_sum / down)
           : Vec2(0.5 * (o.stand[0].at + o.stand[1].at - feet[0][0].ankle.head<2>() - feet[1][0].ankle.head<2>()));
  for (size_t f = 0; f < 2; ++f)
    if (ranges[f].front().first > 0) offset[f] = shared;
  return offset;
}

// One foot's stances from its ranges, the first from the start and the
// last to the end. A footprint is the dancer's, moved by `offset`
// (footprint_offsets), the mean over the samples the foot was found down;
// its yaw turned from the stand's as the dancer's foot turns from its
// first stance (mean_footprint). The robot starts in its stand: a first
// stance the dancer begins later is preceded by one at the stand
// footprint at the start (the foot swings from there).
std::vector<Stance> foot_stances(const std::vector<double>& t, const std::vector<FootSample>& foot,
                                 const Ranges& ranges, const Footprint& stand, const Vec2& offset) {
  std::vector<Stance> out;
  if (ranges.front().first > 0) out.push_back(Stance{t.front(), t.front(), stand});
  const double first_yaw = mean_footprint(foot, ranges.front().first, ranges.front().second).yaw_rad;
  for (const auto& [a, b] : ranges) {
    const Footprint mean = mean_footprint(foot, a, b);
    Stance s;
    s.start_s = t[static_cast<size_t>(a)], s.end_s = t[static_cast<size_t>(b)];
    s.footprint = out.empty() ? stand : Footprint{mean.at + offset, stand.yaw_rad + wrap(mean.yaw_rad - first_yaw)};
    out.push_back(s);
  }
  out.front().start_s = t.front(), out.back().end_s = t.back();
  return out;
}

// Swings shorter than min_swing_s widened into their stances, half each.
void widen_swings(std::vector<Stance>& s, const StepOptions& o) {
  for (size_t k = 0; k + 1 < s.size(); ++k) {
    const double short_by = o.min_swing_s - (s[k + 1].start_s - s[k].end_s);
    if (short_by <= 0) continue;
    s[k].end_s = std::max(s[k].start_s, s[k].end_s - 0.5 * short_by);
    s[k + 1].start_s = std::min(s[k + 1].end_s, s[k].end_s + o.min_swing_s);
  }
}

// Mean height of a foot over the samples in [a, b].
double mean_height(const std::vector<double>& t, const std::vector<FootSample>& foot, double a, double b) {
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < t.size(); ++i)
    if (t[i] >= a && t[i] <= b) sum += lowest(foot[i]), ++n;
  return n ? sum / n : 0;
}

// Foot k waits on the floor until `until`, then swings for at least
// min_swing_s. A stance the landing would pass is skipped (the foot swings
// on to the next); past the last one the foot stays down to the end.
void wait_then_swing(std::vector<Stance>& s, size_t k, double until, const StepOptions& o) {
  const double land = until + o.min_swing_s;
  while (k + 1 < s.size() && land > s[k + 1].end_s) {
    if (k + 2 == s.size()) s[k].end_s = s[k + 1].end_s;
    s.erase(s.begin() + static_cast<std::ptrdiff_t>(k + 1));
  }
  if (k + 1 == s.size()) return;
  s[k].end_s = until;
  s[k + 1].start_s = std::max(s[k + 1].start_s, land);
}

// The first pair of swings (left k, right k) in the air together; false if none.
bool first_overlap(const ContactSchedule& c, std::array<size_t, 2>& at) {
  const auto& l = c.feet[0];
  const auto& r = c.feet[1];
  for (size_t i = 0; i + 1 < l.size(); ++i)
    for (size_t j = 0; j + 1 < r.size(); ++j)
      if (std::min(l[i + 1].start_s, r[j + 1].start_s) - std::max(l[i].end_s, r[j].end_s) > 1e-9) {
        at = {i, j};
        return true;
      }
  return false;
}

// Stance i and i + 1 of one foot made one: the foot stays on footprint i.
void merge_stances(std::vector<Stance>& s, size_t i) {
  s[i].end_s = s[i + 1].end_s;
  s.erase(s.begin() + static_cast<std::ptrdiff_t>(i + 1));
}

// Never both feet in the air: the lower foot is kept down (a jump is danced
// with one foot on the floor). The foot that lifted first lands when the
// other lifts if it has the time for a swing; else the later one waits.
// Overlaps left after overlap_passes of that: the later-lifting foot stays
// down through the other's swing (each removes a swing, so it ends).
void one_foot_down(ContactSchedule& c, const std::vector<double>& t, const std::array<std::vector<FootSample>, 2>& feet,
                   const StepOptions& o) {
  std::array<size_t, 2> k{};
  for (int pass = 0; pass < o.overlap_passes && first_overlap(c, k); ++pass) {
    std::array<double, 2> lift{c.feet[0][k[0]].end_s, c.feet[1][k[1]].end_s},
        land{c.feet[0][k[0] + 1].start_s, c.feet[1][k[1] + 1].start_s};
    const double a = std::max(lift[0], lift[1]), b = std::min(land[0], land[1]);
    const int kept = mean_height(t, feet[1], a, b) < mean_height(t, feet[0], a, b) ? 1 : 0, other = 1 - kept;
    auto& s = c.feet[static_cast<size_t>(kept)];
    const size_t i = k[static_cast<size_t>(kept)];
    if (lift[kept] < lift[other] && lift[other] - lift[kept] >= o.min_swing_s)
      s[i + 1].start_s = lift[other];  // lands as the other lifts
    else if (lift[kept] < lift[other])
      wait_then_swing(c.feet[static_cast<size_t>(other)], k[static_cast<size_t>(other)], land[kept], o);
    else
      wait_then_swing(s, i, land[other], o);
  }
  while (first_overlap(c, k)) {
    const int later = c.feet[1][k[1]].end_s > c.feet[0][k[0]].end_s ? 1 : 0;
    merge_stances(c.feet[static_cast<size_t>(later)], k[static_cast<size_t>(later)]);
  }
}

// Each stance kept beside the foot standing when it begins (no crossing),
// turned from it at most max_splay_rad and within reach of it, in time order.
void keep_apart(ContactSchedule& c, const StepOptions& o) {
  std::array<size_t, 2> next{1, 1};
  for (;;) {
    int side = -1;
    for (int f = 0; f < 2; ++f)
      if (next[f] < c.feet[f].size() &&
          (side < 0 || c.feet[f][next[f]].start_s < c.feet[static_cast<size_t>(side)][next[side]].start_s))
        side = f;
    if (side < 0) return;
    Stance& s = c.feet[static_cast<size_t>(side)][next[static_cast<size_t>(side)]++];
    const auto& others = c.feet[static_cast<size_t>(1 - side)];
    const Stance* other = &others.front();
    for (const auto& x : others)
      if (x.start_s <= s.start_s) other = &x;
    // The splay first: a heading halfway to a foot turned half a turn
    // away is sideways, and "beside" in it would be ahead or behind.
    const double splay = wrap(s.footprint.yaw_rad - other->footprint.yaw_rad);
    if (std::abs(splay) > o.max_splay_rad)
      s.footprint.yaw_rad = other->footprint.yaw_rad + std::copysign(o.max_splay_rad, splay);
    const double heading = other->footprint.yaw_rad + 0.5 * wrap(s.footprint.yaw_rad - other->footprint.yaw_rad);
    const Vec2 left(-std::sin(heading), std::cos(heading));
    const double sign = side == 0 ? 1 : -1;  // the left foot on the left
    // Beside the other foot first, then the stride shortened within reach
    // along the heading only (scaling the whole offset would bring the feet
    // closer than min_lateral_m).
    const Vec2 ahead(std::cos(heading), std::sin(heading)), d = s.footprint.at - other->footprint.at;
    const double beside = std::min(std::max(sign * d.dot(left), o.min_lateral_m), o.max_stride_m);
    const double reach = std::sqrt(o.max_stride_m * o.max_stride_m - beside * beside);
    const double forward = std::clamp(d.dot(ahead), -reach, reach);
    s.footprint.at = other->footprint.at + forward * ahead + sign * beside * left;
  }
}

}  // namespace

ContactSchedule contact_schedule(const std::vector<double>& t, const std::array<std::vector<FootSample>, 2>& feet,
                                 const StepOptions& o) {
  ContactSchedule c;
  if (t.empty()) return c;
  // The floor at each key-pose: the lower foot (the body's bounce moves
  // both; in a flight phase the lower foot is taken as down).
  std::vector<double> floor_z(t.size());
  for (size_t i = 0; i < t.size(); ++i) floor_z[i] = std::min(lowest(feet[0][i]), lowest(feet[1][i]));
  const std::array<Ranges, 2> ranges{stance_ranges(t, feet[0], floor_z, o), stance_ranges(t, feet[1], floor_z, o)};
  const std::array<Vec2, 2> offset = footprint_offsets(feet, ranges, o);
  for (size_t f = 0; f < 2; ++f) {
    c.feet[f] = foot_stances(t, feet[f], ranges[f], o.stand[f], offset[f]);
    widen_swings(c.feet[f], o);
  }
  one_foot_down(c, t, feet, o);
  keep_apart(c, o);
  if (const std::string why = schedule_problem(c, t.front(), t.back()); !why.empty())
    throw tga::InternalError("contact schedule: " + why);
  return c;
}

std::string schedule_problem(const ContactSchedule& c, double start_s, double end_s) {
  for (size_t f = 0; f < 2; ++f) {
    const auto& s = c.feet[f];
    const std::string foot = f ? "right" : "left";
    if (s.empty()) return foot + " foot: no stance";
    if (s.front().start_s != start_s || s.back().end_s != end_s)
      return foot + " foot: the stances do not run from the dance's start to its end";
    for (size_t k = 0; k < s.size(); ++k)
      if (s[k].end_s < s[k].start_s || (k + 1 < s.size() && s[k + 1].start_s < s[k].end_s))
        return foot + " foot: stance " + std::to_string(k) + " out of time order";
  }
  std::array<size_t, 2> k{};
  if (first_overlap(c, k))
    return "both feet in the air (left swing " + std::to_string(k[0]) + ", right swing " + std::to_string(k[1]) + ")";
  return {};
}

FootPose foot_pose(const std::vector<Stance>& s, double t, double lift_m) {
  FootPose p;
  if (s.empty()) return p;
  size_t k = 0;
  while (k + 1 < s.size() && s[k + 1].start_s <= t) ++k;
  p.footprint = s[k].footprint;
  if (t <= s[k].end_s || k + 1 == s.size()) return p;
  const Stance &a = s[k], &b = s[k + 1];
  const double u = (t - a.end_s) / std::max(b.start_s - a.end_s, 1e-9), w = smooth_step(u);
  p.footprint.at = a.footprint.at + w * (b.footprint.at - a.footprint.at);
  p.footprint.yaw_rad = a.footprint.yaw_rad + w * wrap(b.footprint.yaw_rad - a.footprint.yaw_rad);
  p.lift_m = lift_m * 64 * std::pow(u * (1 - u), 3);
  p.stance = false;
  return p;
}

}  // namespace retarget
