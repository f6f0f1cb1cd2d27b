// info, convert, reference.
#include <cstdio>

#include "tga/limits.h"
#include "tga/rig_proposal.h"
#include "tools/commands.h"
#include "tools/motion_input.h"

namespace ginga_cli {

void print_import_summary(const tga::ImportedMotion& m, bool show_map) {
  const tga::SourceInfo& s = m.source.source;
  int sites = 0;
  for (const auto& n : m.source.joint_names) sites += n.size() > 4 && n.compare(n.size() - 4, 4, "_End") == 0;
  std::printf("file:            %s\n", s.path.c_str());
  std::printf("format:          %s, %d frames at %.6g Hz, %.3f s\n", s.format.c_str(), s.frames, s.frame_rate_hz,
              s.frames / s.frame_rate_hz);
  std::printf("joints:          %d (%d end sites)\n", m.source.joints() - sites, sites);
  std::printf("units:           %s (%.6g m per unit%s)\n", s.units.c_str(), s.metres_per_unit,
              s.units_guessed ? ", guessed" : "");
  for (const auto& n : s.notes) std::printf("note:            %s\n", n.c_str());
  std::printf("TGA-20 map:      %s (%s), 20 of 20 joints mapped\n", m.map.name.c_str(), m.map.origin.c_str());
  if (show_map)
    for (int j = 0; j < tga::kTga20JointCount; ++j) {
      const auto& e = m.map.joints[static_cast<size_t>(j)];
      std::string src;
      for (const auto& n : e.sources) src += (src.empty() ? "" : " + ") + n;
      if (e.sources.size() > 1) src = "mean(" + src + ")";
      if (e.has_offset)
        src += " + offset (" + std::to_string(e.offset.x()) + ", " + std::to_string(e.offset.y()) + ", " +
               std::to_string(e.offset.z()) + ")";
      std::printf("  %2d %-15s <- %s\n", j + 1, std::string(tga::tga20_name(j)).c_str(), src.c_str());
    }
  std::printf("analysis rate:   %.6g Hz, %d frames, %.3f s\n", m.tga20.frame_rate_hz, m.tga20.frames(),
              m.tga20.duration());
  std::printf("standing height: %.3f m (without the arms)\n", m.standing_height_m);
  const tga::GlitchReport g = tga::find_glitches(m.tga20);
  std::printf("glitches:        %s%s\n", glitch_summary(g, m.tga20).c_str(),
              g.frames.empty() ? "" : "; --repair-glitches (convert, analyze) interpolates them");
  if (!g.frames.empty()) {
    std::string at;
    for (size_t i = 0; i < g.frames.size() && i < 12; ++i) at += " " + std::to_string(g.frames[i]);
    std::printf("  glitched frames at %.6g Hz:%s%s\n", m.tga20.frame_rate_hz, at.c_str(),
                g.frames.size() > 12 ? " ..." : "");
  }
  std::printf("segment lengths (TGA-20, mm): mean [min, max]\n");
  const auto len = tga::tga20_segment_lengths(m.tga20);
  for (int j = 1; j < tga::kTga20JointCount; ++j) {
    const auto& l = len[static_cast<size_t>(j)];
    std::printf("  %-15s -> %-15s %7.1f [%7.1f, %7.1f]\n", std::string(tga::tga20_name(tga::tga20_parent(j))).c_str(),
                std::string(tga::tga20_name(j)).c_str(), 1000 * l.mean, 1000 * l.min, 1000 * l.max);
  }
}

namespace {
// info --propose-map: the proposal as a map file, its notes as comments.
int print_proposed_map(const std::string& file, const tga::ImportOptions& opt, const std::string& out) {
  if (lower_extension(file) != ".bvh")
    throw tga::InputError(file, 0, "a map is proposed from a BVH hierarchy; this file has positions only");
  const tga::RigProposal p = tga::propose_skeleton_map(tga::read_bvh(file), opt.up.value_or(tga::UpAxis::y), file);
  std::string text = "# skeleton map proposed from the hierarchy of " + file + "; review it, then pass --map\n";
  for (const auto& n : p.notes) text += "# note: " + n + "\n";
  text += tga::format_skeleton_map(p.map);
  if (out.empty()) {
    std::fputs(text.c_str(), stdout);
  } else {
    tga::write_file_atomic(out, text);
    std::printf("wrote %s: skeleton map proposed from %s\n", out.c_str(), file.c_str());
  }
  return kExitOk;
}
}  // namespace

void write_motion(const tga::Recording& rec, const std::string& out, bool tga20) {
  const std::string ext = lower_extension(out);
  if (ext == ".csv") {
    tga::write_file_atomic(out, tga::format_position_csv(rec));
  } else if (ext == ".bvh") {
    if (!tga20) throw tga::InputError(out, 0, "BVH output holds the TGA-20 skeleton; drop --all-joints");
    const auto enc = tga::encode_tga20_bvh(rec);
    tga::write_file_atomic(out, tga::format_bvh(enc.clip));
    if (enc.max_position_error > 1e-6)
      std::printf("BVH encoding: joints moved by up to %.3f mm in decoding\n", 1000 * enc.max_position_error);
  } else {
    throw tga::InputError(out, 0, "unknown output format '" + ext + "' (expected .csv or .bvh)");
  }
}

namespace {

void add_info_command(CLI::App& app, Action& action) {
  auto* cmd =
      app.add_subcommand("info", "Summarise a motion file: frames, rate, joints, TGA-20 map, bone lengths, height");
  auto in = std::make_shared<MotionInput>();
  auto file = std::make_shared<std::string>();
  auto show_map = std::make_shared<bool>(false), propose = std::make_shared<bool>(false);
  auto out = std::make_shared<std::string>();
  auto overwrite = std::make_shared<bool>(false);
  cmd->add_option("FILE", *file, "Motion file: .bvh, .csv, .json or a music-to-dance folder")->required();
  in->add(cmd);
  cmd->add_flag("--show-map", *show_map, "List which source joints make each TGA-20 joint");
  cmd->add_flag("--propose-map", *propose,
                "Print the skeleton map proposed from the BVH hierarchy (YAML that --map reads), for review")
      ->excludes("--show-map");
  cmd->add_option("-o,--output", *out, "With --propose-map: write the map to this YAML file instead")
      ->needs("--propose-map");
  add_overwrite_flag(cmd, *overwrite);
  cmd->callback([=, &action] {
    action = [=] {
      if (!out->empty()) tga::require_writable_output(*out, *overwrite);
      if (*propose) return print_proposed_map(*file, in->options(tga::kAnalysisRateHz), *out);
      print_import_summary(tga::import_motion(*file, in->options(tga::kAnalysisRateHz)), *show_map);
      return kExitOk;
    };
  });
}

void add_convert_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("convert", "Convert BVH/CSV/JSON motion to a TGA-20 CSV or BVH (resampled)");
  auto in = std::make_shared<MotionInput>();
  auto src = std::make_shared<std::string>(), dst = std::make_shared<std::string>();
  auto rate = std::make_shared<double>(tga::kAnalysisRateHz);
  auto all = std::make_shared<bool>(false), repair = std::make_shared<bool>(false),
       overwrite = std::make_shared<bool>(false);
  cmd->add_option("IN", *src, "Input motion file")->required();
  cmd->add_option("OUT", *dst, "Output file: .csv or .bvh")->required();
  in->add(cmd);
  add_ranged_option(cmd, "--rate", *rate, "Output frame rate in Hz (0 keeps the source rate)", 0.0, 10000.0);
  cmd->add_flag("--all-joints", *all, "CSV: write every source joint, not the TGA-20 view");
  cmd->add_flag("--repair-glitches", *repair,
                "Replace the TGA-20 frames where a joint moves faster than 8 m/s or a bone jumps by interpolation")
      ->excludes("--all-joints");
  add_overwrite_flag(cmd, *overwrite);
  cmd->callback([=, &action] {
    action = [=] {
      tga::require_writable_output(*dst, *overwrite);
      if (*rate != 0) tga::limits::require_rate_hz(*rate, "convert", 0, "--rate");  // one bound for options and files
      auto m = tga::import_motion(*src, in->options(*rate));
      for (const auto& n : m.source.source.notes) std::printf("note: %s\n", n.c_str());
      repair_glitches_if(*repair, m.tga20);
      write_motion(*all ? m.source : m.tga20, *dst, !*all);
      std::printf("wrote %s: %d frames at %.6g Hz, %s\n", dst->c_str(), m.tga20.frames(), m.tga20.frame_rate_hz,
                  *all ? "all source joints" : "TGA-20");
      return kExitOk;
    };
  });
}

void add_reference_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("reference",
                                 "Make a built-in reference dance (samba, charleston or waltz) with its beat file");
  auto style = std::make_shared<std::string>();
  auto spec = std::make_shared<tga::ReferenceDanceSpec>();
  auto out = std::make_shared<std::string>(), beats = std::make_shared<std::string>();
  auto overwrite = std::make_shared<bool>(false);
  cmd->add_option("STYLE", *style,
                  "samba (2-beat bar, 80 BPM), charleston (4-beat bar, 111 BPM) or waltz (3-beat bar, 87 BPM)")
      ->required()
      ->check(CLI::IsMember({"samba", "charleston", "waltz"}));
  cmd->add_option("--bpm", spec->bpm, "Tempo (default: the style's)")->check(CLI::Range(30.0, 300.0));
  add_ranged_option(cmd, "--seconds", spec->seconds, "Length in seconds", 1.0, 36000.0);
  cmd->add_option("--seed", spec->seed, "Seed of the cycle-to-cycle variation")->capture_default_str();
  add_ranged_option(cmd, "--variation", spec->variation, "0: exactly periodic, 1: captured-like variation", 0.0, 3.0);
  add_ranged_option(cmd, "--rate", spec->frame_rate_hz, "Frame rate in Hz", 10.0, 1000.0);
  cmd->add_option("-o,--output", *out, "Output motion: .bvh or .csv (TGA-20)")->required();
  cmd->add_option("--beats", *beats, "Write the exact beat times here (time<TAB>bar.beat per line)");
  add_overwrite_flag(cmd, *overwrite);
  cmd->callback([=, &action] {
    action = [=] {
      tga::require_writable_output(*out, *overwrite);
      if (!beats->empty()) tga::require_writable_output(*beats, *overwrite);
      tga::ReferenceDanceSpec s = *spec;
      s.style = *tga::parse_dance_style(*style);
      const auto dance = tga::make_reference_dance(s);
      if (lower_extension(*out) == ".bvh") {
        tga::write_file_atomic(*out, tga::format_bvh(dance.clip));
      } else {
        auto rec = tga::bvh_to_recording(dance.clip, 0.01, tga::UpAxis::y, 0);
        write_motion(tga::apply_skeleton_map(rec, tga::builtin_skeleton_map("tga20"), *out), *out, true);
      }
      if (!beats->empty()) tga::write_file_atomic(*beats, tga::format_beat_file(dance.beats, dance.beats_per_bar));
      std::printf("%s: %.0f s at %.6g BPM, %d beats to the bar, %zu beats, seed %llu, variation %.2f -> %s%s%s\n",
                  style->c_str(), s.seconds, dance.bpm, dance.beats_per_bar, dance.beats.times.size(),
                  static_cast<unsigned long long>(dance.seed), s.variation, out->c_str(),
                  beats->empty() ? "" : ", beats -> ", beats->c_str());
      return kExitOk;
    };
  });
}

}  // namespace

void add_motion_commands(CLI::App& app, Action& action) {
  add_info_command(app, action);
  add_convert_command(app, action);
  add_reference_command(app, action);
}

}  // namespace ginga_cli
