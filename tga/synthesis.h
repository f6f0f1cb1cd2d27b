// Synthesis from a TGA model (paper 2.3; docs/method.md s.5): key-poses on a
// target metric grid, fixed (centroids) or with variability (drawn inside
// the spheres with bone lengths kept), joined by natural cubic splines.
#pragma once
#include <cstdint>
#include <vector>

#include "tga/analysis.h"
#include "tga/random.h"
#include "tga/spline.h"

namespace tga {

// Fixed key-poses: the class centroids as they are (the paper's), or with
// every bone set to the model's length along the centroids' bone direction
// (averaged centroids shorten bones: 15-17 % on real dances, issue 17).
enum class BoneLengths { kept, centroids };

struct SynthesisOptions {
  bool variability = false;
  BoneLengths bones = BoneLengths::kept;
  uint64_t seed = 1;
  int max_attempts = 25;  // per chain and key-pose (paper 2.3.1)
};

// One centroid-relative TGA-20 pose per target grid point, plus one for the
// closing downbeat of the last cycle, and the centroid track there.
struct KeyPoses {
  std::vector<double> times;
  std::vector<std::array<Vec3, kTga20JointCount>> poses;
  std::vector<Vec3> centroid;
  std::vector<int> forced_per_cycle;  // joints set towards their centroid
  int forced = 0;
  int bridged_classes = 0;  // dropped classes filled from their neighbours
  uint64_t seed = 0;
};

// A copy of the model in which every dropped class (W' < W) of a joint is
// bridged: centroid and radius interpolated linearly in time between the
// nearest kept classes before and after it (cyclically).
TgaModel bridge_missing_classes(const TgaModel& model, int* bridged = nullptr);

// Walks every chain from the root and sets each bone to lengths[j] along
// its direction in the pose, then re-centres the pose on its centroid.
void keep_bone_lengths(std::array<Vec3, kTga20JointCount>& pose, const std::array<double, kTga20JointCount>& lengths);

// A key-pose with variability (paper 2.3.1) in class `cls` of the model's
// spheres: the root uniform in its sphere, each chain drawn up to
// max_attempts times, the fewest forced joints kept. Returns the forced.
int draw_key_pose(const TgaModel& model, int cls, int max_attempts, std::array<Vec3, kTga20JointCount>& pose, Rng& rng);
Vec3 uniform_in_ball(const ClassSphere& sphere, Rng& rng);

KeyPoses synthesize_key_poses(const TgaModel& model, const MetricGrid& target, const SynthesisOptions& options);

// Splines through the key-poses (each joint coordinate on its own, knots at
// the key-pose times), sampled at rate_hz from the first to the last knot.
// Positions are the key-poses plus the centroid track, lifted by the
// model's mean centroid height so the dancer stands on the floor.
Recording interpolate_key_poses(const KeyPoses& keys, const TgaModel& model, double rate_hz = 100);

// Constant-tempo beats for a number of cycles, from t = 0.
BeatList beats_for_cycles(double bpm, int beats_per_bar, int cycles);

}  // namespace tga
