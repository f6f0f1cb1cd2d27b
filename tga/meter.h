// The musical meter: beat lists from annotations, a tempo or the motion
// itself, and the metric grid they define (docs/method.md s.3, paper 2.2).
#pragma once
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tga/recording.h"

namespace tga {

// Which clock a beat file is on: a song's (beats tracked from audio: song
// time 0 is the song's start) or a motion's (the recording's frame times).
// Files without a "# clock:" header line are unstated, read as the motion's.
enum class BeatClock { unstated, motion, song };

// Beat instants in seconds on the recording's clock, with the first
// downbeat (beat 1 of a bar) marked.
struct BeatList {
  BeatClock clock = BeatClock::unstated;
  std::vector<double> times;
  int downbeat = 0;        // index into times
  std::string source;      // file or description, for messages
  std::vector<int> lines;  // line of each beat in its file (empty if none)
  std::vector<std::string> notes;
};

// One time per line, or Sonic Visualiser exports: "time", "time,label",
// "time<TAB>label", "time label", with or without a header line; '#'
// comments, "# clock: song" or "# clock: motion" the file's clock. Labels "bar.beat" or "beat" mark the downbeat (beat
// 1); else `downbeat_s` picks the beat nearest to it; else the first beat is it.
BeatList parse_beat_file(const std::string& text, const std::string& source, std::optional<double> downbeat_s);
BeatList read_beat_file(const std::string& path, std::optional<double> downbeat_s);
// "# clock: song|motion" (when stated), then "time<TAB>bar.beat" per line
// (beats before the downbeat are bar 0).
std::string format_beat_file(const BeatList& beats, int beats_per_bar);

// Constant tempo from the downbeat to end_s.
BeatList constant_tempo_beats(double bpm, double downbeat_s, double end_s);

// Beats estimated from the motion when no music is at hand. Two onset
// signals: the body's speed dips and its feet landing (a foot coming to
// rest, the weight arriving on it). The beat period in [min_bpm, max_bpm]
// is the one whose bar of beats_per_bar beats the body repeats on (a
// rumba's 3 steps a bar are not 3 beats); among its octaves in the range,
// the one the speed dips repeat on most (a period under 67 BPM read as two
// beats). Beats by dynamic programming on both signals (a tight grid:
// the tempo may drift slowly), always inside the range. Downbeat: the
// lowest pelvis of the bar when the body rises and falls 3 cm or more with
// the bar (waltz), else the bar position with the strongest accent. The
// notes say which level was chosen and why. confidence in [0, 1]: the
// mean autocorrelation of both signals over the bar's beats, the bar and
// two bars. The verdict (reliable()): confidence at least 0.05 and both
// halves of the recording giving the tempo within 5 % (a body moving at
// random gives a different one in each). Throws BeatsNotFound when
// nothing repeats at any tempo in the range.
struct BeatEstimate {
  BeatList beats;
  double bpm = 0;
  double confidence = 0;
  bool downbeat_from_body = false;  // from motion: the downbeat from the rise and fall, not the strongest accent
  bool halves_agree = true;         // from motion: both halves give the tempo within 5 % (or too short to tell)
  // The verdict: a tempo below this confidence, or whose halves disagree, is unreliable.
  bool reliable() const { return confidence >= kReliableConfidence && halves_agree; }
  static constexpr double kReliableConfidence = 0.05;
};

// No beat found in the tempo range asked for (exit 1 in ginga, not an input error).
class BeatsNotFound : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
BeatEstimate estimate_beats_from_motion(const Recording& tga20, int beats_per_bar, double min_bpm = 60,
                                        double max_bpm = 180);

// The beat tracker of songs: tempo from the comb of the onset strength's
// autocorrelation in [min_bpm, max_bpm], beats by dynamic programming
// (Ellis 2007) against the local period (8-beat windows, within 15 % of
// the whole's), always inside the range; downbeat at the strongest bar
// position. Throws BeatsNotFound when nothing repeats in the range.
// onset: one value per frame at rate_hz (larger = more of a beat), the
// first frame at start_s. slow_period_is_two_beats: a period under 67 BPM
// is read as two beats (dancers' bodies repeat every two beats).
BeatEstimate beats_from_onset_strength(const std::vector<double>& onset, double rate_hz, double start_s,
                                       int beats_per_bar, double min_bpm, double max_bpm, bool slow_period_is_two_beats,
                                       const std::string& source);
// Tempo of a beat list: least-squares slope of beat time over beat index.
double beat_list_bpm(const std::vector<double>& times);
// s minus its mean over +-half samples (running, linear time).
std::vector<double> above_local_mean(const std::vector<double>& s, int half);

// Throws InputError (naming the beat's line) for beats that are not finite
// and increasing, fewer than one bar from the downbeat, or outside
// [start_s, end_s].
void validate_beats(const BeatList& beats, int beats_per_bar, double start_s, double end_s);

// Time points of the metric classes: every beat interval split into
// `resolution` equal parts; W = beats_per_bar * resolution classes per
// cycle, class 0 on the downbeat; only complete cycles from the downbeat.
struct MetricGrid {
  int beats_per_bar = 0;
  int resolution = 0;
  int cycles = 0;
  std::vector<double> times;       // cycles * W points, in time order
  std::vector<int> metric_class;   // class of each point, 0..W-1
  std::vector<double> beat_times;  // beats of the complete cycles, closing downbeat included
  int classes() const { return beats_per_bar * resolution; }
  double mean_bpm() const;  // over the cycles covered
};
MetricGrid make_metric_grid(const BeatList& beats, int beats_per_bar, int resolution);

// Positions of every joint at time t (linear between frames); the time of
// frame f is source.start_time_s + f / frame_rate_hz.
void positions_at(const Recording& rec, double t, std::vector<Vec3>& out);
double frame_time(const Recording& rec, int frame);

// The instant at the same metrical position (beat number + phase) on
// another beat list, both starting on a downbeat: how a captured dance is
// shown in step with its re-timed synthesis. Before the first or after the
// last beat of `from`, its nearest interval is extended; past the whole
// bars of `to`, the position wraps by them. Both need 2+ beats.
double same_metrical_position(double t, const std::vector<double>& from, const std::vector<double>& to,
                              int beats_per_bar);

}  // namespace tga
