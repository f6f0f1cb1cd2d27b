// synth, eval, experiment.
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "tga/choreography.h"
#include "tga/experiment.h"
#include "tga/figures.h"
#include "tools/beat_input.h"
#include "tools/commands.h"
#include "tools/motion_input.h"

namespace ginga_cli {

namespace {

namespace fs = std::filesystem;

void print_metric_pair(const char* name, double a, double b, const char* unit) {
  std::printf("  %-34s %12.4f %12.4f  %s\n", name, a, b, unit);
}

struct SynthRequest {
  std::string model_path, out, beats;
  double seconds = 0, bpm = 0, downbeat = NAN;
  int cycles = 0, dance = 0;
  bool variability = false, overwrite = false;
  uint64_t seed = 1;
  tga::Continuation continuation = tga::Continuation::walk;
};

// The beats to dance to: a beat list or song cut to --cycles/--seconds, or
// a constant tempo for --cycles, --seconds or default_seconds.
tga::BeatList synth_target(const SynthRequest& o, int B, double source_bpm, double default_seconds) {
  if (o.beats.empty()) {
    const double tempo = o.bpm > 0 ? o.bpm : source_bpm;
    const double seconds = o.seconds > 0 ? o.seconds : default_seconds;
    return tga::beats_for_cycles(
        tempo, B,
        o.cycles > 0 ? o.cycles : std::max(1, static_cast<int>(std::ceil(seconds * tempo / 60.0 / B - 1e-9))));
  }
  tga::BeatList target =
      tga::is_audio_file(o.beats)
          ? tga::track_beats_from_audio(o.beats, o.downbeat).beats
          : tga::read_beat_file(o.beats, std::isnan(o.downbeat) ? std::nullopt : std::optional<double>(o.downbeat));
  const int have = tga::make_metric_grid(target, B, 1).cycles;
  int want = o.cycles > 0 ? o.cycles : have;
  if (o.seconds > 0) {
    want = 0;
    const double start = target.times[static_cast<size_t>(target.downbeat)];
    while (want < have && target.times[static_cast<size_t>(target.downbeat + want * B)] < start + o.seconds) ++want;
  }
  if (want > have || want == 0)
    throw tga::InputError(o.beats, 0,
                          "holds " + std::to_string(have) + " complete cycles of " + std::to_string(B) + " beats; " +
                              std::to_string(want) + " asked for");
  target.times.resize(static_cast<size_t>(target.downbeat + want * B + 1));
  return target;
}

struct Synthesized {
  tga::KeyPoses keys;
  tga::TgaModel model;  // what the splines read (a choreography's cycle view)
  int bars = 0;
  double bpm = 0;
};

Synthesized synth_cycle(const SynthRequest& o) {
  Synthesized s;
  s.model = tga::load_tga_model(o.model_path);
  const tga::MetricGrid grid = tga::make_metric_grid(synth_target(o, s.model.beats_per_bar, s.model.source_bpm, 15),
                                                     s.model.beats_per_bar, s.model.resolution);
  tga::SynthesisOptions opt;
  opt.variability = o.variability;
  opt.seed = o.seed;
  s.keys = tga::synthesize_key_poses(s.model, grid, opt);
  s.bars = grid.cycles, s.bpm = grid.mean_bpm();
  std::printf("%s: %d cycles at %.2f BPM, resolution %d (W = %d), %s, seed %llu\n", s.model.style.c_str(), grid.cycles,
              grid.mean_bpm(), s.model.resolution, s.model.classes(), o.variability ? "variability" : "fixed key-poses",
              static_cast<unsigned long long>(o.seed));
  if (s.keys.bridged_classes) std::printf("bridged %d dropped classes from their neighbours\n", s.keys.bridged_classes);
  return s;
}

Synthesized synth_choreography(const SynthRequest& o) {
  const tga::ChoreographyModel m = tga::load_choreography_model(o.model_path);
  if (o.dance < 0 || static_cast<size_t>(o.dance) >= m.dances.size())
    throw CLI::ValidationError("--dance", "the model holds " + std::to_string(m.dances.size()) + " dance(s)");
  const int bars = m.dance_bars(o.dance);
  const tga::MetricGrid grid = tga::make_metric_grid(
      synth_target(o, m.beats_per_bar, m.source_bpm, bars * m.beats_per_bar * 60.0 / m.source_bpm), m.beats_per_bar,
      m.resolution);
  tga::ChoreographySynthesisOptions opt;
  opt.variability = o.variability, opt.seed = o.seed, opt.continuation = o.continuation, opt.dance = o.dance;
  Synthesized s;
  int walked = 0;
  s.keys = tga::synthesize_choreography(m, grid, opt, &walked);
  s.model = tga::cycle_view(m);
  s.bars = grid.cycles, s.bpm = grid.mean_bpm();
  std::printf("%s (choreography, %zu units): %d bars at %.2f BPM, resolution %d (W = %d), %s, seed %llu\n",
              m.style.c_str(), m.units.size(), grid.cycles, grid.mean_bpm(), m.resolution, m.classes(),
              o.variability ? "variability" : "fixed key-poses", static_cast<unsigned long long>(o.seed));
  if (grid.cycles > bars)
    std::printf(
        "the dance has %d bars: %s\n", bars,
        o.continuation == tga::Continuation::walk
            ? ("continued for " + std::to_string(walked) + " bars by a walk on its unit transitions").c_str()
            : ("its closing pose held for " + std::to_string(grid.cycles - bars) + " bars (--continue stop)").c_str());
  return s;
}

int run_synth(const SynthRequest& o) {
  tga::require_writable_output(o.out, o.overwrite);
  const std::string format = tga::model_file_format(tga::read_file(o.model_path), o.model_path);
  if (format != tga::kChoreographyFormat && format != tga::kTgaModelFormat)
    throw tga::InputError(
        o.model_path, 0,
        "field 'format': expected '" + std::string(tga::kTgaModelFormat) + "' or '" + tga::kChoreographyFormat + "'");
  const Synthesized s = format == tga::kChoreographyFormat ? synth_choreography(o) : synth_cycle(o);
  tga::Recording dance = tga::interpolate_key_poses(s.keys, s.model);
  if (o.seconds > 0 && o.beats.empty()) {
    const int frames = std::min(dance.frames(), static_cast<int>(std::lround(o.seconds * 100)) + 1);
    dance.positions.resize(static_cast<size_t>(frames) * tga::kTga20JointCount);
  }
  write_motion(dance, o.out);
  if (o.variability) {
    std::string per;
    for (int n : s.keys.forced_per_cycle) per += " " + std::to_string(n);
    std::printf("forced joints: %d in all (per cycle:%s)\n", s.keys.forced, per.c_str());
  }
  std::printf("wrote %s: %d frames at 100 Hz, %.2f s\n", o.out.c_str(), dance.frames(), (dance.frames() - 1) / 100.0);
  return kExitOk;
}

}  // namespace

namespace {
// What run_experiment_command writes into its folder.
constexpr const char* kExperimentFiles[] = {"table2.md",
                                            "table2.csv",
                                            "table2.json",
                                            "fig11_trajectories.png",
                                            "fig11_trajectories.svg",
                                            "fig6_point_cloud.png",
                                            "fig6_point_cloud.svg"};
}  // namespace

int run_experiment_command(const tga::Recording& rec, const tga::BeatList& beats, int bar,
                           const tga::ExperimentSpec& spec, const std::string& dir) {
  const auto t0 = std::chrono::steady_clock::now();
  fs::create_directories(dir);
  const bool tty = isatty(fileno(stderr));
  const tga::ExperimentResult e = tga::run_experiment(rec, beats, bar, spec, [tty](int done, int total) {
    if (tty)
      std::fprintf(stderr, "\rexperiment: %3d/%d syntheses%s", done, total, done == total ? "\n" : "");
    else if (done % 10 == 0 || done == total)
      std::fprintf(stderr, "experiment: %d/%d syntheses\n", done, total);
  });
  const std::string md = tga::experiment_markdown(e);
  const fs::path d(dir);
  tga::write_file_atomic((d / "table2.md").string(), md);
  tga::write_file_atomic((d / "table2.csv").string(), tga::experiment_csv(e));
  tga::write_file_atomic((d / "table2.json").string(), tga::experiment_json(e));
  const tga::Figure fig11 = tga::trajectory_figure(e);
  tga::write_file_atomic((d / "fig11_trajectories.png").string(), fig11.png);
  tga::write_file_atomic((d / "fig11_trajectories.svg").string(), fig11.svg);
  const tga::MetricGrid grid4 = tga::make_metric_grid(beats, bar, 4);
  const tga::Figure fig6 =
      tga::point_cloud_figure(rec, grid4, tga::kRightWrist,
                              "right wrist (joint 19) point cloud per metric class, " + spec.style +
                                  ", resolution 4 (W = " + std::to_string(bar * 4) + ")");
  tga::write_file_atomic((d / "fig6_point_cloud.png").string(), fig6.png);
  tga::write_file_atomic((d / "fig6_point_cloud.svg").string(), fig6.svg);
  std::printf("%s\n", md.c_str());
  std::printf("captured v over the compared window: %.2f mm^2\n", e.captured_v_mm2);
  std::printf(
      "wrote "
      "%s/"
      "{table2.md,table2.csv,table2.json,fig11_trajectories.png,fig11_trajectories.svg,fig6_point_cloud.png,fig6_point_"
      "cloud.svg}\n",
      dir.c_str());
  std::printf("experiment wall time: %.2f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return kExitOk;
}

namespace {

void add_synth_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "synth",
      "Synthesize a dance from a model (TGA cycle or choreography), re-timed to a tempo, a beat list or a song");
  auto o = std::make_shared<SynthRequest>();
  cmd->add_option("MODEL", o->model_path, "Model (.yaml) from ginga analyze: a TGA cycle model or a choreography model")
      ->required()
      ->check(CLI::ExistingFile);
  auto* s = cmd->add_option("--seconds", o->seconds, "Length in seconds (default: 15 s; a choreography: its dance)")
                ->check(CLI::Range(0.1, 36000.0));
  auto* c = cmd->add_option("--cycles", o->cycles, "Length in cycles (bars)")->check(CLI::Range(1, 1000000));
  s->excludes(c);
  auto* b =
      cmd->add_option("--bpm", o->bpm, "Tempo (default: the model's source tempo)")->check(CLI::Range(10.0, 400.0));
  auto* f = cmd->add_option("--beats,--audio", o->beats,
                            "Beat list, or a song (.wav .flac .ogg .mp3: beats tracked with aubio), to dance to")
                ->check(CLI::ExistingFile);
  b->excludes(f);
  cmd->add_option("--downbeat", o->downbeat, "With --beats: time of a downbeat, if the file has no labels");
  cmd->add_flag("--variability", o->variability, "Key-poses drawn inside the spheres (default: fixed, the centroids)");
  cmd->add_option("--seed", o->seed, "Seed of the variability draws and of the walk")->capture_default_str();
  static constexpr tga::EnumNames<tga::Continuation, 2> kContinuationNames{
      {{{tga::Continuation::walk, "walk"}, {tga::Continuation::stop, "stop"}}}};
  add_enum_option(cmd, "--continue", o->continuation, kContinuationNames,
                  "A choreography longer than its dance: walk (the unit transition graph, seeded) or stop "
                  "(the closing pose held)");
  cmd->add_option("--dance", o->dance, "A choreography of several recordings: which one's sequence (0 = the first)")
      ->capture_default_str();
  cmd->add_option("-o,--output", o->out, "Output: .csv or .bvh (100 Hz, TGA-20)")->required();
  add_overwrite_flag(cmd, o->overwrite);
  cmd->callback([o, &action] { action = [o] { return run_synth(*o); }; });
}

// ginga eval's inputs: the two motions, their beats, and the model (optional).
struct EvalRequest {
  std::string captured, synthesized, model_path;
  int beats_per_bar = 0;
};

// The two motions over the time both cover, at 100 Hz.
struct EvalWindow {
  double t0 = 0, t1 = 0;
  int frames = 0;
  tga::Recording captured, synthesized;
};

EvalWindow overlap_window(const tga::Recording& cap, const tga::Recording& syn, const std::string& synth_path) {
  EvalWindow w;
  w.t0 = std::max(tga::frame_time(cap, 0), tga::frame_time(syn, 0));
  w.t1 = std::min(tga::frame_time(cap, cap.frames() - 1), tga::frame_time(syn, syn.frames() - 1));
  w.frames = static_cast<int>(std::floor((w.t1 - w.t0) * 100 + 1e-9)) + 1;
  if (w.frames < 10) throw tga::InputError(synth_path, 0, "does not overlap the captured recording in time");
  w.captured = tga::excerpt(cap, w.t0, w.frames, false), w.synthesized = tga::excerpt(syn, w.t0, w.frames, false);
  return w;
}

// Dim and Reduction of the model behind the synthesis, fixed and with variability.
void print_model_dimensionality(const std::string& model_path, int frames) {
  const tga::TgaModel m = tga::load_tga_model(model_path);
  for (int S : {3, 4})
    std::printf("  Dim %s: 20x%dx%d = %d, Reduction %.3f x N = %.0f\n", S == 3 ? "fixed" : "variability", S,
                m.classes(), tga::model_dimensionality(20, S, m.classes()), tga::reduction_factor(S, m.classes()),
                tga::reduction_factor(S, m.classes()) * frames);
}

int run_eval(const EvalRequest& q, const MotionInput& in, const BeatInput& bi) {
  bi.require_writable();
  const auto cap = tga::import_motion(q.captured, in.options(100)).tga20;
  const auto syn = tga::import_motion(q.synthesized, in.options(100)).tga20;
  const tga::BeatList beats = bi.load(cap, q.beats_per_bar, q.captured);
  const EvalWindow w = overlap_window(cap, syn, q.synthesized);
  const auto& ca = w.captured;
  const auto& sa = w.synthesized;
  const int n = w.frames;
  const auto cr = tga::normalize_to_centroid(ca).relative, sr = tga::normalize_to_centroid(sa).relative;
  std::vector<double> bounds, music;
  for (size_t i = static_cast<size_t>(beats.downbeat); i < beats.times.size();
       i += static_cast<size_t>(q.beats_per_bar))
    if (beats.times[i] >= w.t0 - 1e-9 && beats.times[i] <= w.t1 + 1e-9) bounds.push_back(beats.times[i]);
  for (double b : beats.times)
    if (b >= w.t0 - 1e-9 && b <= w.t1 + 1e-9) music.push_back(b);
  std::array<double, tga::kTga20JointCount> lengths{};
  const auto seg = tga::tga20_segment_lengths(cap);
  for (int j = 1; j < tga::kTga20JointCount; ++j) lengths[static_cast<size_t>(j)] = seg[static_cast<size_t>(j)].mean;
  std::printf("compared: %.3f to %.3f s (%d frames at 100 Hz), %zu cycles, %zu beats\n", w.t0, w.t1, n,
              bounds.size() ? bounds.size() - 1 : 0, music.size());
  std::printf("  similarity r (Eq. 7, centroid-relative)   %.4f\n", tga::similarity_r(sr, cr, n));
  std::printf("  %-34s %12s %12s\n", "", "captured", "synthesized");
  if (bounds.size() >= 3)
    print_metric_pair("v, variance across cycles (Eq. 8)", tga::cycle_variance_mm2(cr, bounds),
                      tga::cycle_variance_mm2(sr, bounds), "mm^2");
  print_metric_pair("e_i, body size error (Eq. 11)", tga::interpolation_error_percent(ca, lengths),
                    tga::interpolation_error_percent(sa, lengths), "%");
  const auto bc = tga::beat_alignment(tga::motion_beats(ca), music),
             bs = tga::beat_alignment(tga::motion_beats(sa), music);
  print_metric_pair("BAS, FACT (over motion beats)", bc.fact, bs.fact, "sigma 50 ms");
  print_metric_pair("BAS, Bailando (over music beats)", bc.bailando, bs.bailando, "sigma 50 ms");
  print_metric_pair("PFC (EDGE, x 10^4, lower is better)", tga::physical_foot_contact(ca),
                    tga::physical_foot_contact(sa), "");
  if (!q.model_path.empty()) print_model_dimensionality(q.model_path, n);
  return kExitOk;
}

void add_eval_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "eval", "Score a synthesized dance against a captured one (r, v, e_i, BAS, PFC, Dim, Reduction)");
  auto in = std::make_shared<MotionInput>();
  auto bi = std::make_shared<BeatInput>();
  auto q = std::make_shared<EvalRequest>();
  cmd->add_option("CAPTURED", q->captured, "Captured motion")->required();
  cmd->add_option("SYNTHESIZED", q->synthesized, "Synthesized motion (e.g. from ginga synth)")->required();
  bi->add(cmd);
  cmd->add_option("--beats-per-bar", q->beats_per_bar, "Beats per bar")->required()->check(CLI::Range(1, 32));
  cmd->add_option("--model", q->model_path, "The TGA model behind the synthesis: adds Dim and Reduction")
      ->check(CLI::ExistingFile);
  in->add(cmd);
  add_overwrite_flag(cmd, bi->overwrite);  // --beats-out
  cmd->callback([=, &action] { action = [=] { return run_eval(*q, *in, *bi); }; });
}

