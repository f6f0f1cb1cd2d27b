#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "retarget/balance.h"
#include "test_util.h"
#include "tools/app/job_run.h"
#include "tools/view/dance_view.h"
#include "tools/view/inputs.h"
#include "tools/view/song_player.h"

// What the viewer and the renderer show, without OpenGL: inputs, live
// dance settings, the playback state in both modes, beats and the song.
namespace {
namespace fs = std::filesystem;
const std::string kModels = std::string(GINGA_SOURCE_DIR) + "/models",
                  kScenes = std::string(GINGA_SOURCE_DIR) + "/scenes";

ginga_app::Job short_job(const std::string& name, double seconds = 4) {
  ginga_app::Job job = ginga_app::load_job(kScenes + "/" + name + ".yaml");
  job.seconds = seconds;
  return job;
}
}  // namespace

TEST_CASE("The beat at a dance time, on the trajectory's clock", "[view]") {
  retarget::TrajectoryFile t;
  t.trajectory.start_s = 1.0;
  t.beat_times = {1.0, 1.5, 2.0, 2.5, 3.0};
  t.beats_per_bar = 2;
  auto b = ginga_view::beat_at(t, 0);
  CHECK(b.beat == 0);
  CHECK(b.downbeat);
  CHECK(b.since_s == Approx(0).margin(1e-12));
  b = ginga_view::beat_at(t, 0.6);
  CHECK(b.beat == 1);
  CHECK_FALSE(b.downbeat);
  CHECK(b.since_s == Approx(0.1));
  CHECK(ginga_view::beat_at(t, 1.0).downbeat);
  CHECK(ginga_view::beat_at(t, -0.1).beat == -1);
}

TEST_CASE("The song sample heard at a dance time", "[view]") {
  CHECK(ginga_view::song_sample_at(0.25, 1.5, 100, 1000) == 175);
  CHECK(ginga_view::song_sample_at(-5, 1.5, 100, 1000) == 0);
  CHECK(ginga_view::song_sample_at(100, 1.5, 100, 1000) == 1000);
}

TEST_CASE("Inputs: a job, a TGA model danced on ginga_mini, a trajectory", "[view]") {
  const auto job = ginga_view::job_of_input(kScenes + "/samba_mini.yaml", kModels, kScenes);
  REQUIRE(job);
  CHECK(job->reference == "samba");
  const fs::path dir = test_util::temp_dir("view-inputs");
  const std::string trajectory = (dir / "dance.traj.json").string();
  tga::write_file_atomic(trajectory, "{\"format\": \"ginga-trajectory\"}");
  CHECK_FALSE(ginga_view::job_of_input(trajectory, kModels, kScenes));

  // A TGA model from the reference samba (analysed in memory).
  const retarget::RetargetRequest q = ginga_app::request_of_job(*job);
  REQUIRE(q.model_data);
  const std::string model = (dir / "samba.model.yaml").string();
  tga::write_file_atomic(model, tga::format_tga_model(*q.model_data));
  const auto model_job = ginga_view::job_of_input(model, kModels, kScenes);
  REQUIRE(model_job);
  CHECK(model_job->model == model);
  CHECK(fs::path(model_job->robot).filename() == "ginga_mini.xml");
  CHECK(fs::exists(model_job->robot));
  CHECK(fs::exists(model_job->scene));
  // A broken model is named.
  const std::string broken = (dir / "broken.yaml").string();
  tga::write_file_atomic(broken, "format: ginga-tga-model\nversion: 1\nstyle: [\n");
  CHECK_THAT(test_util::error_of([&] { ginga_view::job_of_input(broken, kModels, kScenes); }),
             Catch::Contains("broken.yaml"));
}

