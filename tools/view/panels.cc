#include "tools/view/panels.h"

#include <imgui.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <random>

namespace ginga_view {

namespace {

namespace fs = std::filesystem;

const ImVec4 kWarn(1, 0.8f, 0.2f, 1), kBad(1, 0.3f, 0.3f, 1);

void plot(const char* label, const std::deque<float>& values, const char* unit, float lo = FLT_MAX,
          float hi = FLT_MAX) {
  std::vector<float> v(values.begin(), values.end());
  char overlay[64];
  std::snprintf(overlay, sizeof overlay, "%.1f %s", v.empty() ? 0.0f : v.back(), unit);
  ImGui::PlotLines(label, v.data(), static_cast<int>(v.size()), 0, overlay, lo, hi, ImVec2(0, 44));
}

void step_buttons(ViewState& state, const char* label, StepUnit unit) {
  ImGui::PushID(label);
  if (ImGui::SmallButton("<")) state.post({Command::step, unit, -1});
  ImGui::SameLine(0, 2);
  if (ImGui::SmallButton(">")) state.post({Command::step, unit, 1});
  ImGui::SameLine(0, 4);
  ImGui::TextUnformatted(label);
  ImGui::PopID();
}

// Bar numbers every `every` bars where they fit, seconds every 1, 5 or 10 s.
void timeline_labels(ImDrawList* dl, const DanceShow& show, ImVec2 p, float width, float height) {
  const double duration = show.duration_s(), start = show.trajectory.trajectory.start_s;
  const auto& beats = show.trajectory.beat_times;
  const size_t bar = show.trajectory.beats_per_bar > 0 ? static_cast<size_t>(show.trajectory.beats_per_bar) : 0;
  const double bar_px = bar && beats.size() > bar ? (beats[bar] - beats[0]) / duration * width : width;
  const size_t every = std::max<size_t>(1, static_cast<size_t>(std::ceil(22 / std::max(1.0, bar_px))));
  for (size_t i = 0; bar && i < beats.size(); i += bar) {
    if (i / bar % every || beats[i] - start < 0 || beats[i] - start > duration) continue;
    const float x = p.x + static_cast<float>((beats[i] - start) / duration) * width;
    dl->AddText(ImVec2(x + 2, p.y), IM_COL32(255, 200, 80, 255), std::to_string(i / bar + 1).c_str());
  }
  const double tick = duration > 60 ? 10 : duration > 12 ? 5 : 1;
  for (double t = 0; t <= duration + 1e-9; t += tick) {
    const float x = p.x + static_cast<float>(t / duration) * width;
    dl->AddLine(ImVec2(x, p.y + height), ImVec2(x, p.y + height + 4), IM_COL32(200, 200, 200, 255));
    dl->AddText(ImVec2(x + 2, p.y + height), IM_COL32(200, 200, 200, 255),
                (std::to_string(static_cast<int>(t)) + "s").c_str());
  }
}

}  // namespace

void playback_panel(ViewState& state) {
  if (ImGui::Button(state.playing ? "pause" : "play", ImVec2(60, 0))) state.post({Command::play_pause});
  ImGui::SameLine();
  if (ImGui::Button("start")) state.post({Command::restart});
  ImGui::SameLine();
  ImGui::Checkbox("loop", &state.loop);
  ImGui::SameLine();
  if (ImGui::Button("screenshot")) state.post({Command::screenshot});
  step_buttons(state, "frame", StepUnit::frame);
  ImGui::SameLine(0, 16);
  step_buttons(state, "beat", StepUnit::beat);
  ImGui::SameLine(0, 16);
  step_buttons(state, "bar", StepUnit::bar);
  float sp = static_cast<float>(state.speed);
  if (ImGui::SliderFloat("speed", &sp, 0.1f, 2.0f)) state.speed = sp;
}

void timeline_panel(const DanceShow& show, ViewState& state) {
  const float width = std::max(100.0f, ImGui::GetContentRegionAvail().x), bar_row = 14, height = 22;
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("timeline", ImVec2(width, bar_row + height + 16));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 top(p.x, p.y + bar_row);
  dl->AddRectFilled(top, ImVec2(p.x + width, top.y + height), IM_COL32(40, 40, 48, 255));
  const double duration = std::max(1e-6, show.duration_s()), start = show.trajectory.trajectory.start_s;
  const int bar = show.trajectory.beats_per_bar;
  for (size_t i = 0; i < show.trajectory.beat_times.size(); ++i) {
    const double bt = show.trajectory.beat_times[i] - start;
    if (bt < 0 || bt > duration) continue;
    const float x = p.x + static_cast<float>(bt / duration) * width;
    const bool downbeat = bar > 0 && i % static_cast<size_t>(bar) == 0;
    dl->AddLine(ImVec2(x, top.y + (downbeat ? 0 : height * 0.55f)), ImVec2(x, top.y + height),
                downbeat ? IM_COL32(255, 200, 80, 255) : IM_COL32(160, 160, 170, 255));
  }
  timeline_labels(dl, show, ImVec2(p.x, p.y), width, bar_row + height);
  const float now = p.x + static_cast<float>(state.time_s / duration) * width;
  dl->AddLine(ImVec2(now, top.y), ImVec2(now, top.y + height), IM_COL32(255, 60, 60, 255), 2);
  if (ImGui::IsItemActive()) {
    state.time_s = std::clamp(static_cast<double>((ImGui::GetIO().MousePos.x - p.x) / width), 0.0, 1.0) * duration;
    state.playing = false;
  }
  ImGui::Text("%.2f / %.2f s", state.time_s, show.duration_s());
}

void beat_panel(const DanceShow& show, const Playback& playback) {
  const BeatAt beat = beat_at(show.trajectory, playback.time_s());
  const ImVec2 p = ImGui::GetCursorScreenPos();
  const float r = 11;
  const ImU32 lit = beat.downbeat ? IM_COL32(255, 50, 50, 255) : IM_COL32(255, 220, 40, 255);
  ImGui::GetWindowDrawList()->AddCircleFilled(ImVec2(p.x + r, p.y + r), r,
                                              beat.flash() ? lit : IM_COL32(70, 70, 80, 255));
  ImGui::Dummy(ImVec2(2 * r + 4, 2 * r));
  ImGui::SameLine();
  const int bar = show.trajectory.beats_per_bar;
  if (show.trajectory.beat_times.empty())
    ImGui::TextUnformatted("no beats (give --beats or --audio)");
  else if (bar > 0)
    ImGui::Text("bar %d, beat %d of %d   (beat %d of %zu)", beat.beat < 0 ? 0 : beat.beat / bar + 1,
                beat.beat < 0 ? 0 : beat.beat % bar + 1, bar, beat.beat + 1, show.trajectory.beat_times.size());
  else
    ImGui::Text("beat %d of %zu", beat.beat + 1, show.trajectory.beat_times.size());
}

void mode_panel(const DanceShow& show, const Playback& playback, ViewState& state) {
  if (show.recording_only()) {
    ImGui::TextUnformatted("a recording: kinematic replay only");
    return;
  }
  int m = state.mode == PlaybackMode::simulation ? 1 : 0;
  const int was = m;
  ImGui::RadioButton("kinematic (reference)", &m, 0);
  ImGui::SameLine();
  ImGui::RadioButton("simulation (PD)", &m, 1);
  if (m != was) state.post({Command::switch_mode});
  if (state.catching_up) ImGui::TextColored(kWarn, "simulating to %.2f s: at %.2f s", state.time_s, playback.time_s());
  if (playback.fell()) ImGui::TextColored(kBad, "fell at %.2f s", playback.fell_at_s());
}

void readouts_panel(const Playback& playback) {
  if (playback.mode() != PlaybackMode::simulation) {
    ImGui::TextDisabled("simulation only (k)");
    return;
  }
  const auto& r = playback.readouts();
  plot("CoP margin", r.cop_margin_mm, "mm");
  plot("peak torque", r.torque_share, "of limit");
  plot("tracking", r.tracking_error_deg, "deg");
}

void body_panel(const BodyReadouts& body, PlaybackMode mode) {
  if (body.body < 0) {
    ImGui::TextDisabled("double-click a body to see its joints");
    return;
  }
  ImGui::Text("%s: %zu joint%s", body.name.c_str(), body.joints.size(), body.joints.size() == 1 ? "" : "s");
  if (mode == PlaybackMode::simulation) ImGui::TextDisabled("ctrl + right drag pushes it, ctrl + left drag twists it");
  for (const JointReadout& j : body.joints) {
    ImGui::PushID(j.joint);
    ImGui::Separator();
    const float lo = static_cast<float>(j.range[0] * 180 / M_PI), hi = static_cast<float>(j.range[1] * 180 / M_PI);
    if (j.limited)
      ImGui::Text("%s  (limits %.0f .. %.0f deg)", j.name.c_str(), lo, hi);
    else
      ImGui::Text("%s  (no limits)", j.name.c_str());
    plot("angle", j.angle_deg, "deg", j.limited ? lo : FLT_MAX, j.limited ? hi : FLT_MAX);
    plot("velocity", j.velocity_deg_s, "deg/s");
    const float tl = static_cast<float>(j.torque_limit_nm);
    if (j.actuator < 0)
      ImGui::TextDisabled("no actuator");
    else if (mode != PlaybackMode::simulation)
      ImGui::TextDisabled("torque: simulation only (k)");
    else
      plot(tl > 0 ? "torque (limit)" : "torque", j.torque_nm, "N m", tl > 0 ? -tl : FLT_MAX, tl > 0 ? tl : FLT_MAX);
    ImGui::PopID();
  }
}

void overlays_panel(Overlays& overlays) {
  const std::pair<const char*, bool*> toggles[] = {
      {"COM on the floor", &overlays.com},          {"support polygon", &overlays.support},
      {"centre of pressure", &overlays.cop},        {"contact forces", &overlays.contact_forces},
      {"self-collision", &overlays.self_collision}, {"stick figures", &overlays.stick_figures},
      {"TGA spheres", &overlays.spheres},           {"centroid paths", &overlays.centroid_paths}};
  for (size_t i = 0; i < std::size(toggles); ++i) {
    if (i % 2) ImGui::SameLine(200);
    ImGui::Checkbox(toggles[i].first, toggles[i].second);
  }
  if (!ImGui::TreeNode("spheres and paths of")) return;
  for (int j = 0; j < tga::kTga20JointCount; ++j) {
    bool on = overlays.sphere_joints[static_cast<size_t>(j)];
    if (j % 3) ImGui::SameLine(static_cast<float>(j % 3) * 125);
    if (ImGui::Checkbox(std::string(tga::tga20_name(j)).c_str(), &on))
      overlays.sphere_joints[static_cast<size_t>(j)] = on;
  }
  ImGui::TreePop();
}

void camera_panel(const mjvCamera& camera, ViewState& state) {
  bool tracking = camera.type == mjCAMERA_TRACKING;
  if (ImGui::Checkbox("camera tracks the robot", &tracking)) state.post({Command::camera_tracking});
}

void keys_panel() { ImGui::TextUnformatted(keys_help().c_str()); }

void info_panel(const DanceShow& show, const std::string& message) {
  const auto& t = show.trajectory;
  ImGui::TextWrapped("%s: %s, %d frames at %.0f Hz, %s", show.title.c_str(), t.robot_name.c_str(), t.trajectory.frames,
                     t.trajectory.rate_hz, t.mode.c_str());
  if (!message.empty()) ImGui::TextWrapped("%s", message.c_str());
}

DanceControls::DanceControls(const ginga_app::Job& j, const std::string& models_dir, const std::string& scenes_dir)
    : job_(j),
      models_dir_(models_dir),
      scenes_dir_(scenes_dir),
      settings_(settings_of_job(j)),
      robots_(ginga_app::available_robots(models_dir, scenes_dir)),
      bpm_(static_cast<float>(j.bpm)) {
  for (int i = 0; i < 4; ++i)
    if (kResolutions[i] == j.resolution) resolution_index_ = i;
  std::error_code ec;
  for (size_t i = 0; i < robots_.size(); ++i)
    if (fs::equivalent(robots_[i].robot, j.robot, ec)) robot_ = static_cast<int>(i);
}

std::string DanceControls::choose_robot(const std::string& name_or_path) {
  const TypedRobot typed = robot_typed_in(name_or_path, models_dir_, scenes_dir_);
  if (!typed.choice) return typed.error;
  std::error_code ec;
  const auto same = std::find_if(robots_.begin(), robots_.end(), [&](const RobotChoice& r) {
    return fs::equivalent(r.robot, typed.choice->robot, ec);
  });
  if (same == robots_.end()) robots_.push_back(*typed.choice);
  robot_ = static_cast<int>((same == robots_.end() ? robots_.end() - 1 : same) - robots_.begin());
  settings_.robot = robots_[static_cast<size_t>(robot_)];
  return "";
}

// A robot typed in: offered in the robot list and chosen, or why not shown.
bool DanceControls::robot_file_panel() {
  ImGui::InputTextWithHint("##robot file", "another robot: name, folder or robot.xml", robot_file_, sizeof robot_file_);
  ImGui::SameLine();
  const bool use = ImGui::Button("use") && *robot_file_;
  if (use) robot_error_ = choose_robot(robot_file_);
  if (!robot_error_.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, kBad);
    ImGui::TextWrapped("%s", robot_error_.c_str());
    ImGui::PopStyleColor();
  }
  return use && robot_error_.empty();
}

