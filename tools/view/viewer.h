// ginga view's window: the show playing with its panels, live
// re-synthesis of a job, the song, mouse and keys (view_state.h), and
// scripted input for tests (input_script.h).
#pragma once
#include <memory>
#include <optional>
#include <string>

#include "tools/app/job.h"
#include "tools/view/dance_view.h"
#include "tools/view/input_script.h"

namespace ginga_view {

struct ViewerOptions {
  int width = 1280, height = 720;
  bool simulate = false;
  std::vector<ScriptStep> script;      // empty: interactive
  std::string models_dir, scenes_dir;  // the robots offered in the dance panel
};

// Runs until the window closes (Esc, q, the window's close button, or the
// script's end); returns the exit code.
int run_viewer(std::unique_ptr<DanceShow> show, const std::optional<ginga_app::Job>& job, const ViewerOptions& options);

}  // namespace ginga_view