TEST_CASE("Live dance settings applied to a job", "[view]") {
  const ginga_app::Job job = short_job("samba_mini");
  // The job's own settings change nothing.
  const ginga_app::Job same = ginga_view::apply_settings(job, ginga_view::settings_of_job(job));
  CHECK(same.reference == job.reference);
  CHECK(same.resolution == job.resolution);
  CHECK(same.seed == job.seed);
  CHECK(same.mode == job.mode);
  CHECK(same.robot == job.robot);
  ginga_view::DanceSettings s;
  s.dance = ginga_view::DanceSettings::Dance::charleston;
  s.resolution = 2;
  s.variability = true;
  s.seed = 7;
  s.bpm = 120;
  s.follow = true;
  s.robot = ginga_app::available_robots(kModels, kScenes)[0];
  const ginga_app::Job j = ginga_view::apply_settings(job, s);
  CHECK(j.reference == "charleston");
  CHECK(j.resolution == 2);
  CHECK(j.variability);
  CHECK(j.seed == 7);
  CHECK(j.bpm == 120);
  CHECK(j.mode == retarget::FootMode::follow);
  CHECK(fs::path(j.robot).filename() == "ginga_h.xml");
  CHECK(fs::path(j.scene).filename() == "ginga_h_floor.xml");
  // Music given for the dance stays with another dance; a recording's own
  // beats go with the recording.
  ginga_app::Job with_song = job;
  with_song.beats = "song.wav";
  CHECK(ginga_view::apply_settings(with_song, s).beats == "song.wav");
  ginga_app::Job recording = job;
  recording.reference.clear();
  recording.recording = "dance.bvh", recording.beats = "dance.beats.txt";
  const ginga_app::Job from_recording = ginga_view::apply_settings(recording, s);
  CHECK(from_recording.recording.empty());
  CHECK(from_recording.beats.empty());
}

TEST_CASE("A job's show: trajectory, stick figures, TGA model on the robot", "[view]") {
  const ginga_view::DanceShow show = ginga_view::show_of_job(short_job("samba_mini"));
  CHECK(show.scene->nq == show.trajectory.nq);
  REQUIRE(show.robot_model);
  REQUIRE(show.synthesized.joints() == tga::kTga20JointCount);
  REQUIRE(show.captured.joints() == tga::kTga20JointCount);
  CHECK(show.captured_beats.size() >= 2);
  CHECK(show.song.empty());
  // The capture stands on the floor at the robot's size: its highest
  // point within 30 % of the synthesized (robot-sized) figure's.
  double captured_low = INFINITY, captured_high = -INFINITY, synth_high = -INFINITY;
  for (const auto& p : show.captured.positions)
    captured_low = std::min(captured_low, p.z()), captured_high = std::max(captured_high, p.z());
  for (const auto& p : show.synthesized.positions) synth_high = std::max(synth_high, p.z());
  CHECK(captured_low == Approx(0).margin(1e-9));
  CHECK(captured_high == Approx(synth_high).epsilon(0.3));
  // The synthesis spans the trajectory's clock.
  CHECK(show.synthesized.source.start_time_s == Approx(show.trajectory.key_times.front()));
}

TEST_CASE("Playback: kinematic replay and PD simulation, seeking back restarts", "[view]") {
  const ginga_view::DanceShow show = ginga_view::show_of_job(short_job("samba_mini"));
  const mjModel* m = show.scene.get();
  const auto& tr = show.trajectory.trajectory;
  ginga_view::Playback kin(show, ginga_view::PlaybackMode::kinematic);
  const int f = static_cast<int>(std::lround(1.5 * tr.rate_hz));
  kin.seek(1.5);
  const int root_q = m->jnt_qposadr[retarget::free_joint_of(m)];
  for (int i = 0; i < m->nq; ++i)
    if (i != root_q + 2)
      CHECK(kin.data()->qpos[i] == Approx(tr.qpos[static_cast<size_t>(f * m->nq + i)]).margin(1e-12));
  kin.seek(0);
  retarget::DataPtr d = retarget::make_data(m);
  mju_copy(d->qpos, kin.data()->qpos, m->nq);
  CHECK(retarget::lowest_geom_z(m, d.get(), kin.data()->qpos) == Approx(0).margin(1e-6));  // standing on the floor
  CHECK(kin.control_step() == nullptr);
  // Both feet flat on the floor at the start: a support polygon holding the
  // COM's projection.
  REQUIRE(kin.support().size() >= 4);
  const int root = kin.root_body();
  const Eigen::Vector2d com(kin.data()->subtree_com[3 * root], kin.data()->subtree_com[3 * root + 1]);
  CHECK(retarget::polygon_margin(kin.support(), com) > 0);

  ginga_view::Playback sim(show, ginga_view::PlaybackMode::simulation);
  sim.seek(1.0);
  REQUIRE(sim.control_step());
  const double settle = show.sim_options.settle_s;
  CHECK(sim.data()->time == Approx(1.0 + settle).margin(0.01));
  CHECK(sim.control_step()->normal_force > 0);
  CHECK(sim.control_step()->cop_margin_m > 0);  // the samba stands: CoP inside the feet
  CHECK(sim.control_step()->support.size() >= 3);
  CHECK(sim.support() == sim.control_step()->support);
  CHECK_FALSE(sim.fell());
  const size_t samples = sim.readouts().cop_margin_mm.size();
  CHECK(samples >= 1);
  // A wall-time budget stops short of the target and says how far it got.
  CHECK_FALSE(sim.seek(3.0, 0.0));
  CHECK(sim.time_s() >= 1.0);
  CHECK(sim.time_s() < 3.0);
  CHECK(sim.seek(3.0));
  CHECK(sim.time_s() == 3.0);
  sim.seek(0.2);  // back: the run restarts from the first pose
  CHECK(sim.data()->time == Approx(0.2 + settle).margin(0.01));
  CHECK(sim.readouts().cop_margin_mm.size() == 1);
}

