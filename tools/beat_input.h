// Command-line options that say where the beats come from: a file, a
// tempo, a song, or the motion itself; and how a song's clock is put on
// the motion's.
#pragma once
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "tga/tga.h"

namespace ginga_cli {

struct BeatInput {
  std::string file, audio;
  double bpm = 0;
  double downbeat = NAN;
  double audio_offset = NAN;  // where the motion's first frame is in the song (s); NaN: config.json of a music-to-dance folder, else 0
  bool estimate = false;
  bool sync_clock = true;
  double min_bpm = 60, max_bpm = 180;
  std::string beats_out;

  void add(CLI::App* cmd) {
    auto* f = cmd->add_option("--beats", file, "Beat annotations: one time per line, or a Sonic Visualiser CSV/TXT export; "
                                                "a '# clock: song' file (ginga beats SONG) is put on the motion's clock")
                  ->check(CLI::ExistingFile);
    auto* b = cmd->add_option("--bpm", bpm, "Constant tempo (needs --downbeat)")->check(CLI::Range(10.0, 400.0));
    auto* e = cmd->add_flag("--estimate-beats", estimate, "Estimate the beats from the motion (no music at hand)");
    auto* a = cmd->add_option("--audio", audio, "The song (.wav .flac .ogg .mp3): its beats tracked with aubio")->check(CLI::ExistingFile);
    f->excludes(b)->excludes(e)->excludes(a);
    b->excludes(e)->excludes(a);
    e->excludes(a);
    cmd->add_option("--audio-offset", audio_offset,
                    "With a song's beats: the song time (s) of the motion's first frame (default: a music-to-dance config.json, else 0)");
    cmd->add_flag("--sync-clock,!--no-sync-clock", sync_clock,
                  "With a song's beats: fit the motion's clock to the song's (drift and offset, from the motion's own beats) and "
                  "correct it (default on)");
    cmd->add_option("--downbeat", downbeat, "Time (s) of a first beat of a bar: with --bpm, or to pick the downbeat in --beats");
    cmd->add_option("--min-bpm", min_bpm, "Slowest tempo considered (songs and motion)")->capture_default_str()->check(CLI::Range(20.0, 400.0));
    cmd->add_option("--max-bpm", max_bpm, "Fastest tempo considered (songs and motion)")->capture_default_str()->check(CLI::Range(20.0, 400.0));
    cmd->add_option("--beats-out", beats_out, "Write the beats used (e.g. estimated ones, to correct in Sonic Visualiser)");
  }

  tga::BeatList load(const tga::Recording& rec, int beats_per_bar, const std::string& motion = "") const {
    const double t0 = tga::frame_time(rec, 0), t1 = tga::frame_time(rec, rec.frames() - 1);
    if (min_bpm >= max_bpm) throw CLI::ValidationError("--min-bpm", "must be below --max-bpm");
    tga::BeatList beats;
    if (!file.empty()) {
      beats = tga::read_beat_file(file, std::isnan(downbeat) ? std::nullopt : std::optional<double>(downbeat));
      if (beats.clock == tga::BeatClock::song) beats = song_on_motion_clock(rec, beats, beats_per_bar, motion);
    } else if (!audio.empty()) {
      const double offset = song_offset(motion);
      const tga::AudioBeats ab =
          tga::track_beats_from_audio(audio, std::isnan(downbeat) ? NAN : downbeat - t0 + offset, beats_per_bar, min_bpm, max_bpm);
      std::printf("beats: %zu tracked in %s: %.2f BPM, confidence %.2f; the motion starts %.2f s into the song\n", ab.beats.times.size(),
                  audio.c_str(), ab.bpm, ab.confidence, offset);
      beats = song_on_motion_clock(rec, ab.beats, beats_per_bar, motion);
    } else if (bpm > 0) {
      if (std::isnan(downbeat)) throw CLI::ValidationError("--bpm", "needs --downbeat T");
      beats = tga::constant_tempo_beats(bpm, downbeat, t1);
    } else if (estimate) {
      const auto est = tga::estimate_beats_from_motion(rec, beats_per_bar, min_bpm, max_bpm);
      for (const auto& n : est.beats.notes) std::printf("beats: %s\n", n.c_str());
      if (!est.reliable()) throw tga::BeatsNotFound(unreliable_verdict(motion, est.confidence, true));
      beats = est.beats;
      beats.notes.clear();
      if (!std::isnan(downbeat)) beats = tga::parse_beat_file(tga::format_beat_file(beats, beats_per_bar), beats.source, downbeat);
    } else {
      throw CLI::ValidationError("beats", "give --beats FILE, --audio SONG, --bpm X --downbeat T, or --estimate-beats");
    }
    tga::validate_beats(beats, beats_per_bar, t0, t1);
    for (const auto& n : beats.notes) std::printf("beats: %s\n", n.c_str());
    if (!beats_out.empty()) {
      tga::write_file_atomic(beats_out, tga::format_beat_file(beats, beats_per_bar));
      std::printf("beats: %zu written to %s\n", beats.times.size(), beats_out.c_str());
    }
    return beats;
  }

