// The viewer's panels (Dear ImGui), one small function each, drawn in one
// side window that fits 1280x720 (collapsible sections, a scrollbar). A
// panel reads the state and posts actions; it changes only what it shows
// (overlay toggles, speed, loop, the dance settings).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "tools/app/job.h"
#include "tools/view/dance_view.h"
#include "tools/view/view_state.h"

namespace ginga_view {

// Play/pause, steps by frame, beat and bar, loop, speed, screenshot.
void playback_panel(ViewState& state);
// The dance's time line: beats (short ticks), bars (long ticks, numbered),
// seconds below, now in red; a click or drag seeks (and pauses).
void timeline_panel(const DanceShow& show, ViewState& state);
// A disc that flashes on each beat (red on a downbeat), with the beat count.
void beat_panel(const DanceShow& show, const Playback& playback);
// Kinematic or simulation (posts the switch), catching-up and fall notes.
void mode_panel(const DanceShow& show, const Playback& playback, ViewState& state);
// Simulation readouts: CoP margin, peak torque share, tracking error.
void readouts_panel(const Playback& playback);
// The selected body's joints: angle against its limits, velocity, torque
// against the actuator's limit.
void body_panel(const BodyReadouts& body, PlaybackMode mode);
void overlays_panel(Overlays& overlays);
// Camera tracking (posts the toggle), keys and mouse, the show's facts.
void camera_panel(const mjvCamera& camera, ViewState& state);
void keys_panel();
void info_panel(const DanceShow& show, const std::string& message);

// The dance controls of a job: what re-synthesis changes.
class DanceControls {
 public:
  DanceControls(const ginga_app::Job& job, const std::string& models_dir, const std::string& scenes_dir);
  // Draws the controls; true when the dance must be made again.
  bool panel();
  // The job with the settings applied.
  ginga_app::Job edited() const { return apply_settings(job_, settings_); }
  // A robot typed in (robot_typed_in) offered and chosen: "" when it was,
  // else why not (the panel shows it).
  std::string choose_robot(const std::string& name_or_path);
  const std::optional<RobotChoice>& robot() const { return settings_.robot; }

 private:
  static constexpr int kResolutions[4] = {1, 2, 4, 8};
  ginga_app::Job job_;
  std::string models_dir_, scenes_dir_;
  DanceSettings settings_;
  std::vector<RobotChoice> robots_;
  bool robot_file_panel();
  int dance_ = 0, resolution_index_ = 2, robot_ = -1;
  float bpm_ = 0;
  char robot_file_[512] = "";  // a robot name, folder or MJCF typed in
  std::string robot_error_;    // why the robot typed in was not taken
};

}  // namespace ginga_view
