// Tracking glitches: frames where a joint moves faster than a human can,
// or where a bone of the TGA-20 skeleton jumps in length (a marker swap or
// a lost marker), and their repair by interpolation.
#pragma once
#include <vector>

#include "tga/recording.h"

namespace tga {

struct GlitchReport {
  std::vector<int> frames;  // glitched frames, increasing
  int speed_frames = 0;     // of them, next to a joint moving faster than max_speed
  int bone_frames = 0;      // of them, where a TGA-20 bone's length jumps
  double fastest_mps = 0;   // the fastest joint speed in the recording
  int fastest_frame = -1, fastest_joint = -1;
};

// A human joint does not move faster than 8 m/s (a fast kick's foot is
// about 6): both frames of a faster step are glitched. On a TGA-20
// recording, a frame where a bone's length changes by more than
// max_bone_jump_m from the frame before is glitched too (marker-derived
// bones wobble slowly, by 1-3.5 cm over many frames; a swapped marker
// jumps). A marker off for a while is caught where it jumps, not between.
inline constexpr double kMaxHumanSpeedMps = 8.0;
GlitchReport find_glitches(const Recording& rec, double max_speed_mps = kMaxHumanSpeedMps,
                           double max_bone_jump_m = 0.05);

// Each run of glitched frames replaced by linear interpolation between the
// good frames on either side (held at the recording's ends). Returns how
// many frames were replaced.
int repair_glitches(Recording& rec, const std::vector<int>& frames);

}  // namespace tga
