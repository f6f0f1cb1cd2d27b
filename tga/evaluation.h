// Evaluation metrics: the paper's (section 3.2, as docs/method.md s.6 reads
// them) and the music-to-dance field's beat alignment and foot contact.
#pragma once
#include <array>
#include <vector>

#include "tga/recording.h"

namespace tga {

// `frames` frames at 100 Hz from t0 (interpolated), optionally relative to
// the body centroid: the view the paper's r and v compare.
Recording excerpt(const Recording& rec, double t0, int frames, bool centroid_relative);

// r (Eq. 7): each (joint, axis) series minus its own time mean, then one
// correlation over all (frame, joint, axis) values of the first `frames`
// frames of both (same joints, same rate).
double similarity_r(const Recording& a, const Recording& b, int frames);

// v (Eq. 8, as a variance): the sequence cut at the cycle boundaries
// (C + 1 times, C >= 2 complete cycles), each cycle resampled to `samples`
// points, the variance across cycles (C - 1) per (sample, joint, axis),
// averaged; mm^2.
double cycle_variance_mm2(const Recording& rec, const std::vector<double>& cycle_bounds, int samples = 100);

// e_i (Eq. 11): 1 - (mean over frames of the summed TGA-20 segment lengths)
// / (summed captured segment lengths, [j] = bone parent(j) -> j), in %.
double interpolation_error_percent(const Recording& tga20,
                                   const std::array<double, kTga20JointCount>& captured_lengths);

// Reduction (Eq. 10) per frame of the captured sequence: Dim_o / Dim_s =
// (20 * 3 * N) / (20 * S * W), so Reduction = factor * N.
double reduction_factor(int values_per_class, int classes);

// Motion beats: strict local minima of the kinetic velocity (mean joint
// speed), smoothed by a Gaussian of sigma 5 frames at 60 fps (83.3 ms), as
// in FACT / Bailando. Times on the recording's clock.
std::vector<double> motion_beats(const Recording& rec);

// Beat Alignment Score, exp(-d^2 / (2 sigma^2)) with d the distance to the
// nearest beat of the other kind and sigma = 3 frames at 60 fps (50 ms):
// FACT averages it over the motion beats, Bailando over the music beats.
struct BeatAlignment {
  double fact = 0;      // over motion beats
  double bailando = 0;  // over music beats
  int motion_beats = 0, music_beats = 0;
};
inline constexpr double kBeatAlignSigmaS = 0.05;
BeatAlignment beat_alignment(const std::vector<double>& motion_beats, const std::vector<double>& music_beats,
                             double sigma_s = kBeatAlignSigmaS);

// EDGE's Physical Foot Contact score (lower is better): at 30 fps, the mean
// over frames of min(ankle, toe) horizontal speed (m per frame) of the left
// foot times that of the right foot times the root's acceleration (vertical
// part clamped at >= 0) normalised by its maximum, times 10^4 as EDGE
// reports it.
double physical_foot_contact(const Recording& tga20);

}  // namespace tga
