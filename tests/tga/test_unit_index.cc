// The unit search's work, counted (tga/unit_index.h): on a vocabulary that
// spreads out, the grid hands each search a bounded number of units
// however long the dance; on one that does not (a varied cycle, a unit per
// bar), the active vocabulary bounds it; either way the grouping is linear
// in the dance's length.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "tga/choreography.h"
#include "tga/random.h"
#include "tga/unit_index.h"

namespace {

constexpr double kJoin = 0.05;  // m

// n segments of two key-poses, every joint of segment i at the same point
// of a line through the joints' rest offsets: segment i sits at
// `spacing` x (i mod period) along it.
std::vector<std::vector<tga::Pose>> line_segments(int n, int period, double spacing) {
  std::vector<std::vector<tga::Pose>> out(static_cast<size_t>(n), std::vector<tga::Pose>(2));
  for (int i = 0; i < n; ++i)
    for (auto& pose : out[static_cast<size_t>(i)])
      for (int j = 0; j < tga::kTga20JointCount; ++j)
        pose[static_cast<size_t>(j)] = tga::Vec3(0.1 * j + spacing * (i % period), 0.02 * j, 1.0);
  return out;
}

// The greedy grouping's use of the index: a segment no candidate lies
// within the join distance of starts a unit. Returns the units made.
int group(const std::vector<std::vector<tga::Pose>>& segments) {
  std::vector<const std::vector<tga::Pose>*> ptrs;
  for (const auto& s : segments) ptrs.push_back(&s);
  tga::UnitIndex index(ptrs, kJoin);
  int units = 0;
  for (size_t i = 0; i < segments.size(); ++i)
    if (index.candidates(i).empty()) index.add(i, units++);
  return units;
}

}  // namespace

TEST_CASE("Unit search: per search, the units read stay bounded as the dance grows", "[choreography][index]") {
  for (int n : {60, 240, 960}) {
    // All distinct, 3 join distances apart: a unit per segment, and each
    // search reads at most its own cell and the two beside it on the line.
    tga::unit_search_counts() = {};
    CHECK(group(line_segments(n, n, 3 * kJoin)) == n);
    const tga::UnitSearchCounts c = tga::unit_search_counts();
    CHECK(c.segments == n);
    CHECK(c.bounds <= 3 * c.segments);
    CHECK(c.candidates == 0);  // none within the join distance
  }
}

TEST_CASE("Unit search: a repeating dance finds its units, one candidate per search", "[choreography][index]") {
  tga::unit_search_counts() = {};
  CHECK(group(line_segments(400, 10, 3 * kJoin)) == 10);
  const tga::UnitSearchCounts c = tga::unit_search_counts();
  CHECK(c.segments == 400);
  CHECK(c.bounds <= 3 * c.segments);
  CHECK(c.candidates == 390);  // every repeat: exactly its own unit
}

TEST_CASE("Unit search: the closed tier's searches are counted apart from the segments'", "[choreography][index]") {
  // The bench reads the work per segment: a segment that begins a unit
  // also searches the closed units, which must not count as a second
  // segment.
  const auto segments = line_segments(4, 4, 3 * kJoin);
  std::vector<const std::vector<tga::Pose>*> ptrs;
  for (const auto& s : segments) ptrs.push_back(&s);
  tga::UnitIndex index(ptrs, kJoin);
  index.add(0, 0);
  index.close(0);
  tga::unit_search_counts() = {};
  CHECK(index.candidates(1).empty());
  CHECK(index.candidates(0, tga::UnitIndex::Tier::closed).size() == 1);
  CHECK(index.candidates(1, tga::UnitIndex::Tier::closed).empty());
  const tga::UnitSearchCounts c = tga::unit_search_counts();
  CHECK(c.segments == 1);
  CHECK(c.closed_searches == 2);
  CHECK(c.candidates == 1);
}

