// beats (from motion), analyze.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "tools/commands.h"
#include "tools/beat_input.h"
#include "tools/motion_input.h"

namespace ginga_cli {

namespace {

namespace fs = std::filesystem;

std::string with_resolution(const std::string& path, int r) {
  const fs::path p(path);
  return (p.parent_path() / (p.stem().string() + ".r" + std::to_string(r) + p.extension().string())).string();
}

}  // namespace

void print_model_summary(const tga::TgaModel& m) {
  const int W = m.classes();
  std::printf("model:      %s, %d beats to the bar, resolution %d: W = %d classes per cycle\n", m.style.c_str(), m.beats_per_bar,
              m.resolution, W);
  std::printf("cycles:     %d at %.2f BPM\n", m.cycles, m.source_bpm);
  int lo = 1 << 30, hi = 0, points = 0, kept = 0;
  for (const auto& j : m.joints)
    for (const auto& c : j.classes) lo = std::min(lo, c.points), hi = std::max(hi, c.points), points += c.points, kept += c.kept;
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
    std::printf("  %-15s %7.1f  %5.1f%%\n", name.c_str(), n ? 1000 * r / n : 0.0, 100.0 * (pts - kp) / std::max(pts, 1));
  };
  for (int j = 0; j < tga::kTga20JointCount; ++j) row(std::string(tga::tga20_name(j)), m.joints[static_cast<size_t>(j)]);
  row("(centroid)", m.centroid_track);
  std::printf("Dim:        fixed 20x3x%d = %d, variability 20x4x%d = %d\n", W, tga::model_dimensionality(20, 3, W), W,
              tga::model_dimensionality(20, 4, W));
}

void add_tga_commands(CLI::App& app, Action& action) {
  {
    auto* cmd = app.add_subcommand("beats", "Beats of a song (aubio) or estimated from a dancer's motion, written as a beat file "
                                            "(exit 1: nothing in the range, or the tempo is unreliable)");
    auto in = std::make_shared<MotionInput>();
    auto file = std::make_shared<std::string>(), out = std::make_shared<std::string>();
    auto bar = std::make_shared<int>(4);
    auto lo = std::make_shared<double>(60), hi = std::make_shared<double>(180);
    auto downbeat = std::make_shared<double>(NAN);
    cmd->add_option("INPUT", *file, "A song (.wav .flac .ogg .mp3) or a motion file (.bvh, .csv, .json, music-to-dance folder)")->required();
    cmd->add_option("-o,--output", *out, "Beat file to write (time<TAB>bar.beat per line)")->required();
    cmd->add_option("--downbeat", *downbeat, "Song: time (s) of a first beat of a bar (default: the strongest bar position)");
    cmd->add_option("--beats-per-bar", *bar, "Beats per bar")->capture_default_str()->check(CLI::Range(1, 32));
    cmd->add_option("--min-bpm", *lo, "Slowest tempo considered (exit 1 when no beat is found in the range)")->capture_default_str()->check(CLI::Range(20.0, 400.0));
    cmd->add_option("--max-bpm", *hi, "Fastest tempo considered")->capture_default_str()->check(CLI::Range(20.0, 400.0));
    in->add(cmd);
    cmd->callback([=, &action] {
      action = [=] {
        if (*lo >= *hi) throw CLI::ValidationError("--min-bpm", "must be below --max-bpm");
        tga::BeatList beats;
        double bpm = 0, confidence = 0;
        bool reliable = false;
        const bool song = tga::is_audio_file(*file);
        if (song) {
          const tga::AudioBeats ab = tga::track_beats_from_audio(*file, *downbeat, *bar, *lo, *hi);
          beats = ab.beats, bpm = ab.bpm, confidence = ab.confidence;
          reliable = confidence >= tga::BeatEstimate::kReliableConfidence;
          std::printf("%.1f s of audio at %d Hz tracked in %.2f s (%.0fx real time); beats on the song's clock\n", ab.duration_s, ab.samplerate,
                      ab.wall_s, ab.duration_s / ab.wall_s);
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
  {
    auto* cmd = app.add_subcommand("analyze", "TGA analysis: metric classes, LDA, class spheres -> dance model (YAML)");
    auto in = std::make_shared<MotionInput>();
    auto beats = std::make_shared<BeatInput>();
    auto file = std::make_shared<std::string>(), out = std::make_shared<std::string>(), style = std::make_shared<std::string>();
    auto res = std::make_shared<std::string>("4");
    auto bar = std::make_shared<int>(0);
    auto repair = std::make_shared<bool>(false);
    cmd->add_option("MOTION", *file, "Motion file (.bvh, .csv, .json, music-to-dance folder)")->required();
    beats->add(cmd);
    cmd->add_flag("--repair-glitches", *repair, "Replace the frames where a joint moves faster than 8 m/s or a bone jumps by interpolation");
    cmd->add_option("--beats-per-bar", *bar, "Beats per bar (samba 2, Charleston 4)")->required()->check(CLI::Range(1, 32));
    cmd->add_option("--resolution", *res, "Beat subdivisions: 1, 2, 4, 8 or all")->capture_default_str()
        ->check(CLI::IsMember({"1", "2", "4", "8", "all"}));
    cmd->add_option("--style", *style, "Style name stored in the model (default: the file name)");
    cmd->add_option("-o,--output", *out, "Model file (.yaml); with --resolution all, NAME.rR.yaml per resolution")->required();
    in->add(cmd);
    cmd->callback([=, &action] {
      action = [=] {
        auto m = tga::import_motion(*file, in->options(tga::kAnalysisRateHz));
        repair_glitches_if(*repair, m.tga20);
        const tga::BeatList b = beats->load(m.tga20, *bar, *file);
        const std::string name = style->empty() ? fs::path(*file).stem().string() : *style;
        const std::vector<int> rs = *res == "all" ? std::vector<int>{1, 2, 4, 8} : std::vector<int>{std::stoi(*res)};
        for (int r : rs) {
          const tga::MetricGrid grid = tga::make_metric_grid(b, *bar, r);
          const tga::TgaModel model = tga::analyse_tga(m.tga20, grid, name);
          const std::string path = rs.size() > 1 ? with_resolution(*out, r) : *out;
          tga::write_file_atomic(path, tga::format_tga_model(model));
          print_model_summary(model);
          std::printf("-> %s\n", path.c_str());
        }
        return kExitOk;
      };
    });
  }
}

}  // namespace ginga_cli