bool DanceControls::panel() {
  bool changed = false;
  const char* dances[] = {"the job's own", "samba (reference)", "Charleston (reference)"};
  changed |= ImGui::Combo("dance", &dance_, dances, 3);
  const char* resolutions[] = {"1 (beats)", "2 (half beats)", "4 (quarter beats)", "8 (eighth beats)"};
  const bool fixed_model = !job_.model.empty() && dance_ == 0;  // a model file carries its own resolution
  if (fixed_model) ImGui::BeginDisabled();
  changed |= ImGui::Combo("resolution", &resolution_index_, resolutions, 4);
  if (fixed_model) ImGui::EndDisabled();
  changed |= ImGui::Checkbox("variability", &settings_.variability);
  ImGui::SameLine();
  if (ImGui::Button("re-roll seed")) settings_.seed = std::random_device{}() % 1000000, changed = true;
  ImGui::SameLine();
  ImGui::Text("seed %llu", static_cast<unsigned long long>(settings_.seed));
  ImGui::SliderFloat("tempo (BPM, 0: own)", &bpm_, 0, 200, "%.0f");
  changed |= ImGui::IsItemDeactivatedAfterEdit();
  if (!robots_.empty()) {
    std::vector<const char*> names;
    for (const auto& r : robots_) names.push_back(r.name.c_str());
    changed |= ImGui::Combo("robot", &robot_, names.data(), static_cast<int>(names.size()));
  }
  changed |= robot_file_panel();
  changed |= ImGui::Checkbox("feet follow the dancer (off: planted)", &settings_.follow);
  settings_.dance = static_cast<DanceSettings::Dance>(dance_);
  settings_.resolution = kResolutions[resolution_index_];
  settings_.bpm = bpm_;
  if (robot_ >= 0) settings_.robot = robots_[static_cast<size_t>(robot_)];
  return changed;
}

}  // namespace ginga_view