TEST_CASE("Unit search: units within the join distance are all handed back", "[choreography][index]") {
  // Spaced half a join distance: each segment's neighbours within the join
  // distance are candidates (the bound never exceeds the distance).
  const auto segments = line_segments(9, 9, kJoin / 2);
  std::vector<const std::vector<tga::Pose>*> ptrs;
  for (const auto& s : segments) ptrs.push_back(&s);
  tga::UnitIndex index(ptrs, kJoin);
  for (size_t i = 0; i < segments.size(); ++i) index.add(i, static_cast<int>(i));
  std::vector<int> found;
  for (const auto& c : index.candidates(4)) found.push_back(c.unit);
  CHECK(found == std::vector<int>{2, 3, 4, 5, 6});
}

namespace {

// A score like the bench's reference samba (2-beat bars, half-beat: 5
// key-poses): every bar one cycle of 18 movements (each a few joints
// swinging along a fixed direction, a phase of its own), their amplitudes
// drawn per bar about 1 with a spread of 0.45 as the samba's gains are. No
// bar lies within the join distance of another (a unit per bar), and all
// lie within a few join distances of each other, so no grid separates them.
tga::Score varied_cycle(int bars, uint64_t seed) {
  constexpr int kMovements = 18, kPoses = 5;
  tga::Rng rng(seed);
  std::vector<tga::Vec3> direction(kMovements);
  for (tga::Vec3& d : direction) d = tga::Vec3(rng.normal(), rng.normal(), rng.normal()).normalized() * 0.1;
  tga::Score s;
  s.beats_per_bar = 2, s.resolution = 2, s.source = "varied.csv";
  for (int b = 0; b < bars; ++b) {
    tga::ScoreBar bar;
    std::vector<double> gain(kMovements);
    for (double& g : gain) g = 1 + 0.45 * rng.normal();
    for (int m = 0; m < kPoses; ++m) {
      tga::Pose p;
      for (int j = 0; j < tga::kTga20JointCount; ++j) p[static_cast<size_t>(j)] = tga::Vec3(0, 0, 0.05 * j);
      for (int c = 0; c < kMovements; ++c)
        for (int j = c % 10; j < tga::kTga20JointCount; j += 10)
          p[static_cast<size_t>(j)] += gain[static_cast<size_t>(c)] * std::sin(M_PI * m / 2 + c) * direction[c];
      bar.poses.push_back(p);
      bar.centroid.push_back(tga::Vec3::Zero());
    }
    bar.start_s = b, bar.end_s = b + 1;
    s.bars.push_back(bar);
  }
  return s;
}

// The bounds the grouping of the first `bars` bars evaluates.
long bounds_of(const tga::Score& score, size_t bars, size_t* units = nullptr) {
  tga::Score prefix = score;
  prefix.bars.resize(bars);
  tga::unit_search_counts() = {};
  const size_t n = tga::analyse_choreography({prefix}, "varied", 0.0).units.size();
  if (units) *units = n;
  return tga::unit_search_counts().bounds;
}

}  // namespace

TEST_CASE("Unit search: a unit per bar, and still the same work per bar however long the dance",
          "[choreography][index]") {
  // Four active vocabularies of bars: the work of the fourth quarter is
  // that of the third (a search whose work grew with the vocabulary would
  // do 7/5 of it: its units read in proportion to the bars before).
  const int quarter = tga::kActiveUnits;
  const tga::Score s = varied_cycle(4 * quarter, 7);
  size_t units = 0;
  const long half = bounds_of(s, 2 * quarter), three = bounds_of(s, 3 * quarter),
             all = bounds_of(s, 4 * quarter, &units);
  INFO(units << " units; bounds " << half << ", " << three << ", " << all);
  CHECK(units > static_cast<size_t>(3.6 * quarter));  // a unit per bar (nearly), as on the samba
  CHECK(three - half > 0);
  const double growth = static_cast<double>(all - three) / static_cast<double>(three - half);
  CHECK(growth > 0.87);
  CHECK(growth < 1.15);
  // At most the active vocabulary is read per bar, and as many recently
  // closed units for a bar that begins a unit (to count those next to one).
  CHECK(all <= static_cast<long>(4 * quarter) * 2 * tga::kActiveUnits);
}
