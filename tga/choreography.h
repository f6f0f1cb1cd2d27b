// Choreography models (docs/method.md s.5a; issue 17): a real dance is not
// one averaged cycle but a sequence of bars. The Score puts the recording's
// bars on the metric grid (W = B r key-poses per bar, centroid-relative, in
// the bar's own heading frame, plus the centroid track); bars that recur
// are grouped into movement units, each summarised by TGA class spheres
// over its occurrences (LDA within the unit, as the paper does per class);
// the dance is the sequence of units. Synthesis re-times the units onto any
// metric grid and returns the same tga::KeyPoses as the cycle model.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "tga/analysis.h"
#include "tga/synthesis.h"

namespace tga {

using Pose = std::array<Vec3, kTga20JointCount>;

// Where the meter splits a bar into two halves (a 4-beat bar into two
// 2-beat halves; 3-beat bars and 2-beat bars, whose half is one beat, do not).
constexpr bool meter_splits(int beats_per_bar) { return beats_per_bar >= 4 && beats_per_bar % 2 == 0; }

// One bar of a recording on its metric grid (or one half of it).
struct ScoreBar {
  double start_s = 0, end_s = 0;      // its downbeat and the next
  double heading_rad = 0;             // mean facing over the bar (from the hips), about z
  Vec3 mean_centroid = Vec3::Zero();  // the body centroid's mean over the bar (absolute, m)
  // W + 1 key-poses (the closing downbeat last), centroid-relative and
  // turned by -heading; the centroid relative to mean_centroid, turned too.
  std::vector<Pose> poses;
  std::vector<Vec3> centroid;
  // Where the meter splits: its two halves, each W/2 + 1 key-poses in its
  // own heading frame about its own mean centroid (empty otherwise).
  std::vector<ScoreBar> halves;
};

struct Score {
  int beats_per_bar = 0, resolution = 0;
  double bpm = 0, centroid_height = 0;
  std::string source;
  std::array<double, kTga20JointCount> segment_lengths{};
  std::vector<ScoreBar> bars;
  int classes() const { return beats_per_bar * resolution; }
};

// The recording's complete bars on the grid; every point inside it.
Score make_score(const Recording& tga20, const MetricGrid& grid);

// Heading-normalised, grid-aligned distance of two bars: the RMS over the
// W + 1 key-poses and 20 joints of the joint distance (m).
double bar_distance(const ScoreBar& a, const ScoreBar& b);

// A movement unit: a bar (beats = B) or a half-bar (beats = B/2); beats r
// + 1 classes (the last the closing downbeat) per joint and for the
// centroid track, from its k occurrences. In memory every unit holds W + 1
// classes: a half-bar unit's past its closing downbeat repeat that class,
// so code that walks W + 1 classes of any unit (retargeting's rescaling)
// stays in bounds; the model file stores its own classes only.
struct MovementUnit {
  int occurrences = 0;
  int beats = 0;
  std::array<JointTopology, kTga20JointCount> joints;
  JointTopology centroid_track;
  double turn_rad = 0;          // mean heading change to the next bar
  Vec3 travel = Vec3::Zero();   // mean move of the centroid to the next bar, in the unit's heading frame
  std::vector<int> successors;  // units that followed it in the recordings (with repeats)
  int key_poses(int resolution) const { return beats * resolution + 1; }
};

// One unit placed in a dance (a bar, or half of one for a half-bar unit):
// which unit, facing where, standing where (its own mean centroid).
struct DanceBar {
  int unit = 0;
  double heading_rad = 0;
  Vec3 mean_centroid = Vec3::Zero();
};

// The dance: its units in order, bar aligned (a half-bar unit is always
// one of two that fill a bar).
struct Dance {
  std::string source;
  std::vector<DanceBar> bars;
};

// The active vocabulary: a segment is compared with the kActiveUnits units
// danced most recently (matched or begun), in the order of the recordings
// (the bars and the half-bars each keep their own);
// a unit not danced while as many others were is closed, and a later bar
// like it begins a new unit. It bounds the search's work per bar whatever
// the dance's length (docs/method.md s.5a); a dance's own vocabulary is far
// smaller (the shared dances: 23-34 units each, 96 for three together).
constexpr int kActiveUnits = 512;

struct ChoreographyModel {
  // 3: the active vocabulary's size recorded (active_units); versions 1
  // (bar units only) and 2 (units carry their beats: half-bar units) are
  // read as such, with kActiveUnits.
  static constexpr int kSchemaVersion = 3;
  std::string style;
  int beats_per_bar = 0, resolution = 0;
  double source_bpm = 0, centroid_height = 0;
  double join_distance_m = 0;       // bars closer than this to a unit's first occurrence joined it
  int active_units = kActiveUnits;  // the active vocabulary's size the units were grouped with
  // Of the analysis, not stored (the model file has no report; 0 in a
  // model read): the bars and the half-bars that began a new unit although
  // a recently closed unit lay within the join distance (analyse_choreography).
  int reopened_bars = 0, reopened_halves = 0;
  std::array<double, kTga20JointCount> segment_lengths{};
  std::vector<MovementUnit> units;
  std::vector<Dance> dances;  // one per recording analysed
  int classes() const { return beats_per_bar * resolution; }
  int bars() const;                 // over all dances
  int dance_bars(int dance) const;  // bars of one dance (two half-bar units make one)
  int placed_units() const;         // entries of all dances
  // Numbers the model stores: 4 per class sphere (centroid, radius), 6 per
  // unit (beats, turn, travel, occurrences), 5 per placed unit (unit,
  // heading, centroid).
  int numbers_stored() const;
};

// A unit seen once has no spread across occurrences: its radius per joint
// and class is its local variability, kappa times the joint's local speed
// (the central difference of the class centroids, m per beat): the mean
// displacement of a timing error uniform within +-1/16 beat (kappa = 1/32
// beat), a time in beats rather than a share of the grid step. Measured
// on the recurring units (their radii over their local speeds): 0.03-0.05
// beat on C_2 and R_3, 0.003-0.008 on R_2 (docs/method.md s.5a).
constexpr double kLocalVariabilityBeats = 1.0 / 32;

// Join distance of a score: kJoinShare times the RMS spread of its
// key-poses about their mean pose (how far a bar may be from a unit).
constexpr double kJoinShare = 0.25;
double join_distance(const std::vector<const Score*>& scores);

// Units from the bars of one or more scores (same B and r): each bar joins
// the nearest active unit whose first occurrence is within join_distance,
// else starts a new one. Where the meter splits, the half-bars are grouped the
// same way, and a bar is danced as two half-bar units when no other bar is
// within join_distance of it (its unit is its own) while each of its halves
// is within join_distance of another half (anywhere in the recordings, its
// sibling included). A half-bar unit's spheres come from all the halves
// grouped in it. Units are numbered by first appearance in the dances.
// Bars without halves (a score whose halves were cleared) stay bars.
// join_distance_m <= 0: join_distance(scores).
// The search for the nearest unit: `indexed` computes the distance only to
// the active units a lower bound cannot rule out (tga/unit_index.h);
// `exhaustive` to every active unit (the reference the index is checked
// against). Both find the same units, and both read at most active_units
// units per segment: linear in the dance's length. A segment that begins a
// unit is also compared with the active_units units closed most recently
// (never danced again: after the active ones, those danced most recently),
// to count it in the model's reopened_bars or reopened_halves when one lies
// within join_distance (its unit is that closed unit's duplicate): exact
// while at most active_units units have closed, a lower bound beyond, at
// most as much work again. active_units < 1: std::invalid_argument.
enum class UnitSearch { indexed, exhaustive };
ChoreographyModel analyse_choreography(const std::vector<Score>& scores, const std::string& style,
                                       double join_distance_m = 0, UnitSearch search = UnitSearch::indexed,
                                       int active_units = kActiveUnits);

// One line on the segments that began a unit next to a closed one (the
// model's reopened_bars and reopened_halves), "" when there are none.
std::string closed_units_note(const ChoreographyModel& model);

// How a vocabulary explains the bars of another score: per bar the nearest
// bar unit, or the nearest pair of half-bar units (the RMS of the halves'
// distances) when that is nearer; matched within the model's join
// distance; r of the matched bars' key-poses against the units' centroids
// (Eq. 7 on the grid).
struct VocabularyFit {
  std::vector<int> unit;         // the bar unit, or the first half's unit
  std::vector<int> second_half;  // the second half's unit, -1 for a bar unit
  std::vector<double> distance_m;
  int matched = 0;
  double matched_r = 0;
  double share() const { return unit.empty() ? 0 : static_cast<double>(matched) / unit.size(); }
};
VocabularyFit explain_bars(const ChoreographyModel& vocabulary, const Score& other);

// ---- Which model fits.
enum class DanceModelKind { cycle, choreography };
std::string_view dance_model_kind_name(DanceModelKind kind);

struct ModelEvidence {
  DanceModelKind kind = DanceModelKind::cycle;
  int period_bars = 1;           // the lag (1..4 bars) the dance resembles itself best at
  double self_similarity_r = 0;  // r of the key-poses against themselves period_bars later
  double lda_kept_share = 0;     // points LDA keeps in the cycle model
  double chance_share = 0;       // 1 / W
  double empty_class_share = 0;  // classes the cycle model drops
  double cycle_r = 0;            // the cycle model's centroids against the key-poses, on the grid
  int bars = 0, units = 0;
  std::string line() const;  // the one-line verdict with its evidence
};
// Cyclic when the dance resembles itself at its period (r >= 0.45) and LDA
// keeps at least 2x chance; else a choreography. Measured (docs/method.md
// s.5a): the reference dancers 0.59-0.83 and 3.0-5.5x, the real dances
// 0.12-0.30 and 1.3-1.8x.
constexpr double kCyclicSelfSimilarity = 0.45, kCyclicKeptOverChance = 2.0;
ModelEvidence decide_model(const Score& score, const TgaModel& cycle, const ChoreographyModel& choreography);

// ---- Synthesis (docs/method.md s.5a).
// Past the end of the dance: continue by a seeded walk on the units'
// transition graph, or stop (the closing pose held to the end).
enum class Continuation { walk, stop };

struct ChoreographySynthesisOptions {
  bool variability = false;
  uint64_t seed = 1;
  int max_attempts = 25;
  int dance = 0;  // which recording's sequence
  Continuation continuation = Continuation::walk;
};

// The units a synthesis of `bars` bars dances: the dance's own, then the
// walk (each next unit drawn among the observed successors of the last
// that fit where it starts: a half-bar unit at mid-bar; heading and
// centroid carried on by its mean turn and travel), or the dance's closing
// pose held.
struct PlannedUnit {
  DanceBar bar;
  bool held = false, walked = false;
};
std::vector<PlannedUnit> plan_choreography(const ChoreographyModel& model, int bars,
                                           const ChoreographySynthesisOptions& options);

// One key-pose per target grid point plus the closing downbeat; bar i of
// the target dances bar i of the dance (then the walk, or the held pose).
// Bone lengths are the model's at every key-pose. walked_bars reports how
// many bars came from the walk.
KeyPoses synthesize_choreography(const ChoreographyModel& model, const MetricGrid& target,
                                 const ChoreographySynthesisOptions& options, int* walked_bars = nullptr);

// A TGA model that carries what interpolate_key_poses and retargeting read
// from a model (style, meter, bone lengths, centroid height, source), its
// classes those of unit 0.
TgaModel cycle_view(const ChoreographyModel& model);

// ---- Model file: YAML, versioned, lossless (17 significant digits).
std::string format_choreography_model(const ChoreographyModel& model);
ChoreographyModel parse_choreography_model(const std::string& yaml_text, const std::string& source);
ChoreographyModel load_choreography_model(const std::string& path);

// The 'format' field of a model file (either kind), InputError when absent.
std::string model_file_format(const std::string& yaml_text, const std::string& source);
constexpr const char* kChoreographyFormat = "ginga-choreography-model";
constexpr const char* kTgaModelFormat = "ginga-tga-model";

}  // namespace tga
