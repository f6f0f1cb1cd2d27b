#include "tools/view/inputs.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "sim/sim.h"
#include "tga/audio_beats.h"
#include "tga/import.h"
#include "tga/position_io.h"
#include "tga/tga.h"
#include "tools/app/dance.h"

namespace ginga_view {

namespace fs = std::filesystem;

namespace {

std::shared_ptr<const mjModel> floor_model() {
  // A floor, light and nothing else, from memory (a virtual file).
  static const char kFloor[] =
      "<mujoco model='floor'><visual><headlight ambient='0.4 0.4 0.4' diffuse='0.6 0.6 0.6'/></visual>"
      "<asset><texture name='grid' type='2d' builtin='checker' rgb1='0.2 0.3 0.4' rgb2='0.1 0.2 0.3' width='512' "
      "height='512'/>"
      "<material name='grid' texture='grid' texrepeat='8 8' reflectance='0.1'/></asset>"
      "<worldbody><light pos='0 0 3' dir='0 0 -1' directional='true'/><geom name='floor' type='plane' size='0 0 0.05' "
      "material='grid'/>"
      "</worldbody></mujoco>";
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  mj_makeEmptyFileVFS(vfs.get(), "floor.xml", static_cast<int>(sizeof kFloor - 1));
  std::memcpy(vfs->filedata[vfs->nfile - 1], kFloor, sizeof kFloor - 1);
  char error[500] = "";
  mjModel* m = mj_loadXML("floor.xml", vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!m) throw std::runtime_error(std::string("the floor scene does not load: ") + error);
  return {m, [](const mjModel* p) { mj_deleteModel(const_cast<mjModel*>(p)); }};
}

// Beats on the recording's clock, from a beat file or a song.
tga::BeatList recording_beats(const tga::Recording& rec, const std::string& beats, const std::string& audio,
                              double offset) {
  const double t0 = tga::frame_time(rec, 0), t1 = tga::frame_time(rec, rec.frames() - 1);
  if (!audio.empty()) {
    const tga::AudioBeats ab = tga::track_beats_from_audio(audio);
    std::printf("beats: %zu tracked in %s: %.2f BPM; the recording starts %.2f s into the song\n",
                ab.beats.times.size(), audio.c_str(), ab.bpm, offset);
    return tga::beats_on_motion_clock(ab.beats, offset, t0, t1, 4);
  }
  tga::BeatList b = tga::read_beat_file(beats, std::nullopt);
  if (b.clock == tga::BeatClock::song) return tga::beats_on_motion_clock(b, offset, t0, t1, 4);
  return b;
}

}  // namespace

std::optional<ginga_app::Job> job_of_input(const std::string& path, const std::string& models_dir,
                                           const std::string& scenes_dir) {
  const InputKind kind = kind_of_input(path);
  if (kind == InputKind::job) return ginga_app::load_job(path);
  if (kind != InputKind::tga_model) return std::nullopt;
  tga::load_tga_model(path);  // a malformed model fails here, named
  ginga_app::Job job;
  job.path = path;
  job.model = path;
  job.seconds = 20;
  job.robot = (fs::path(models_dir) / "ginga_mini" / "ginga_mini.xml").string();
  job.scene = (fs::path(scenes_dir) / "ginga_mini_floor.xml").string();
  return job;
}

std::string scene_of_trajectory(const retarget::TrajectoryFile& t, const std::string& trajectory_path,
                                const std::string& models_dir, const std::string& scenes_dir) {
  fs::path robot = t.robot_path;
  if (robot.is_relative() && !fs::exists(robot)) robot = fs::path(trajectory_path).parent_path() / t.robot_path;
  const std::vector<RobotChoice> builtin = ginga_app::available_robots(models_dir, scenes_dir);
  std::error_code ec;
  for (const RobotChoice& r : builtin)
    if (fs::equivalent(r.robot, robot, ec)) return r.scene;
  // The file named from another working folder: the built-in robot of that name.
  for (const RobotChoice& r : builtin)
    if (!fs::exists(robot) && r.name == t.robot_name &&
        fs::path(t.robot_path).filename() == fs::path(r.robot).filename())
      return r.scene;
  if (t.robot_path.empty() || !fs::exists(robot))
    throw tga::InputError(
        trajectory_path, 0,
        "its robot '" + t.robot_path + "' is not there: give the scene holding it (--robot SCENE.xml)");
  std::printf("view: %s is not a built-in robot: shown from its own file (--robot SCENE.xml for a floor scene)\n",
              robot.c_str());
  return robot.string();
}

DanceShow show_of_recording(const std::string& path, const std::string& beats, const std::string& audio,
                            double audio_offset_s) {
  DanceShow s;
  s.title = path;
  s.scene_path = "(floor)";
  s.scene = floor_model();
  tga::Recording rec = tga::import_motion(path, tga::ImportOptions{}).tga20;
  if (rec.frames() < 2) throw tga::InputError(path, 0, "fewer than two frames: nothing to play");
  auto& tr = s.trajectory.trajectory;
  tr.frames = rec.frames();
  tr.rate_hz = rec.frame_rate_hz;
  tr.start_s = tga::frame_time(rec, 0);
  s.trajectory.robot_name = "(recording)";
  s.trajectory.mode = "recording";
  const double offset = std::isnan(audio_offset_s) ? tga::music_to_dance_song_offset(path) : audio_offset_s;
  if (!beats.empty() || !audio.empty()) {
    const tga::BeatList b = recording_beats(rec, beats, audio, offset);
    // beat_times[0] a downbeat, as in a trajectory.
    const size_t first = static_cast<size_t>(b.downbeat % 4);
    s.trajectory.beat_times.assign(b.times.begin() + static_cast<long>(std::min(first, b.times.size())), b.times.end());
    s.trajectory.beats_per_bar = 4;
  }
  if (!audio.empty()) s.song = audio, s.song_offset_s = offset - tr.start_s;
  // On the floor under its mean centroid.
  tga::Vec3 mean = tga::Vec3::Zero();
  double lowest = INFINITY;
  for (const tga::Vec3& p : rec.positions)
    mean += p / static_cast<double>(rec.positions.size()), lowest = std::min(lowest, p.z());
  for (tga::Vec3& p : rec.positions) p -= tga::Vec3(mean.x(), mean.y(), lowest);
  s.captured = std::move(rec);
  return s;
}

std::optional<ginga_app::Job> job_of_request(const ShowRequest& q) {
  auto job = job_of_input(q.input, q.models_dir, q.scenes_dir);
  if (job && !q.robot.empty()) job->scene = q.robot;
  if (job && !q.audio.empty() && job->recording.empty()) job->beats = q.audio;
  return job;
}

DanceShow show_of_request(const ShowRequest& q, const std::optional<ginga_app::Job>& job) {
  DanceShow show;
  const double offset = std::isnan(q.audio_offset_s) ? 0 : q.audio_offset_s;
  if (job) {
    std::printf("retargeting %s%s ...\n", q.input.c_str(),
                q.audio.empty() ? "" : (" to the beats of " + q.audio).c_str());
    std::fflush(stdout);
    const auto start = std::chrono::steady_clock::now();
    show = show_of_job(*job);
    std::printf("retargeted in %.1f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  } else if (kind_of_input(q.input) == InputKind::recording) {
    // As ginga dance: the song beside the recording when no beats are given.
    std::string audio = q.audio;
    if (audio.empty() && q.beats.empty()) audio = ginga_app::song_of_recording(q.input);
    if (audio != q.audio) std::printf("view: the song beside the recording: %s (its beats tracked)\n", audio.c_str());
    return show_of_recording(q.input, q.beats, audio, q.audio_offset_s);
  } else {
    const retarget::TrajectoryFile t = sim::read_trajectory_json(q.input);
    show = show_of_trajectory(q.input,
                              q.robot.empty() ? scene_of_trajectory(t, q.input, q.models_dir, q.scenes_dir) : q.robot);
  }
  if (!q.audio.empty()) show.song = q.audio, show.song_offset_s = offset;
  return show;
}

}  // namespace ginga_view
