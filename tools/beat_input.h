// Command-line options that say where the beats come from: a file, a
// tempo, or the motion itself.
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
  double audio_offset = NAN;  // where the motion's t = 0 is in the song (s); NaN: config.json of a music-to-dance folder, else 0
  bool estimate = false;
  double min_bpm = 60, max_bpm = 180;
  std::string beats_out;

  void add(CLI::App* cmd) {
    auto* f = cmd->add_option("--beats", file, "Beat annotations: one time per line, or a Sonic Visualiser CSV/TXT export")
                  ->check(CLI::ExistingFile);
    auto* b = cmd->add_option("--bpm", bpm, "Constant tempo (needs --downbeat)")->check(CLI::Range(10.0, 400.0));
    auto* e = cmd->add_flag("--estimate-beats", estimate, "Estimate the beats from the motion (no music at hand)");
    auto* a = cmd->add_option("--audio", audio, "The song (.wav .flac .ogg .mp3): its beats tracked with aubio")->check(CLI::ExistingFile);
    f->excludes(b)->excludes(e)->excludes(a);
    b->excludes(e)->excludes(a);
    e->excludes(a);
    cmd->add_option("--audio-offset", audio_offset, "With --audio: the song time (s) of the motion's start (default: a music-to-dance config.json, else 0)");
    cmd->add_option("--downbeat", downbeat, "Time (s) of a first beat of a bar: with --bpm, or to pick the downbeat in --beats");
    cmd->add_option("--min-bpm", min_bpm, "Slowest tempo --estimate-beats considers")->capture_default_str()->check(CLI::Range(20.0, 400.0));
    cmd->add_option("--max-bpm", max_bpm, "Fastest tempo --estimate-beats considers")->capture_default_str()->check(CLI::Range(20.0, 400.0));
    cmd->add_option("--beats-out", beats_out, "Write the beats used (e.g. estimated ones, to correct in Sonic Visualiser)");
  }

  tga::BeatList load(const tga::Recording& rec, int beats_per_bar, const std::string& motion = "") const {
    const double t0 = tga::frame_time(rec, 0), t1 = tga::frame_time(rec, rec.frames() - 1);
    tga::BeatList beats;
    if (!file.empty()) {
      beats = tga::read_beat_file(file, std::isnan(downbeat) ? std::nullopt : std::optional<double>(downbeat));
    } else if (!audio.empty()) {
      const double offset = std::isnan(audio_offset) ? tga::music_to_dance_song_offset(motion) : audio_offset;
      const tga::AudioBeats ab = tga::track_beats_from_audio(audio, std::isnan(downbeat) ? NAN : downbeat + offset, beats_per_bar);
      std::printf("beats: %zu tracked in %s: %.2f BPM, confidence %.2f; the motion starts %.2f s into the song\n", ab.beats.times.size(),
                  audio.c_str(), ab.bpm, ab.confidence, offset);
      beats = tga::beats_on_motion_clock(ab.beats, offset, t0, t1, beats_per_bar);
    } else if (bpm > 0) {
      if (std::isnan(downbeat)) throw CLI::ValidationError("--bpm", "needs --downbeat T");
      beats = tga::constant_tempo_beats(bpm, downbeat, t1);
    } else if (estimate) {
      if (min_bpm >= max_bpm) throw CLI::ValidationError("--min-bpm", "must be below --max-bpm");
      const auto est = tga::estimate_beats_from_motion(rec, beats_per_bar, min_bpm, max_bpm);
      beats = est.beats;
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
};

}  // namespace ginga_cli
