// Offscreen work in a hidden window (works under xvfb-run): a screenshot
// with the frame rate measured, and every frame of a span to PNG files or
// to an MP4 through ffmpeg, the song muxed in.
#pragma once
#include <string>

#include "tools/view/dance_view.h"

namespace ginga_view {

// An existing output (a file, or a non-empty folder of frames) refused
// without overwrite (tga::InputError naming --overwrite).
void refuse_existing(const std::string& path, bool overwrite);

struct ScreenshotRequest {
  std::string output;
  double at_s = 1.0;
  int width = 1280, height = 720;
  int frames = 60;  // rendered at the same instant to measure the frame rate
  bool simulate = false;
};
int write_screenshot(const DanceShow& show, const ScreenshotRequest& q);

struct RenderRequest {
  std::string output;                     // .mp4 .mkv .mov, or a folder for frame_NNNNN.png
  double fps = 30, from_s = 0, to_s = 0;  // to 0: the end
  int width = 1280, height = 720;
  bool simulate = false, no_song = false;
};
bool is_video(const std::string& path);
int render_frames(const DanceShow& show, const RenderRequest& q);

}  // namespace ginga_view
