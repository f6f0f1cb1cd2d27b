// Command-line options that say where the beats come from: a file, a
// tempo, a song, or the motion itself; and how a song's clock is put on
// the motion's.
#pragma once
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "tga/beat_source.h"
#include "tga/output.h"
#include "tga/tga.h"

namespace ginga_cli {

struct BeatInput {
  std::string file, audio;
  double bpm = 0;
  double downbeat = NAN;
  double audio_offset =
      NAN;  // where the motion's first frame is in the song (s); NaN: config.json of a music-to-dance folder, else 0
  bool estimate = false;
  bool sync_clock = true;
  double min_bpm = 60, max_bpm = 180;
  std::string beats_out;
  bool overwrite = false;  // of beats_out: set from the command's --overwrite

  // with_beats_out: the command writes the beats it used (ginga dance keeps them in its job instead).
  void add(CLI::App* cmd, bool with_beats_out = true) {
    auto* f = cmd->add_option("--beats", file,
                              "Beat annotations: one time per line, or a Sonic Visualiser CSV/TXT export; "
                              "a '# clock: song' file (ginga beats SONG) is put on the motion's clock")
                  ->check(CLI::ExistingFile);
    auto* b = cmd->add_option("--bpm", bpm, "Constant tempo (needs --downbeat)")->check(CLI::Range(10.0, 400.0));
    auto* e = cmd->add_flag("--estimate-beats", estimate, "Estimate the beats from the motion (no music at hand)");
    auto* a = cmd->add_option("--audio", audio, "The song (.wav .flac .ogg .mp3): its beats tracked with aubio")
                  ->check(CLI::ExistingFile);
    f->excludes(b)->excludes(e)->excludes(a);
    b->excludes(e)->excludes(a);
    e->excludes(a);
    cmd->add_option("--audio-offset", audio_offset,
                    "With a song's beats: the song time (s) of the motion's first frame (default: a music-to-dance "
                    "config.json, else 0)");
    cmd->add_flag(
        "--sync-clock,!--no-sync-clock", sync_clock,
        "With a song's beats: fit the motion's clock to the song's (drift and offset, from the motion's own beats) and "
        "correct it (default on)");
    cmd->add_option("--downbeat", downbeat,
                    "Time (s) of a first beat of a bar: with --bpm, or to pick the downbeat in --beats");
    cmd->add_option("--min-bpm", min_bpm, "Slowest tempo considered (songs and motion)")
        ->capture_default_str()
        ->check(CLI::Range(20.0, 400.0));
    cmd->add_option("--max-bpm", max_bpm, "Fastest tempo considered (songs and motion)")
        ->capture_default_str()
        ->check(CLI::Range(20.0, 400.0));
    if (with_beats_out)
      cmd->add_option("--beats-out", beats_out,
                      "Write the beats used (e.g. estimated ones, to correct in Sonic Visualiser)");
  }

  // The source the options name; throws for combinations that name none.
  // Without bpm_needs_downbeat, --bpm alone takes the motion's own phase.
  tga::BeatSource source(bool bpm_needs_downbeat = true) const {
    if (min_bpm >= max_bpm) throw CLI::ValidationError("--min-bpm", "must be below --max-bpm");
    tga::BeatSource s;
    if (!file.empty())
      s = tga::beat_source_of_path(file);
    else if (!audio.empty())
      s.origin = tga::BeatOrigin::song, s.path = audio;
    else if (bpm > 0) {
      if (bpm_needs_downbeat && std::isnan(downbeat)) throw CLI::ValidationError("--bpm", "needs --downbeat T");
      s.origin = tga::BeatOrigin::tempo, s.bpm = bpm;
    } else if (estimate)
      s.origin = tga::BeatOrigin::motion;
    else
      throw CLI::ValidationError("beats", "give --beats FILE, --audio SONG, --bpm X --downbeat T, or --estimate-beats");
    if (!file.empty()) s.origin = tga::BeatOrigin::file;  // --beats is a beat file even when named .wav
    s.downbeat_s = downbeat, s.audio_offset_s = audio_offset, s.sync_clock = sync_clock;
    s.min_bpm = min_bpm, s.max_bpm = max_bpm;
    return s;
  }

  // Refuses an existing --beats-out before any work (the output policy).
  void require_writable() const {
    if (!beats_out.empty()) tga::require_writable_output(beats_out, overwrite);
  }

  // The beats of the recording read from `motion`, their notes printed;
  // written to --beats-out when given.
  tga::BeatList load(const tga::Recording& rec, int beats_per_bar, const std::string& motion = "") const {
    const tga::BeatList beats = tga::beats_of_recording(rec, source(), beats_per_bar, motion);
    for (const auto& n : beats.notes) std::printf("beats: %s\n", n.c_str());
    if (!beats_out.empty()) {
      tga::write_file_atomic(beats_out, tga::format_beat_file(beats, beats_per_bar));
      std::printf("beats: %zu written to %s\n", beats.times.size(), beats_out.c_str());
    }
    return beats;
  }
};

}  // namespace ginga_cli
