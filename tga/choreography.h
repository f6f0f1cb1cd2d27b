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

// One bar of a recording on its metric grid.
struct ScoreBar {
  double start_s = 0, end_s = 0;      // its downbeat and the next
  double heading_rad = 0;             // mean facing over the bar (from the hips), about z
  Vec3 mean_centroid = Vec3::Zero();  // the body centroid's mean over the bar (absolute, m)
  // W + 1 key-poses (the closing downbeat last), centroid-relative and
  // turned by -heading; the centroid relative to mean_centroid, turned too.
  std::vector<Pose> poses;
  std::vector<Vec3> centroid;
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

// A movement unit: W + 1 classes (the last the closing downbeat) per joint
// and for the centroid track, from its k occurrences.
struct MovementUnit {
  int occurrences = 0;
  std::array<JointTopology, kTga20JointCount> joints;
  JointTopology centroid_track;
  double turn_rad = 0;          // mean heading change to the next bar
  Vec3 travel = Vec3::Zero();   // mean move of the centroid to the next bar, in the unit's heading frame
  std::vector<int> successors;  // units that followed it in the recordings (with repeats)
};

// One bar of a dance in the model: which unit, facing where, standing where.
struct DanceBar {
  int unit = 0;
  double heading_rad = 0;
  Vec3 mean_centroid = Vec3::Zero();
};

struct Dance {
  std::string source;
  std::vector<DanceBar> bars;
};

struct ChoreographyModel {
  static constexpr int kSchemaVersion = 1;
  std::string style;
  int beats_per_bar = 0, resolution = 0;
  double source_bpm = 0, centroid_height = 0;
  double join_distance_m = 0;  // bars closer than this to a unit's first occurrence joined it
  std::array<double, kTga20JointCount> segment_lengths{};
  std::vector<MovementUnit> units;
  std::vector<Dance> dances;  // one per recording analysed
  int classes() const { return beats_per_bar * resolution; }
  int bars() const;
  // Numbers the model stores: 4 per class sphere (centroid, radius), 5 per
  // unit (turn, travel, occurrences), 5 per bar (unit, heading, centroid).
  int numbers_stored() const;
};

// Join distance of a score: kJoinShare times the RMS spread of its
// key-poses about their mean pose (how far a bar may be from a unit).
constexpr double kJoinShare = 0.25;
double join_distance(const std::vector<const Score*>& scores);

// Units from the bars of one or more scores (same B and r): each bar joins
// the nearest unit whose first occurrence is within join_distance, else
// starts a new one. join_distance_m <= 0: join_distance(scores).
ChoreographyModel analyse_choreography(const std::vector<Score>& scores, const std::string& style,
                                       double join_distance_m = 0);

// How a vocabulary explains the bars of another score: per bar the nearest
// unit and its distance; matched within the model's join distance; r of
// the matched bars' key-poses against the unit's centroids (Eq. 7 on the grid).
struct VocabularyFit {
  std::vector<int> unit;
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

// The bars a synthesis of `bars` bars dances: the dance's own, then the
// walk (each next unit drawn among the observed successors of the last,
// heading and centroid carried on by its mean turn and travel), or the
// dance's closing pose held.
struct PlannedBar {
  DanceBar bar;
  bool held = false, walked = false;
};
std::vector<PlannedBar> plan_choreography(const ChoreographyModel& model, int bars,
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