void add_experiment_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("experiment", "The paper's Table 2 and Figs. 6 and 11 for a recording");
  auto in = std::make_shared<MotionInput>();
  auto bi = std::make_shared<BeatInput>();
  auto file = std::make_shared<std::string>(), dir = std::make_shared<std::string>();
  auto bar = std::make_shared<int>(0);
  auto spec = std::make_shared<tga::ExperimentSpec>();
  cmd->add_option("MOTION", *file, "Captured motion")->required();
  bi->add(cmd);
  cmd->add_option("--beats-per-bar", *bar, "Beats per bar")->required()->check(CLI::Range(1, 32));
  add_ranged_option(cmd, "--seconds", spec->seconds, "Compared length", 2.0, 3600.0);
  add_ranged_option(cmd, "--runs", spec->runs, "Syntheses per parameterization", 1, 1000);
  cmd->add_option("--seed", spec->seed, "First seed (runs use seed .. seed + runs - 1)")->capture_default_str();
  cmd->add_option("--style", spec->style, "Style name (default: the file name)");
  cmd->add_option("-o,--output-dir", *dir, "Folder for the table and figures")->required();
  in->add(cmd);
  add_overwrite_flag(cmd, bi->overwrite);  // the table, the figures and --beats-out
  cmd->callback([=, &action] {
    action = [=] {
      if (fs::is_directory(*dir))
        for (const char* name : kExperimentFiles)
          tga::require_writable_output((fs::path(*dir) / name).string(), bi->overwrite);
      bi->require_writable();
      const auto m = tga::import_motion(*file, in->options(100));
      const tga::BeatList beats = bi->load(m.tga20, *bar, *file);
      tga::ExperimentSpec s = *spec;
      if (s.style.empty()) s.style = fs::path(*file).stem().string();
      return run_experiment_command(m.tga20, beats, *bar, s, *dir);
    };
  });
}

}  // namespace

void add_synth_commands(CLI::App& app, Action& action) {
  add_synth_command(app, action);
  add_eval_command(app, action);
  add_experiment_command(app, action);
}

}  // namespace ginga_cli