  // Below BeatEstimate::kReliableConfidence, or (motion) halves that disagree.
  static std::string unreliable_verdict(const std::string& what, double confidence, bool motion) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the tempo is unreliable (confidence %.2f; reliable from %.2f%s)", confidence,
                  tga::BeatEstimate::kReliableConfidence, motion ? " with both halves of the recording agreeing within 5 %" : "");
    return what + ": " + buf + "; give it: --bpm X --downbeat T, a beat file (--beats)" + (motion ? ", or the song (--audio)" : "") +
           ", or try another --min-bpm/--max-bpm";
  }

 private:
  double song_offset(const std::string& motion) const {
    return std::isnan(audio_offset) ? tga::music_to_dance_song_offset(motion) : audio_offset;
  }

  // The motion's clock fitted to the song's, and the motion's downbeat on
  // the song's clock when its body shows it (rise and fall).
  struct MotionSync {
    tga::ClockFit fit;
    double downbeat_song_s = NAN;
  };

  // A song's beats on the motion's clock: through --audio-offset (or
  // config.json), then, with --sync-clock, through the linear fit of the
  // motion's own beats to the song's (drift and offset).
  tga::BeatList song_on_motion_clock(const tga::Recording& rec, const tga::BeatList& song, int beats_per_bar, const std::string& motion) const {
    const double t0 = tga::frame_time(rec, 0), t1 = tga::frame_time(rec, rec.frames() - 1), offset = song_offset(motion);
    tga::BeatList warped = song;
    if (sync_clock) {
      if (const auto sync = fit_to_song(rec, song, beats_per_bar, offset)) {
        const tga::ClockFit& fit = sync->fit;
        for (double& t : warped.times) t = fit.to_motion(t);
        std::printf("clock: the motion's clock runs %.2f %% %s against the song's, %+.3f s off it at the first frame; %d of %d motion beats "
                    "within 70 ms of a song beat after the fit (rms %.0f ms); corrected (--no-sync-clock keeps the clocks as given)\n",
                    std::abs(fit.drift_percent()), fit.rate >= 1 ? "slow" : "fast", fit.to_song(offset) - offset, fit.matched,
                    fit.motion_beats, 1000 * fit.residual_s);
        if (!std::isnan(sync->downbeat_song_s) && std::isnan(downbeat)) take_downbeat(warped, sync->downbeat_song_s, song);
      }
    }
    return tga::beats_on_motion_clock(warped, offset, t0, t1, beats_per_bar);
  }

  // The song's downbeat moved to its beat nearest the body's (the song's
  // own is only its strongest beat of the bar); --downbeat still wins.
  static void take_downbeat(tga::BeatList& b, double song_s, const tga::BeatList& song) {
    size_t best = 0;
    for (size_t i = 1; i < song.times.size(); ++i)
      if (std::abs(song.times[i] - song_s) < std::abs(song.times[best] - song_s)) best = i;
    b.downbeat = static_cast<int>(best);
    char buf[120];
    std::snprintf(buf, sizeof buf, "downbeat: moved to the dancer's rise and fall, the song's beat at %.3f s", song.times[best]);
    b.notes.emplace_back(buf);
  }

  // The fit between the motion's beats (at song time via the offset) and
  // the song's; none when the motion has no reliable beats or they do not
  // follow the song (under half within 70 ms).
  std::optional<MotionSync> fit_to_song(const tga::Recording& rec, const tga::BeatList& song, int beats_per_bar, double offset) const {
    std::vector<double> motion;
    MotionSync sync;
    try {
      const auto est = tga::estimate_beats_from_motion(rec, beats_per_bar, min_bpm, max_bpm);
      if (!est.reliable()) throw tga::BeatsNotFound("confidence " + std::to_string(est.confidence));
      for (double t : est.beats.times) motion.push_back(t - tga::frame_time(rec, 0) + offset);
      if (est.downbeat_from_body) sync.downbeat_song_s = motion[static_cast<size_t>(est.beats.downbeat)];
    } catch (const std::exception& e) {
      std::printf("clock: not synchronised (no reliable beats in the motion: %s); clocks kept as given\n", e.what());
      return std::nullopt;
    }
    sync.fit = tga::fit_clock(motion, song.times);
    if (2 * sync.fit.matched < sync.fit.motion_beats) {
      std::printf("clock: not synchronised: only %d of %d motion beats follow the song's after the best linear fit; clocks kept as given\n",
                  sync.fit.matched, sync.fit.motion_beats);
      return std::nullopt;
    }
    if (!std::isnan(sync.downbeat_song_s)) sync.downbeat_song_s = sync.fit.to_song(sync.downbeat_song_s);
    return sync;
  }
};

}  // namespace ginga_cli
