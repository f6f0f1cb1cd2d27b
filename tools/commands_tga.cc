// beats (from motion), analyze.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "tga/choreography.h"
#include "tga/dance_fit.h"
#include "tools/beat_input.h"
#include "tools/commands.h"
#include "tools/motion_input.h"

namespace ginga_cli {

namespace {

namespace fs = std::filesystem;

std::string with_resolution(const std::string& path, int r) {
  const fs::path p(path);
  return (p.parent_path() / (p.stem().string() + ".r" + std::to_string(r) + p.extension().string())).string();
}

using tga::ModelChoice;

struct Analysed {
  tga::ImportedMotion motion;
  tga::BeatList beats;
  std::string file;
};

void print_choreography_summary(const tga::ChoreographyModel& m, int captured_frames) {
  int repeated = 0, bars_repeated = 0, half_units = 0, halves = 0, once = 0;
  for (const auto& u : m.units) {
    if (u.beats < m.beats_per_bar) ++half_units;
    once += u.occurrences == 1;
    if (u.occurrences > 1 && u.beats == m.beats_per_bar) ++repeated, bars_repeated += u.occurrences;
  }
  for (const auto& d : m.dances)
    for (const auto& b : d.bars) halves += m.units[static_cast<size_t>(b.unit)].beats < m.beats_per_bar;
  std::printf(
      "model:      %s, %d beats to the bar, resolution %d: W = %d key-poses per bar (and the closing downbeat)\n",
      m.style.c_str(), m.beats_per_bar, m.resolution, m.classes());
  std::printf(
      "units:      %zu movement units over %d bars in %zu dance%s; %d bar units recur, covering %d bars (joined within "
      "%.0f mm)\n",
      m.units.size(), m.bars(), m.dances.size(), m.dances.size() > 1 ? "s" : "", repeated, bars_repeated,
      1000 * m.join_distance_m);
  if (once > 0)
    std::printf("once:       %d units seen once: spheres of their local variability (%.3f beat x local speed)\n", once,
                tga::kLocalVariabilityBeats);
  if (tga::meter_splits(m.beats_per_bar))
    std::printf("half-bars:  %d bars danced as two half-bar units of %d beats, from %d half-bar units\n", halves / 2,
                m.beats_per_bar / 2, half_units);
  if (const std::string note = tga::closed_units_note(m); !note.empty()) std::printf("closed:     %s\n", note.c_str());
  std::printf("numbers:    %d stored, %.1f %% of the %d of the 100 Hz recording%s\n", m.numbers_stored(),
              100.0 * m.numbers_stored() / (3.0 * tga::kTga20JointCount * captured_frames),
              3 * tga::kTga20JointCount * captured_frames, m.dances.size() > 1 ? "s" : "");
}

// --explain: how the analysed vocabulary explains another recording's
// bars (tga::explain_bars), in one line. Where the meter splits, also with
// its downbeat half a bar later (a downbeat estimated from motion is often
// half a bar off), the better of the two reported.
void print_vocabulary_fit(const tga::ChoreographyModel& vocabulary, const Analysed& other) {
  const int B = vocabulary.beats_per_bar;
  auto fit_at = [&](int shift) {
    tga::BeatList beats = other.beats;
    beats.downbeat += shift;
    return tga::explain_bars(
        vocabulary, tga::make_score(other.motion.tga20, tga::make_metric_grid(beats, B, vocabulary.resolution)));
  };
  tga::VocabularyFit fit = fit_at(0);
  bool shifted = false;
  if (tga::meter_splits(B) && other.beats.downbeat + B / 2 + 2 * B < static_cast<int>(other.beats.times.size())) {
    tga::VocabularyFit later = fit_at(B / 2);
    if (later.matched > fit.matched) fit = std::move(later), shifted = true;
  }
  int halves = 0;
  for (size_t b = 0; b < fit.unit.size(); ++b)
    halves += fit.second_half[b] >= 0 && fit.distance_m[b] <= vocabulary.join_distance_m;
  std::printf(
      "explains:   %d of %zu bars of %s (%.0f %%) within %.0f mm of a unit (%d as two half-bar units), r %.2f on "
      "the matched bars%s\n",
      fit.matched, fit.unit.size(), other.file.c_str(), 100 * fit.share(), 1000 * vocabulary.join_distance_m, halves,
      fit.matched_r, shifted ? " (its downbeat moved half a bar, where it explains more)" : "");
}

// Both models of one resolution, the verdict per recording in one line,
// the fitting (or forced) model written, and the vocabulary against
// `explain` when given.
void write_fitting_model(const std::vector<Analysed>& recs, int bar, int r, const std::string& name, ModelChoice choice,
                         const std::string& path, const Analysed* explain) {
  std::vector<const tga::Recording*> motions;
  std::vector<tga::BeatList> beats;
  for (const Analysed& a : recs) motions.push_back(&a.motion.tga20), beats.push_back(a.beats);
  const tga::DanceFit fit = tga::fit_dance_model(motions, beats, {bar, r, name, choice});
  for (size_t i = 0; i < recs.size(); ++i)
    std::printf("%s%s%s\n", recs.size() > 1 ? recs[i].file.c_str() : "", recs.size() > 1 ? ": " : "",
                fit.evidence[i].line().c_str());
  const bool write_choreography = fit.kind == tga::DanceModelKind::choreography;
  if (fit.forced()) std::printf("the %s model, as asked (--model)\n", write_choreography ? "choreography" : "cycle");
  const tga::ChoreographyModel& choreo = fit.choreography;
  const tga::TgaModel& cycle = fit.cycle;
  const int frames = fit.frames;
  if (write_choreography) {
    tga::write_file_atomic(path, tga::format_choreography_model(choreo));
    print_choreography_summary(choreo, frames);
  } else {
    if (recs.size() > 1) std::printf("the cycle model is analysed from %s only\n", recs[0].file.c_str());
    tga::write_file_atomic(path, tga::format_tga_model(cycle));
    print_model_summary(cycle);
  }
  if (explain) print_vocabulary_fit(choreo, *explain);
  std::printf("-> %s\n", path.c_str());
}

}  // namespace

void print_model_summary(const tga::TgaModel& m) {
  const int W = m.classes();
  std::printf("model:      %s, %d beats to the bar, resolution %d: W = %d classes per cycle\n", m.style.c_str(),
              m.beats_per_bar, m.resolution, W);
  std::printf("cycles:     %d at %.2f BPM\n", m.cycles, m.source_bpm);
  int lo = 1 << 30, hi = 0, points = 0, kept = 0;
  for (const auto& j : m.joints)
    for (const auto& c : j.classes)
      lo = std::min(lo, c.points), hi = std::max(hi, c.points), points += c.points, kept += c.kept;
  std::printf("points:     %d to %d per class and joint; LDA discarded %.1f%% (chance level: %.1f%% kept)\n", lo, hi,
              100.0 * (points - kept) / std::max(points, 1), 100.0 / W);
  std::string dropped;
  for (int j = 0; j < tga::kTga20JointCount; ++j) {
    const int k = m.joints[static_cast<size_t>(j)].kept_classes();
    if (k < W) dropped += " " + std::string(tga::tga20_name(j)) + " " + std::to_string(k);
  }
  std::printf("W':         %s\n", dropped.empty() ? ("all joints keep all " + std::to_string(W) + " classes").c_str()
                                                  : ("classes kept where some were dropped:" + dropped).c_str());
  std::printf("mean radius per joint (mm), discarded share:\n");
  auto row = [&](const std::string& name, const tga::JointTopology& t) {
    double r = 0;
    int n = 0, pts = 0, kp = 0;
    for (const auto& c : t.classes) {
      pts += c.points, kp += c.kept;
      if (c.present()) r += c.radius, ++n;
    }
    std::printf("  %-15s %7.1f  %5.1f%%\n", name.c_str(), n ? 1000 * r / n : 0.0,
                100.0 * (pts - kp) / std::max(pts, 1));
  };
  for (int j = 0; j < tga::kTga20JointCount; ++j)
    row(std::string(tga::tga20_name(j)), m.joints[static_cast<size_t>(j)]);
  row("(centroid)", m.centroid_track);
  std::printf("Dim:        fixed 20x3x%d = %d, variability 20x4x%d = %d\n", W, tga::model_dimensionality(20, 3, W), W,
              tga::model_dimensionality(20, 4, W));
}

namespace {

void add_beats_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("beats",
                                 "Beats of a song (aubio) or estimated from a dancer's motion, written as a beat file "
                                 "(exit 1: nothing in the range, or the tempo is unreliable)");
  auto in = std::make_shared<MotionInput>();
  auto file = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  auto bar = std::make_shared<int>(4);
  auto lo = std::make_shared<double>(60), hi = std::make_shared<double>(180);
  auto downbeat = std::make_shared<double>(NAN);
  auto overwrite = std::make_shared<bool>(false);
  cmd->add_option("INPUT", *file,
                  "A song (.wav .flac .ogg .mp3) or a motion file (.bvh, .csv, .json, music-to-dance folder)")
      ->required();
  cmd->add_option("-o,--output", *out, "Beat file to write (time<TAB>bar.beat per line)")->required();
  cmd->add_option("--downbeat", *downbeat,
                  "Song: time (s) of a first beat of a bar (default: the strongest bar position)");
  add_ranged_option(cmd, "--beats-per-bar", *bar, "Beats per bar", 1, 32);
  add_ranged_option(cmd, "--min-bpm", *lo, "Slowest tempo considered (exit 1 when no beat is found in the range)", 20.0,
                    400.0);
  add_ranged_option(cmd, "--max-bpm", *hi, "Fastest tempo considered", 20.0, 400.0);
  in->add(cmd);
  add_overwrite_flag(cmd, *overwrite);
  cmd->callback([=, &action] {
    action = [=] {
      if (*lo >= *hi) throw CLI::ValidationError("--min-bpm", "must be below --max-bpm");
      tga::require_writable_output(*out, *overwrite);
      tga::BeatList beats;
      double bpm = 0, confidence = 0;
      bool reliable = false;
      const bool song = tga::is_audio_file(*file);
      if (song) {
        const tga::AudioBeats ab = tga::track_beats_from_audio(*file, *downbeat, *bar, *lo, *hi);
        beats = ab.beats, bpm = ab.bpm, confidence = ab.confidence;
        reliable = confidence >= tga::BeatEstimate::kReliableConfidence;
        std::printf("%.1f s of audio at %d Hz tracked in %.2f s (%.0fx real time); beats on the song's clock\n",
                    ab.duration_s, ab.samplerate, ab.wall_s, ab.duration_s / ab.wall_s);
      } else {
        const auto m = tga::import_motion(*file, in->options(tga::kAnalysisRateHz));
        const auto est = tga::estimate_beats_from_motion(m.tga20, *bar, *lo, *hi);
        beats = est.beats, bpm = est.bpm, confidence = est.confidence, reliable = est.reliable();
      }
      tga::write_file_atomic(*out, tga::format_beat_file(beats, *bar));
      for (const auto& n : beats.notes) std::printf("%s\n", n.c_str());
      std::printf("%zu beats, %.2f BPM, confidence %.2f -> %s\n", beats.times.size(), bpm, confidence, out->c_str());
      if (reliable) return kExitOk;
      std::printf("%s\n", tga::unreliable_tempo_verdict(*file, confidence, !song).c_str());
      return kExitCheckFailed;
    };
  });
}

// ginga analyze's inputs.
struct AnalyzeRequest {
  MotionInput in;
  BeatInput beats;
  std::vector<std::string> files;
  std::string out, style, resolution = "4", explain, explain_beats;
  int beats_per_bar = 0;
  bool repair = false;
  ModelChoice choice = ModelChoice::fitting;
};

// --explain's recording with its beats: its song or beat file, else its motion's.
std::unique_ptr<Analysed> load_explained(AnalyzeRequest& q) {
  if (q.explain.empty()) return nullptr;
  auto other = std::make_unique<Analysed>(
      Analysed{tga::import_motion(q.explain, q.in.options(tga::kAnalysisRateHz)), {}, q.explain});
  repair_glitches_if(q.repair, other->motion.tga20);
  tga::BeatSource src = q.beats.source(false);
  if (q.explain_beats.empty())
    src.origin = tga::BeatOrigin::motion;
  else
    src = tga::beat_source_of_path(q.explain_beats), src.min_bpm = q.beats.min_bpm, src.max_bpm = q.beats.max_bpm;
  src.downbeat_s = NAN, src.audio_offset_s = NAN;
  other->beats = tga::beats_of_recording(other->motion.tga20, src, q.beats_per_bar, q.explain);
  return other;
}

int run_analyze(AnalyzeRequest& q) {
  const std::vector<int> rs =
      q.resolution == "all" ? std::vector<int>{1, 2, 4, 8} : std::vector<int>{std::stoi(q.resolution)};
  const auto output = [&](int r) { return rs.size() > 1 ? with_resolution(q.out, r) : q.out; };
  for (int r : rs) tga::require_writable_output(output(r), q.beats.overwrite);
  q.beats.require_writable();
  if (q.files.size() > 1 && (!q.beats.file.empty() || !q.beats.audio.empty()))
    throw CLI::ValidationError(
        "--beats/--audio", "several recordings need their own beats: give --estimate-beats (or --bpm with --downbeat)");
  std::vector<Analysed> recs;
  for (const std::string& f : q.files) {
    Analysed a{tga::import_motion(f, q.in.options(tga::kAnalysisRateHz)), {}, f};
    repair_glitches_if(q.repair, a.motion.tga20);
    a.beats = q.beats.load(a.motion.tga20, q.beats_per_bar, f);
    recs.push_back(std::move(a));
  }
  const std::unique_ptr<Analysed> other = load_explained(q);
  const std::string name = q.style.empty() ? fs::path(q.files.front()).stem().string() : q.style;
  for (int r : rs) write_fitting_model(recs, q.beats_per_bar, r, name, q.choice, output(r), other.get());
  return kExitOk;
}

void add_analyze_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "analyze",
      "Dance analysis: decides whether the TGA cycle model or a choreography model fits and writes it "
      "(metric classes, LDA, class spheres; movement units for a choreography)");
  auto q = std::make_shared<AnalyzeRequest>();
  cmd->add_option("MOTION", q->files,
                  "Motion files (.bvh, .csv, .json, music-to-dance folder); several of one style build one vocabulary")
      ->required();
  q->beats.add(cmd);
  cmd->add_flag("--repair-glitches", q->repair,
                "Replace the frames where a joint moves faster than 8 m/s or a bone jumps by interpolation");
  cmd->add_option("--beats-per-bar", q->beats_per_bar, "Beats per bar (samba 2, Charleston 4)")
      ->required()
      ->check(CLI::Range(1, 32));
  cmd->add_option("--resolution", q->resolution, "Beat subdivisions: 1, 2, 4, 8 or all")
      ->capture_default_str()
      ->check(CLI::IsMember({"1", "2", "4", "8", "all"}));
  static constexpr tga::EnumNames<ModelChoice, 2> kForcedModelNames{
      {{{ModelChoice::cycle, "cycle"}, {ModelChoice::choreography, "choreography"}}}};
  add_enum_option(cmd, "--model", q->choice, kForcedModelNames, "cycle or choreography (default: the one that fits)")
      ->default_str("");
  cmd->add_option("--style", q->style, "Style name stored in the model (default: the file name)");
  cmd->add_option("--explain", q->explain,
                  "Another recording of the style: report the share of its bars the units explain, and their r")
      ->check(CLI::ExistingPath);
  cmd->add_option("--explain-beats", q->explain_beats,
                  "Its beats: a beat file or its song (default: estimated from its motion)")
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", q->out, "Model file (.yaml); with --resolution all, NAME.rR.yaml per resolution")
      ->required();
  q->in.add(cmd);
  add_overwrite_flag(cmd, q->beats.overwrite);  // the model(s) and --beats-out
  cmd->callback([q, &action] { action = [q] { return run_analyze(*q); }; });
}

}  // namespace

void add_tga_commands(CLI::App& app, Action& action) {
  add_beats_command(app, action);
  add_analyze_command(app, action);
}

}  // namespace ginga_cli
