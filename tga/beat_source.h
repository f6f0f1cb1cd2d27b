// Where a recording's beats come from (docs/method.md s.3): a beat file, a
// song, a constant tempo, or the motion itself. One decision shared by
// analyze, synth, eval, experiment, jobs and ginga dance: a song's beats
// are put on the motion's clock through its offset (a music-to-dance
// config.json) and, when the motion's own beats follow the song, through
// the fitted drift of the two clocks.
#pragma once
#include <cmath>
#include <string>

#include "tga/meter.h"

namespace tga {

enum class BeatOrigin { file, song, tempo, motion };

struct BeatSource {
  BeatOrigin origin = BeatOrigin::motion;
  std::string path;         // file or song
  double bpm = 0;           // tempo: constant from downbeat_s
  double downbeat_s = NAN;  // picks the downbeat (file, song) or starts the tempo; NaN: found
  double audio_offset_s =
      NAN;                 // song time of the motion's first frame; NaN: config.json of a music-to-dance folder, else 0
  bool sync_clock = true;  // song: fit the motion's clock to the song's
  double min_bpm = 60, max_bpm = 180;
};

// The source a beat path names: a song by its extension, else a beat file.
BeatSource beat_source_of_path(const std::string& path);

// The beats of `rec` (the recording read from `motion_path`) with their
// notes (what was tracked, how the clocks were fitted, which downbeat):
// validated inside the recording. Throws InputError for bad files and
// values, BeatsNotFound when a song or the motion gives no reliable beats.
BeatList beats_of_recording(const Recording& rec, const BeatSource& source, int beats_per_bar,
                            const std::string& motion_path);

// What to say when a tempo is unreliable, and how to give it instead.
std::string unreliable_tempo_verdict(const std::string& what, double confidence, bool from_motion);

}  // namespace tga
