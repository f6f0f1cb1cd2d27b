// view: the dance in a window (tools/view/viewer.h); --screenshot renders
// offscreen. render: every frame offscreen, to PNG files or an MP4. Both
// open a job, a TGA model, a trajectory or a raw recording
// (tools/view/inputs.h), and refuse at once when no display opens.
#include <cmath>

#include "tools/commands.h"
#include "tools/view/input_script.h"
#include "tools/view/inputs.h"
#include "tools/view/offscreen.h"
#include "tools/view/view_state.h"
#include "tools/view/viewer.h"
#include "tools/view/window.h"

namespace ginga_cli {

namespace {

struct ShowOptions {
  std::string input, robot, audio, beats;
  double audio_offset = NAN;
  bool simulate = false;

  void add(CLI::App* cmd) {
    cmd->add_option("INPUT", input,
                    "Job (.yaml), TGA model (.yaml, danced on ginga_mini), trajectory (.json from ginga retarget: on "
                    "the robot it names), "
                    "or a recording (.bvh .csv .json, a music-to-dance folder: its stick figure)")
        ->required()
        ->check(CLI::ExistingPath);
    cmd->add_option("--robot", robot, "Scene MJCF holding the robot, overriding the job's or the trajectory's")
        ->check(CLI::ExistingFile);
    cmd->add_option("--audio", audio,
                    "The song: a job dances to its beats (aubio); a trajectory's beats came from it; a recording's "
                    "beats are tracked in it")
        ->check(CLI::ExistingFile);
    cmd->add_option("--audio-offset", audio_offset,
                    "With --audio: the song time (s) of the beats' clock zero (a recording: of its first frame; "
                    "default 0, or a music-to-dance "
                    "config.json)");
    cmd->add_option("--beats", beats, "A recording's beat file (one time per line, or ginga beats output)")
        ->check(CLI::ExistingFile);
    cmd->add_flag("--simulate", simulate,
                  "Simulation mode (PD tracking in MuJoCo, as ginga check); default: kinematic replay");
  }

  ginga_view::ShowRequest request() const {
    return {input, robot, audio, beats, audio_offset, models_dir(), scenes_dir()};
  }
};

struct ViewRequest {
  ShowOptions show;
  std::string screenshot, script;
  double at_s = 1.0;
  int width = 1280, height = 720, frames = 60;
  bool overwrite = false;
};

int run_view(const ViewRequest& q) {
  ginga_view::require_display("view");
  if (!q.screenshot.empty()) ginga_view::refuse_existing(q.screenshot, q.overwrite);
  const std::vector<ginga_view::ScriptStep> script =
      q.script.empty() ? std::vector<ginga_view::ScriptStep>{} : ginga_view::read_input_script(q.script);
  const ginga_view::ShowRequest request = q.show.request();
  const auto job = ginga_view::job_of_request(request);
  auto show = std::make_unique<ginga_view::DanceShow>(ginga_view::show_of_request(request, job));
  if (!q.screenshot.empty())
    return ginga_view::write_screenshot(
        *show, {q.screenshot, q.at_s, q.width, q.height, q.frames, q.show.simulate && !show->recording_only()});
  return ginga_view::run_viewer(std::move(show), job,
                                {q.width, q.height, q.show.simulate, script, models_dir(), scenes_dir()});
}

struct RenderOptions {
  ShowOptions show;
  ginga_view::RenderRequest render;
  bool overwrite = false;
};

int run_render(const RenderOptions& q) {
  ginga_view::require_display("render");
  ginga_view::refuse_existing(q.render.output, q.overwrite);
  const ginga_view::ShowRequest request = q.show.request();
  const ginga_view::DanceShow show = ginga_view::show_of_request(request, ginga_view::job_of_request(request));
  ginga_view::RenderRequest r = q.render;
  r.simulate = q.show.simulate && !show.recording_only();
  return ginga_view::render_frames(show, r);
}

}  // namespace

int render_video(const VideoRequest& v) {
  RenderOptions q;
  q.show.input = v.trajectory, q.show.robot = v.scene, q.show.audio = v.song;
  q.render.output = v.output, q.render.width = v.width, q.render.height = v.height, q.overwrite = v.overwrite;
  return run_render(q);
}

int view_window(const std::string& trajectory, const std::string& scene, const std::string& song) {
  ViewRequest q;
  q.show.input = trajectory, q.show.robot = scene, q.show.audio = song;
  return run_view(q);
}

void add_view_command(CLI::App& app, Action& action) {
  auto* cmd =
      app.add_subcommand("view", "Watch the dance in a window (MuJoCo rendering, ImGui panels), or write a screenshot");
  cmd->footer("Keys and mouse in the window:\n" + ginga_view::keys_help() +
              "Without a display: xvfb-run -a ginga view ... (with --screenshot or --script).");
  auto q = std::make_shared<ViewRequest>();
  q->show.add(cmd);
  cmd->add_option("--screenshot", q->screenshot,
                  "Render offscreen (hidden window; works under xvfb-run) and write this PNG");
  cmd->add_flag("--overwrite", q->overwrite, "Replace an existing --screenshot");
  add_ranged_option(cmd, "--at", q->at_s, "Screenshot time (s into the dance)", 0.0, 36000.0);
  cmd->add_option(
         "--script", q->script,
         "Replay input from a file (keys, clicks, drags, waits, state lines, screenshots: tools/view/input_script.h)")
      ->check(CLI::ExistingFile);
  add_ranged_option(cmd, "--width", q->width, "Window width (pixels)", 64, 8192);
  add_ranged_option(cmd, "--height", q->height, "Window height (pixels)", 64, 8192);
  add_ranged_option(cmd, "--frames", q->frames, "Screenshot: frames rendered first (the frame rate is reported)", 1,
                    100000);
  cmd->callback([=, &action] {
    if (!q->screenshot.empty() && !q->script.empty())
      throw CLI::ValidationError("--script", "replays input into the window: not with --screenshot");
    action = [=] { return run_view(*q); };
  });
}

void add_render_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "render", "Render the dance offscreen to PNG frames (a folder) or an MP4 (ffmpeg), beat indicator burnt in");
  cmd->footer("Without a display: xvfb-run -a ginga render ...");
  auto q = std::make_shared<RenderOptions>();
  q->show.add(cmd);
  ginga_view::RenderRequest& r = q->render;
  cmd->add_option("-o,--output", r.output, "out.mp4 (.mkv, .mov) or a folder for frame_NNNNN.png")->required();
  add_ranged_option(cmd, "--fps", r.fps, "Frames per second", 1.0, 240.0);
  add_ranged_option(cmd, "--from", r.from_s, "Start (s into the dance)", 0.0, 36000.0);
  add_ranged_option(cmd, "--to", r.to_s, "End (s into the dance; 0: the end)", 0.0, 36000.0);
  add_ranged_option(cmd, "--width", r.width, "Frame width (pixels, even for MP4)", 64, 8192);
  add_ranged_option(cmd, "--height", r.height, "Frame height (pixels, even for MP4)", 64, 8192);
  cmd->add_flag("--no-song", r.no_song, "MP4 without the song");
  cmd->add_flag("--overwrite", q->overwrite, "Replace an existing output");
  cmd->callback([=, &action] {
    if (ginga_view::is_video(q->render.output) && (q->render.width % 2 || q->render.height % 2))
      throw CLI::ValidationError("--width/--height", "H.264 needs even frame sizes");
    action = [=] { return run_render(*q); };
  });
}

}  // namespace ginga_cli
