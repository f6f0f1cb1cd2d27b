// The unit search's work, counted (tga/unit_index.h): on a vocabulary that
// spreads out, the grid hands each search a bounded number of units
// however long the dance, so the grouping is linear in its length.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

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
