// demo: what ginga can do, on the built-in reference dancer.
#include <cstdio>
#include <filesystem>

#include "retarget/model_files.h"
#include "sim/sim.h"
#include "tools/commands.h"

namespace ginga_cli {

namespace fs = std::filesystem;

namespace {
std::string robot_file(const std::string& name) { return (fs::path(models_dir()) / name / (name + ".xml")).string(); }
}  // namespace

namespace {

// Steps 1-3: the reference samba, imported back, analysed.
struct DemoDance {
  tga::ReferenceDance dance;
  tga::Recording tga20;
  tga::BeatList beats;
  std::string model_path;
};

DemoDance demo_analysis(const fs::path& dir, uint64_t seed) {
  DemoDance d;
  tga::ReferenceDanceSpec spec;
  spec.style = tga::DanceStyle::samba;
  spec.seconds = 30;
  spec.seed = seed;
  d.dance = tga::make_reference_dance(spec);
  const std::string bvh = (dir / "samba.bvh").string(), beats = (dir / "samba.beats.txt").string();
  tga::write_file_atomic(bvh, tga::format_bvh(d.dance.clip));
  tga::write_file_atomic(beats, tga::format_beat_file(d.dance.beats, d.dance.beats_per_bar));
  std::printf("== 1. reference dance: samba, %.0f BPM, %d-beat bar, %.0f s, seed %llu\n   %s\n   %s (%zu beats)\n",
              d.dance.bpm, d.dance.beats_per_bar, spec.seconds, static_cast<unsigned long long>(d.dance.seed),
              bvh.c_str(), beats.c_str(), d.dance.beats.times.size());

  std::printf("\n== 2. import it back onto TGA-20\n");
  const auto m = tga::import_motion(bvh, tga::ImportOptions{});
  print_import_summary(m, false);
  d.tga20 = m.tga20;
  const std::string csv = (dir / "samba.tga20.csv").string();
  tga::write_file_atomic(csv, tga::format_position_csv(d.tga20));
  std::printf("-> %s\n", csv.c_str());

  std::printf("\n== 3. TGA analysis at quarter-beat resolution\n");
  d.beats = tga::read_beat_file(beats, std::nullopt);
  tga::validate_beats(d.beats, d.dance.beats_per_bar, tga::frame_time(d.tga20, 0),
                      tga::frame_time(d.tga20, d.tga20.frames() - 1));
  const tga::TgaModel model =
      tga::analyse_tga(d.tga20, tga::make_metric_grid(d.beats, d.dance.beats_per_bar, 4), "samba");
  d.model_path = (dir / "samba.model.yaml").string();
  tga::write_file_atomic(d.model_path, tga::format_tga_model(model));
  print_model_summary(model);
  std::printf("-> %s\n", d.model_path.c_str());
  return d;
}

// Step 4: how close the beats estimated from the motion alone come.
void demo_beats_from_motion(const DemoDance& d) {
  std::printf("\n== 4. the same beats estimated from the motion alone\n");
  const auto est = tga::estimate_beats_from_motion(d.tga20, d.dance.beats_per_bar);
  double offset = 0;
  int matched = 0;
  for (double t : est.beats.times) {
    double best = 1e9;
    for (double u : d.dance.beats.times) best = std::abs(t - u) < std::abs(best) ? t - u : best;
    if (std::abs(best) < 0.25 * 60 / d.dance.bpm) offset += best, ++matched;
  }
  std::printf(
      "estimated %.2f BPM (true %.0f), confidence %.2f, %d of %zu beats within a quarter beat, mean offset %+.1f ms\n",
      est.bpm, d.dance.bpm, est.confidence, matched, est.beats.times.size(), matched ? 1000 * offset / matched : 0.0);
}

// Steps 6-8: onto the small humanoid, the certificate, the export.
int demo_robot(const fs::path& dir, const std::string& model_path, uint64_t seed) {
  std::printf("\n== 6. retarget the quarter-beat model onto the small humanoid (planted feet)\n");
  RetargetRequest rq;
  rq.model_path = model_path;
  rq.robot = robot_file("ginga_mini");
  rq.seconds = 15;
  rq.amplitude = 0.6;  // what the small humanoid keeps through the robust check's perturbed rollouts
  rq.seed = seed;
  const RetargetRun run = retarget_dance(rq);
  print_retarget_summary(run);
  const std::string trajectory = (dir / "samba.ginga_mini.traj.json").string();
  write_trajectory(run, trajectory);

  std::printf(
      "\n== 7. the certificate: PD tracking in MuJoCo on the floor over 16 perturbed rollouts: balance, "
      "self-collision, limits\n");
  const std::string scene = (fs::path(scenes_dir()) / "ginga_mini_floor.xml").string();
  std::string scene_sha256;
  const retarget::ModelPtr sm = retarget::load_model_with_digest(scene, scene_sha256);
  sim::CheckReport report =
      robust_check_with_progress(sm.get(), run.file, sim::options_for_robot(rq.robot), sim::RobustnessOptions{});
  report.scene_sha256 = scene_sha256;
  print_check_report(scene, report);
  const std::string report_path = (dir / "samba.ginga_mini.check.json").string();
  tga::write_file_atomic(report_path, sim::format_report_json(report, run.file, scene));
  std::printf("-> %s\n", report_path.c_str());
  if (!report.pass) return kExitCheckFailed;

  std::printf("\n== 8. export the checked dance for the robot's controller (ginga CSV at its control rate)\n");
  ExportRequest ex;
  ex.trajectory = trajectory;
  ex.report = report_path;
  ex.output = (dir / "samba.ginga_mini.export.csv").string();
  ex.overwrite = true;  // the demo's own folder, rewritten on every run
  const int code = run_export(ex);
  if (code == kExitOk)
    std::printf(
        "\nwatch it: ginga view %s --robot %s   (or ginga render ... -o samba.mp4; xvfb-run -a without a display)\n",
        ex.trajectory.c_str(), scene.c_str());
  return code;
}

}  // namespace

void add_demo_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("demo", "Run the pipeline on the built-in reference dancer (no data needed)");
  auto dir = std::make_shared<std::string>("ginga-demo");
  auto seed = std::make_shared<uint64_t>(1);
  cmd->add_option("-o,--output-dir", *dir, "Folder for the demo's files")->capture_default_str();
  cmd->add_option("--seed", *seed, "Seed of the reference dancer")->capture_default_str();
  cmd->callback([=, &action] {
    action = [=] {
      fs::create_directories(*dir);
      const DemoDance d = demo_analysis(*dir, *seed);
      demo_beats_from_motion(d);
      std::printf("\n== 5. the paper's experiment (Table 2, Figs. 6 and 11) on the reference samba\n");
      tga::ExperimentSpec es;
      es.style = "samba (reference)";
      es.seed = *seed;
      run_experiment_command(d.tga20, d.beats, d.dance.beats_per_bar, es, (fs::path(*dir) / "experiment").string());
      return demo_robot(*dir, d.model_path, *seed);
    };
  });
}

}  // namespace ginga_cli
