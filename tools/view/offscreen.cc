#include "tools/view/offscreen.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "tga/output.h"
#include "tga/tga.h"
#include "tools/progress.h"
#include "tools/view/window.h"

namespace ginga_view {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Raw RGB frames into ffmpeg (H.264), the song muxed from the dance's start.
std::string ffmpeg_command(const DanceShow& show, const RenderRequest& q, bool with_song, const std::string& tmp) {
  std::string cmd = "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " + std::to_string(q.width) + "x" +
                    std::to_string(q.height) + " -r " + std::to_string(q.fps) + " -i -";
  if (with_song) {
    const double song_start = show.song_time(q.from_s);
    cmd += song_start >= 0 ? " -ss " + std::to_string(song_start) + " -i " + quoted(show.song)
                           : " -itsoffset " + std::to_string(-song_start) + " -i " + quoted(show.song);
    cmd += " -map 0:v -map 1:a -c:a aac -shortest";
  }
  return cmd + " -c:v libx264 -pix_fmt yuv420p -preset veryfast " + quoted(tmp);
}

// Where the frames go: ffmpeg's pipe (into a held temporary renamed at
// the end; ffmpeg dies with ginga), or a folder of PNGs.
class FrameSink {
 public:
  FrameSink(const DanceShow& show, const RenderRequest& q, bool with_song) : q_(q) {
    if (!is_video(q.output)) {
      fs::create_directories(q.output);
      return;
    }
    tmp_ = std::make_unique<tga::TemporaryOutput>(q.output, fs::path(q.output).extension().string());
    ffmpeg_ = std::make_unique<tga::ChildInputPipe>(ffmpeg_command(show, q, with_song, tmp_->name()));
    if (!ffmpeg_->stream())
      throw tga::InputError(q.output, 0, "cannot start ffmpeg (install it: tools/install-deps.sh)");
  }
  void write(const std::vector<unsigned char>& rgb, int frame) {
    if (!ffmpeg_) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", frame);
      write_png((fs::path(q_.output) / name).string(), rgb, q_.width, q_.height);
    } else if (std::fwrite(rgb.data(), 1, rgb.size(), ffmpeg_->stream()) != rgb.size()) {
      throw tga::InputError(q_.output, 0, "ffmpeg stopped taking frames");
    }
  }
  void finish() {
    if (!ffmpeg_) return;
    const int rc = ffmpeg_->close();
    std::error_code ec;
    const auto bytes = fs::file_size(tmp_->name(), ec);
    if (rc != 0 || ec || bytes == 0)
      throw tga::InputError(q_.output, 0, "ffmpeg failed (exit " + std::to_string(rc) + ")");
    tmp_->commit();
  }

 private:
  const RenderRequest& q_;
  std::unique_ptr<tga::TemporaryOutput> tmp_;  // outlives ffmpeg_ (destroyed after it)
  std::unique_ptr<tga::ChildInputPipe> ffmpeg_;
};

}  // namespace

void refuse_existing(const std::string& path, bool overwrite) {
  if (is_video(path)) return tga::require_writable_output(path, overwrite);  // the policy of every output file
  std::error_code ec;
  if (overwrite || !fs::exists(path, ec)) return;
  if (fs::is_directory(path, ec) && fs::is_empty(path, ec)) return;
  throw tga::InputError(path, 0, "exists (give --overwrite to replace it)");
}

bool is_video(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  return ext == ".mp4" || ext == ".mkv" || ext == ".mov";
}

int write_screenshot(const DanceShow& show, const ScreenshotRequest& q) {
  Window window(q.width, q.height, false, "ginga view");
  const PlaybackMode mode = q.simulate ? PlaybackMode::simulation : PlaybackMode::kinematic;
  Playback playback(show, mode);
  DanceRenderer renderer(show.scene.get());
  renderer.frame_camera(show, playback);
  const Overlays overlays;
  playback.seek(q.at_s);
  const mjrRect viewport = window.viewport();
  const auto start = Clock::now();
  for (int i = 0; i < q.frames; ++i) {
    renderer.render(show, playback, overlays, viewport, status_line(show, playback));
    window.swap();
  }
  const double fps = q.frames / std::chrono::duration<double>(Clock::now() - start).count();
  write_png(q.output, renderer.read_rgb(viewport), viewport.width, viewport.height);
  std::printf("view: %dx%d screenshot at t %.2f s (%s) -> %s; %d frames rendered at %.1f frames/s\n", viewport.width,
              viewport.height, playback.time_s(), mode == PlaybackMode::simulation ? "simulation" : "kinematic",
              q.output.c_str(), q.frames, fps);
  return 0;
}

int render_frames(const DanceShow& show, const RenderRequest& q) {
  const double end = q.to_s > 0 ? std::min(q.to_s, show.duration_s()) : show.duration_s();
  if (q.from_s >= end)
    throw tga::InputError("--from", 0, "starts after the dance ends (" + std::to_string(show.duration_s()) + " s)");
  const int frames = static_cast<int>(std::floor((end - q.from_s) * q.fps + 1e-9)) + 1;
  Window window(q.width, q.height, false, "ginga render");
  const mjrRect viewport = window.viewport();
  if (viewport.width != q.width || viewport.height != q.height)
    throw tga::InputError(
        "display", 0,
        "the frame is " + std::to_string(viewport.width) + "x" + std::to_string(viewport.height) +
            ", not the size asked: is the X screen smaller? (xvfb-run -a -s '-screen 0 1920x1080x24')");
  Playback playback(show, q.simulate ? PlaybackMode::simulation : PlaybackMode::kinematic);
  DanceRenderer renderer(show.scene.get());
  renderer.frame_camera(show, playback);
  const Overlays overlays;
  const bool with_song = is_video(q.output) && !show.song.empty() && !q.no_song;
  FrameSink sink(show, q, with_song);
  std::printf("render: %d frames %dx%d at %.0f frames/s (%.2f-%.2f s, %s)%s -> %s\n", frames, q.width, q.height, q.fps,
              q.from_s, end, q.simulate ? "simulation" : "kinematic", with_song ? (", song " + show.song).c_str() : "",
              q.output.c_str());
  std::fflush(stdout);
  ginga_cli::Progress bar("render", frames, " frames");
  const auto start = Clock::now();
  for (int f = 0; f < frames; ++f) {
    playback.seek(q.from_s + f / q.fps);
    renderer.render(show, playback, overlays, viewport, status_line(show, playback));
    sink.write(renderer.read_rgb(viewport), f);
    window.swap();
    bar.update(f + 1);
  }
  sink.finish();
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf("render: %d frames in %.1f s (%.1f frames/s)%s -> %s\n", frames, wall, frames / wall,
              playback.fell() ? "; the robot fell" : "", q.output.c_str());
  return 0;
}

}  // namespace ginga_view
