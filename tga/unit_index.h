// The candidate search of the movement-unit grouping (choreography.h,
// docs/method.md s.5a). Grouping compares each segment (a bar's or a
// half-bar's key-poses) with the first occurrences of the active units
// (ActiveUnits, below: at most kActiveUnits, so the work per segment is
// bounded however long the dance; against a whole vocabulary that grows
// a unit per bar, as on a varied dance, it would grow with the square of
// the dance). Here the exact distance is computed only for the units a
// cheap lower bound of it cannot rule out:
// - the bound: the distance of the two segments' projections on a few
//   principal components of the segments (an orthonormal projection
//   never lengthens a difference, so it never exceeds the RMS distance);
// - the index: units filed in a grid over the four leading components,
//   cells one join distance wide, numbered within the segments' own
//   range; a segment reads its own cell and a neighbour only while the
//   squared gaps to the neighbours' boxes stay within the join distance
//   (on a dance whose bars all lie within a few join distances of each
//   other, still a share of the units: docs/method.md s.5a).
// The components only decide how much is pruned, never what is found:
// the units found are those of the exhaustive search, bit for bit.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <deque>
#include <set>
#include <unordered_map>
#include <utility>
#include <vector>

#include "tga/choreography.h"

namespace tga {

// The search's work, counted per thread (the analysis runs one grouping
// per thread): what makes it linear or not, measured without a clock.
struct UnitSearchCounts {
  long segments = 0;         // segments searched for their unit (the active tier's searches)
  long closed_searches = 0;  // the closed tier's searches (segments that begin a unit)
  // Over both tiers' searches:
  long cells = 0;       // grid cells looked up
  long bounds = 0;      // lower bounds evaluated (units read from the grid's cells)
  long candidates = 0;  // units handed back: at most one exact distance each
};
// This thread's counts since it started or since the caller reset them.
UnitSearchCounts& unit_search_counts();

class UnitIndex {
 public:
  // segments: every segment's key-poses (one count for all); radius: the
  // largest distance ever asked about (the join distance).
  UnitIndex(const std::vector<const std::vector<Pose>*>& segments, double radius);

  struct Candidate {
    int unit = 0;
    double bound_m = 0;  // a lower bound of the RMS distance to the unit's first occurrence
  };
  // The units filed: the active ones, searched for a segment's unit, and
  // the recently closed ones, searched only to count the segments that
  // begin a unit next to one (ActiveUnits).
  enum class Tier { active, closed };
  // The units of a tier whose bound from segment s does not exceed the
  // radius (with a margin over rounding), in increasing order.
  const std::vector<Candidate>& candidates(size_t segment, Tier tier = Tier::active);
  // Segment s is the first occurrence of a new unit (active).
  void add(size_t segment, int unit);
  // The active unit is closed (moves to the closed tier).
  void close(int unit);
  // The closed unit is no longer searched at all.
  void forget(int unit);

  int components() const { return components_; }
  int grid_dims() const { return grid_dims_; }
  // True when `bound_m` proves the distance exceeds `distance_m`, rounding included.
  static bool rules_out(double bound_m, double distance_m) { return bound_m > distance_m * (1 + 1e-7) + 1e-12; }

 private:
  void make_grid(double cell_m);
  double coordinate(size_t segment, int k) const {
    return projection_[segment * static_cast<size_t>(components_) + static_cast<size_t>(k)];
  }
  double bound(size_t a, size_t b, double limit2) const;  // INFINITY once its square exceeds limit2
  // Reads the cells about the segment's own from grid dimension k on
  // (key: the cell's number so far), the squared gaps so far `gap2`.
  using Cells = std::unordered_map<uint64_t, std::vector<int>>;  // a cell's number: its units
  void visit(const Cells& cells, size_t segment, int k, uint64_t key, double gap2, double limit2);
  Cells& cells(Tier tier) { return cells_[tier == Tier::closed]; }
  void unfile(Tier tier, int unit);  // the unit's cell in the tier no longer holds it

  double radius_ = 0, cell_m_ = 0;
  int components_ = 0, grid_dims_ = 0;
  std::vector<double> projection_;  // per segment, `components_` coordinates (m)
  // The grid: per dimension its least cell, its count of cells and its
  // stride in a cell's number; per segment its cell in each dimension.
  std::vector<double> lowest_cell_;
  std::vector<int64_t> extent_, cell_;
  std::vector<uint64_t> stride_;
  std::vector<size_t> first_;   // per unit, its first occurrence
  std::array<Cells, 2> cells_;  // per tier
  std::vector<uint64_t> key_;   // per unit, its cell's number
  std::vector<Candidate> found_;
};

// The active vocabulary of the grouping (choreography.h): the `capacity`
// units danced most recently, the only ones a segment is compared with;
// and the `capacity` units closed most recently (a closed unit is never
// danced again), compared only with a segment that begins a unit, to
// count those that begin one next to a closed unit. Both searches keep
// it, so they still find the same units and count the same segments.
class ActiveUnits {
 public:
  explicit ActiveUnits(int capacity) : capacity_(static_cast<size_t>(std::max(1, capacity))) {}
  // What dancing a unit changed: the unit closed to make room for it, and
  // the closed unit that closing it pushed out of the closed ones (-1: none).
  struct Change {
    int closed = -1, forgotten = -1;
  };
  // The unit (new or matched) is danced by segment s, the segments in order.
  Change dance(int unit, size_t segment);
  const std::set<int>& units() const { return units_; }               // in increasing order
  const std::deque<int>& recently_closed() const { return closed_; }  // in the order they closed

 private:
  size_t capacity_;
  std::vector<size_t> last_;                     // per unit, the last segment that danced it
  std::set<std::pair<size_t, int>> by_recency_;  // (last segment, unit) of the active units
  std::set<int> units_;
  std::deque<int> closed_;
};

}  // namespace tga
