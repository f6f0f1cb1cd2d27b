// Beats from a song (docs/method.md s.3: a beat source like annotations):
// the audio decoded by aubio's sources (libsndfile for wav/flac/ogg/aiff,
// libav for mp3), aubio's spectral flux as the onset strength, and the
// same tracker as beats from motion (tempo comb, dynamic programming,
// downbeat at the strongest bar position; --downbeat overrides) — aubio's
// own beat tracker switches metrical levels within a song.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "tga/meter.h"

namespace tga {

// By extension: .wav .flac .ogg .oga .aif .aiff .mp3
bool is_audio_file(const std::string& path);

struct AudioBeats {
  BeatList beats;
  double bpm = 0;         // least-squares slope of beat time over beat index
  double confidence = 0;  // the tempo comb's mean autocorrelation, in [0, 1]
  double duration_s = 0;  // of the audio
  int samplerate = 0;
  double wall_s = 0;  // time the tracking took
};

// A whole song decoded to mono at its own sample rate (aubio's sources).
// Throws InputError for missing, unreadable or empty files.
struct AudioSamples {
  std::vector<float> mono;
  int samplerate = 0;
  double duration_s() const { return samplerate > 0 ? static_cast<double>(mono.size()) / samplerate : 0; }
};
AudioSamples read_audio(const std::string& path);

// Throws InputError for unreadable files, silence, or no beats found.
AudioBeats track_beats_from_audio(const std::string& path, double downbeat_s = NAN, int beats_per_bar = 4,
                                  double min_bpm = 60, double max_bpm = 180);
// How many times this process decoded a song for track_beats_from_audio:
// its onset strength is kept per file (path, size, modification time), so
// a song tracked again is not decoded again unless it changed.
int songs_decoded_for_beats();

// A song's beats on a motion's clock: song time song_offset_s is the
// motion's first frame, at start_s on its own clock (a music-to-dance
// recording's clock is already its song's: offset and start are equal);
// only beats inside [start_s, end_s], the downbeat the first beat inside
// in the song's bar position.
BeatList beats_on_motion_clock(const BeatList& song, double song_offset_s, double start_s, double end_s,
                               int beats_per_bar);

// The linear map between a motion's clock and its song's, song time =
// offset_s + rate * motion time, fitted to beats on both: recorded motion
// clocks drift (the music-to-dance ones by about 1.5 % at their stated
// 25 fps). The fit puts the most motion beats within 70 ms of a song
// beat (rate within +-max_drift, offset within +-max_offset_s of the
// clocks as given), then refines by least squares over those pairs.
struct ClockFit {
  double rate = 1, offset_s = 0;
  int matched = 0, motion_beats = 0;  // motion beats within 70 ms of a song beat after the fit
  double residual_s = 0;              // rms over the matched pairs
  double drift_percent() const { return 100 * (rate - 1); }
  double to_song(double motion_s) const { return offset_s + rate * motion_s; }
  double to_motion(double song_s) const { return (song_s - offset_s) / rate; }
};
ClockFit fit_clock(const std::vector<double>& motion_beats, const std::vector<double>& song_beats,
                   double max_drift = 0.05, double max_offset_s = 2.0);

// Beat-tracking F-measure (one-to-one matches within +-tolerance_s), the
// MIREX measure (70 ms).
double beat_f_measure(const std::vector<double>& reference, const std::vector<double>& estimated,
                      double tolerance_s = 0.07);

}  // namespace tga
