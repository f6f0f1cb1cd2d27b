// Beats from a song (tga-method.md s.3: a beat source like annotations):
// aubio's beat tracker on the decoded audio (aubio's sources: libsndfile
// for wav/flac/ogg/aiff, libav for mp3), as the same BeatList, with tempo
// and confidence; aubio finds no downbeat, so --downbeat picks it (else
// the first beat, noted).
#pragma once
#include <cmath>
#include <string>

#include "tga/meter.h"

namespace tga {

// By extension: .wav .flac .ogg .oga .aif .aiff .mp3
bool is_audio_file(const std::string& path);

struct AudioBeats {
  BeatList beats;
  double bpm = 0;         // from the dominant beat period (one metrical level)
  double confidence = 0;  // aubio's, in [0, 1]
  double duration_s = 0;  // of the audio
  int samplerate = 0;
  double wall_s = 0;      // time the tracking took
};

// Throws InputError for unreadable files, silence, or no beats found.
AudioBeats track_beats_from_audio(const std::string& path, double downbeat_s = NAN);

// Beat-tracking F-measure (one-to-one matches within +-tolerance_s), the
// MIREX measure (70 ms).
double beat_f_measure(const std::vector<double>& reference, const std::vector<double>& estimated, double tolerance_s = 0.07);

}  // namespace tga