TEST_CASE("A robot typed into the dance panel: resolved as ginga dance --robot, or why not", "[view]") {
  // A built-in name: the same choice as the robot list's.
  const auto mini = ginga_view::robot_typed_in("ginga_mini", kModels, kScenes);
  REQUIRE(mini.choice);
  CHECK(mini.error.empty());
  CHECK(fs::path(mini.choice->robot).filename() == "ginga_mini.xml");
  CHECK(fs::path(mini.choice->scene).filename() == "ginga_mini_floor.xml");
  CHECK(fs::path(mini.choice->map).filename() == "tga_map.yaml");
  // Its MJCF file typed in: the same robot, with its floor scene and map.
  const auto file = ginga_view::robot_typed_in(mini.choice->robot, kModels, kScenes);
  REQUIRE(file.choice);
  CHECK(fs::equivalent(file.choice->scene, mini.choice->scene));
  // A path that is not there: a message naming it, no choice.
  const auto bad = ginga_view::robot_typed_in("/no/such/robot.xml", kModels, kScenes);
  CHECK_FALSE(bad.choice);
  CHECK(bad.error.find("/no/such/robot.xml") != std::string::npos);
  // An MJCF with no map anywhere: refused, saying how to make one.
  const fs::path dir = test_util::temp_dir("typed_robot");
  fs::copy_file(kModels + "/ginga_mini/ginga_mini.xml", dir / "lonely.xml", fs::copy_options::overwrite_existing);
  const auto no_scene = ginga_view::robot_typed_in((dir / "lonely.xml").string(), kModels, kScenes);
  CHECK_FALSE(no_scene.choice);
  CHECK(no_scene.error.find("no scene with a floor") != std::string::npos);
  std::ofstream(dir / "scene.xml") << "<mujoco><include file='lonely.xml'/><worldbody><geom type='plane' size='0 0 1'/>"
                                      "</worldbody></mujoco>\n";
  const auto lonely = ginga_view::robot_typed_in((dir / "lonely.xml").string(), kModels, kScenes);
  CHECK_FALSE(lonely.choice);
  INFO(lonely.error);
  CHECK(lonely.error.find("ginga robot map") != std::string::npos);
  // A third-party robot folder (shared data): its MJCF, scene and map.
  const std::string g1 = test_util::shared_data("../robots/unitree_g1");
  if (!fs::exists(g1)) {
    WARN("SKIPPED: no shared robots (" << g1 << "): the third-party folder is not tested here");
    return;
  }
  const auto unitree = ginga_view::robot_typed_in("unitree_g1", kModels, kScenes);
  REQUIRE(unitree.choice);
  CHECK(fs::path(unitree.choice->robot).filename() == "g1.xml");
  CHECK_FALSE(unitree.choice->map.empty());
  // Its MJCF in the shared folder: the map found in the models/ folder naming it.
  const auto g1_file = ginga_view::robot_typed_in(g1 + "/g1.xml", kModels, kScenes);
  REQUIRE(g1_file.choice);
  CHECK(fs::equivalent(g1_file.choice->map, unitree.choice->map));
}
