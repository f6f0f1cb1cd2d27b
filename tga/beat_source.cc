#include "tga/beat_source.h"

#include <cstdio>
#include <optional>

#include "tga/audio_beats.h"
#include "tga/error.h"
#include "tga/position_io.h"

namespace tga {

namespace {

std::string printed(const char* format, auto... values) {
  char buf[400];
  std::snprintf(buf, sizeof buf, format, values...);
  return buf;
}

double song_offset(const BeatSource& s, const std::string& motion_path) {
  return std::isnan(s.audio_offset_s) ? music_to_dance_song_offset(motion_path) : s.audio_offset_s;
}

// The fit between the motion's beats (at song time via the offset) and the
// song's, and the motion's downbeat on the song's clock when its body shows
// it (rise and fall); none when the motion has no reliable beats or they do
// not follow the song (under half within 70 ms).
struct MotionSync {
  ClockFit fit;
  double downbeat_song_s = NAN;
};

std::optional<MotionSync> fit_to_song(const Recording& rec, const BeatList& song, int beats_per_bar, double offset,
                                      const BeatSource& s, std::vector<std::string>& notes) {
  MotionSync sync;
  std::vector<double> motion;
  try {
    const BeatEstimate est = estimate_beats_from_motion(rec, beats_per_bar, s.min_bpm, s.max_bpm);
    if (!est.reliable()) throw BeatsNotFound("confidence " + std::to_string(est.confidence));
    for (double t : est.beats.times) motion.push_back(t - frame_time(rec, 0) + offset);
    if (est.downbeat_from_body) sync.downbeat_song_s = motion[static_cast<size_t>(est.beats.downbeat)];
  } catch (const BeatsNotFound& e) {
    notes.push_back(std::string("clock: not synchronised (no reliable beats in the motion: ") + e.what() +
                    "); clocks kept as given");
    return std::nullopt;
  }
  sync.fit = fit_clock(motion, song.times);
  if (2 * sync.fit.matched < sync.fit.motion_beats) {
    notes.push_back(
        printed("clock: not synchronised: only %d of %d motion beats follow the song's after the best linear fit; "
                "clocks kept as given",
                sync.fit.matched, sync.fit.motion_beats));
    return std::nullopt;
  }
  if (!std::isnan(sync.downbeat_song_s)) sync.downbeat_song_s = sync.fit.to_song(sync.downbeat_song_s);
  return sync;
}

// The song's downbeat moved to its beat nearest the body's (the song's own
// is only its strongest beat of the bar).
void take_downbeat(BeatList& b, double song_s, const BeatList& song, std::vector<std::string>& notes) {
  size_t best = 0;
  for (size_t i = 1; i < song.times.size(); ++i)
    if (std::abs(song.times[i] - song_s) < std::abs(song.times[best] - song_s)) best = i;
  b.downbeat = static_cast<int>(best);
  notes.push_back(
      printed("downbeat: moved to the dancer's rise and fall, the song's beat at %.3f s", song.times[best]));
}

// A song's beats on the motion's clock: through the offset, then (sync_clock)
// through the linear fit of the motion's own beats to the song's.
BeatList song_on_motion_clock(const Recording& rec, const BeatList& song, int beats_per_bar,
                              const std::string& motion_path, const BeatSource& s) {
  const double t0 = frame_time(rec, 0), t1 = frame_time(rec, rec.frames() - 1), offset = song_offset(s, motion_path);
  BeatList warped = song;
  std::vector<std::string> notes;
  if (s.sync_clock) {
    if (const auto sync = fit_to_song(rec, song, beats_per_bar, offset, s, notes)) {
      const ClockFit& fit = sync->fit;
      for (double& t : warped.times) t = fit.to_motion(t);
      notes.push_back(
          printed("clock: the motion's clock runs %.2f %% %s against the song's, %+.3f s off it at the first frame; %d "
                  "of %d motion beats "
                  "within 70 ms of a song beat after the fit (rms %.0f ms); corrected (--no-sync-clock keeps the "
                  "clocks as given)",
                  std::abs(fit.drift_percent()), fit.rate >= 1 ? "slow" : "fast", fit.to_song(offset) - offset,
                  fit.matched, fit.motion_beats, 1000 * fit.residual_s));
      if (!std::isnan(sync->downbeat_song_s) && std::isnan(s.downbeat_s))
        take_downbeat(warped, sync->downbeat_song_s, song, notes);
    }
  }
  BeatList on_motion = beats_on_motion_clock(warped, offset, t0, t1, beats_per_bar);
  notes.insert(notes.end(), on_motion.notes.begin(), on_motion.notes.end());
  on_motion.notes = std::move(notes);
  return on_motion;
}

BeatList beats_of_song(const Recording& rec, const BeatSource& s, int beats_per_bar, const std::string& motion_path) {
  const double offset = song_offset(s, motion_path);
  const double downbeat = std::isnan(s.downbeat_s) ? NAN : s.downbeat_s - frame_time(rec, 0) + offset;
  const AudioBeats ab = track_beats_from_audio(s.path, downbeat, beats_per_bar, s.min_bpm, s.max_bpm);
  BeatList beats = song_on_motion_clock(rec, ab.beats, beats_per_bar, motion_path, s);
  beats.notes.insert(beats.notes.begin(),
                     printed("%zu tracked in %s: %.2f BPM, confidence %.2f; the motion starts %.2f s into the song",
                             ab.beats.times.size(), s.path.c_str(), ab.bpm, ab.confidence, offset));
  return beats;
}

BeatList beats_of_motion(const Recording& rec, const BeatSource& s, int beats_per_bar, const std::string& motion_path) {
  const BeatEstimate est = estimate_beats_from_motion(rec, beats_per_bar, s.min_bpm, s.max_bpm);
  if (!est.reliable()) throw BeatsNotFound(unreliable_tempo_verdict(motion_path, est.confidence, true));
  BeatList beats = est.beats;
  if (!std::isnan(s.downbeat_s)) {
    std::vector<std::string> notes = beats.notes;
    beats = parse_beat_file(format_beat_file(beats, beats_per_bar), beats.source, s.downbeat_s);
    beats.notes = std::move(notes);
  }
  return beats;
}

// A constant tempo from the downbeat; without one, from the downbeat the
// motion shows at that tempo (+-3 %), else from the first frame.
BeatList beats_of_tempo(const Recording& rec, const BeatSource& s, int beats_per_bar) {
  const double t0 = frame_time(rec, 0), t1 = frame_time(rec, rec.frames() - 1);
  if (!(s.bpm >= 10 && s.bpm <= 400))
    throw InputError(rec.source.path, 0, "a tempo in [10, 400] BPM is needed, got " + std::to_string(s.bpm));
  std::string note;
  double downbeat = s.downbeat_s;
  if (std::isnan(downbeat)) {
    try {
      const BeatEstimate est = estimate_beats_from_motion(rec, beats_per_bar, 0.97 * s.bpm, 1.03 * s.bpm);
      downbeat = est.beats.times.at(static_cast<size_t>(est.beats.downbeat));
      const double bar_s = beats_per_bar * 60 / s.bpm;
      downbeat -= bar_s * std::floor((downbeat - t0) / bar_s);  // the first whole bar
      note = printed("downbeat: %.3f s, the motion's own phase at %.2f BPM (confidence %.2f)", downbeat, s.bpm,
                     est.confidence);
    } catch (const BeatsNotFound&) {
      downbeat = t0;
      note = "downbeat: the first frame (the motion shows no beat at this tempo; give the downbeat's time to move it)";
    }
  }
  BeatList beats = constant_tempo_beats(s.bpm, downbeat, t1);
  if (!note.empty()) beats.notes.push_back(note);
  return beats;
}

}  // namespace

BeatSource beat_source_of_path(const std::string& path) {
  BeatSource s;
  s.origin = is_audio_file(path) ? BeatOrigin::song : BeatOrigin::file;
  s.path = path;
  return s;
}

BeatList beats_of_recording(const Recording& rec, const BeatSource& s, int beats_per_bar,
                            const std::string& motion_path) {
  if (!(s.min_bpm < s.max_bpm))
    throw InputError(motion_path, 0, "the slowest tempo considered must be below the fastest");
  const double t0 = frame_time(rec, 0), t1 = frame_time(rec, rec.frames() - 1);
  BeatList beats;
  switch (s.origin) {
    case BeatOrigin::file:
      beats = read_beat_file(s.path, std::isnan(s.downbeat_s) ? std::nullopt : std::optional<double>(s.downbeat_s));
      if (beats.clock == BeatClock::song) beats = song_on_motion_clock(rec, beats, beats_per_bar, motion_path, s);
      break;
    case BeatOrigin::song: beats = beats_of_song(rec, s, beats_per_bar, motion_path); break;
    case BeatOrigin::tempo: beats = beats_of_tempo(rec, s, beats_per_bar); break;
    case BeatOrigin::motion: beats = beats_of_motion(rec, s, beats_per_bar, motion_path); break;
  }
  validate_beats(beats, beats_per_bar, t0, t1);
  return beats;
}

std::string unreliable_tempo_verdict(const std::string& what, double confidence, bool from_motion) {
  return what +
         printed(": the tempo is unreliable (confidence %.2f; reliable from %.2f%s)", confidence,
                 BeatEstimate::kReliableConfidence,
                 from_motion ? " with both halves of the recording agreeing within 5 %" : "") +
         "; give it: --bpm X --downbeat T, a beat file (--beats)" + (from_motion ? ", or the song (--audio)" : "") +
         ", or try another --min-bpm/--max-bpm";
}

}  // namespace tga
