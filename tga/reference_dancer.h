// Procedural reference dancers: a jointed TGA-20 skeleton with human
// proportions driven by joint angles, so a fresh checkout has real dances
// to run and tests have a known ground truth (beat times, bar length).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tga/bvh.h"
#include "tga/meter.h"

namespace tga {

enum class DanceStyle { samba, charleston, waltz };
std::optional<DanceStyle> parse_dance_style(std::string_view name);
std::string_view dance_style_name(DanceStyle style);
int default_beats_per_bar(DanceStyle style);  // samba 2, Charleston 4, waltz 3
double default_bpm(DanceStyle style);         // samba 80, Charleston 111, waltz 87

struct ReferenceDanceSpec {
  DanceStyle style = DanceStyle::samba;
  double bpm = 0;  // 0: the style's default
  double seconds = 20;
  uint64_t seed = 1;
  double variation = 1.0;  // 0: exactly periodic; 1: captured-like spread in space and timing
  double frame_rate_hz = 100;
  double first_downbeat_s = 0.25;
};

struct ReferenceDance {
  BvhClip clip;    // centimetres, y up (as BVH files usually are)
  BeatList beats;  // exact beats of the music, seconds; downbeat first
  int beats_per_bar = 2;
  double bpm = 0;
  uint64_t seed = 0;
};

ReferenceDance make_reference_dance(const ReferenceDanceSpec& spec);

}  // namespace tga
