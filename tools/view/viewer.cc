#include "tools/view/viewer.h"

#include <imgui.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <future>

#include "tools/view/input_script.h"
#include "tools/view/panels.h"
#include "tools/view/song_player.h"
#include "tools/view/view_state.h"
#include "tools/view/window.h"

namespace ginga_view {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kPanelWidth = 436;  // window pixels, on the right of the scene

std::string screenshot_name() {
  char name[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(name, sizeof name, "ginga-%Y%m%d-%H%M%S.png", std::localtime(&now));
  return name;
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

class Viewer final : public InputHandler {
 public:
  Viewer(std::unique_ptr<DanceShow> show, const std::optional<ginga_app::Job>& job, const ViewerOptions& o);
  ~Viewer() override;
  int run();
  void key(int key, int mods) override;
  void button(int button, bool press, int mods, double time_s) override;
  void cursor(double x, double y) override;
  void scroll(double dy) override;

 private:
  void frame(double wall_dt_s);
  void apply(const Action& a);
  void new_playback();
  void switch_mode();
  void select_body(double x, double y);
  void begin_perturbation(int kind);
  void end_perturbation();
  void sample_body();
  void draw_panels();
  void dance_section();
  void start_remake();
  void take_remade_show();
  void open_song();
  void write_screenshot(const std::string& path, const std::vector<unsigned char>& rgb, const mjrRect& size);
  mjrRect scene_viewport() const;
  int scene_width() const;  // window pixels
  bool run_script();        // false: the script has ended
  bool run_script_step(const ScriptStep& s);
  void print_state() const;

  ViewerOptions options_;
  Window window_;
  std::unique_ptr<DanceShow> show_;
  std::unique_ptr<Playback> playback_;
  std::unique_ptr<DanceRenderer> renderer_;
  Overlays overlays_;
  ViewState state_;
  MouseGestures mouse_;
  BodyReadouts body_;
  mjvPerturb pert_{};
  std::optional<DanceControls> controls_;
  std::future<DanceShow> remaking_;
  bool remake_pending_ = false;
  Clock::time_point remake_started_;
  std::string remake_error_;
  std::unique_ptr<SongPlayer> song_;
  bool scene_screenshot_ = false;
  std::vector<std::string> window_screenshots_;  // after the panels are drawn
  const std::vector<ScriptStep>& script_ = options_.script;
  size_t next_step_ = 0;
  int wait_frames_ = 0, settle_frames_ = 0;
  double sampled_at_s_ = -1;
};

Viewer::Viewer(std::unique_ptr<DanceShow> show, const std::optional<ginga_app::Job>& job, const ViewerOptions& o)
    : options_(o), window_(o.width, o.height, true, "ginga view: " + show->title), show_(std::move(show)) {
  state_.mode = o.simulate && !show_->recording_only() ? PlaybackMode::simulation : PlaybackMode::kinematic;
  mjv_defaultPerturb(&pert_);
  new_playback();
  renderer_ = std::make_unique<DanceRenderer>(show_->scene.get());
  renderer_->frame_camera(*show_, *playback_);
  window_.attach(this, true);
  if (job) controls_.emplace(*job, o.models_dir, o.scenes_dir);  // the job as given: --robot and --audio kept
  open_song();
}

Viewer::~Viewer() {
  if (remaking_.valid()) remaking_.wait();
}

int Viewer::run() {
  // A script's frames each move the clock by kScriptFrame_s: what a test
  // sees depends on its frames, not on how fast the machine draws them.
  constexpr double kScriptFrame_s = 1.0 / 60;
  auto last = Clock::now();
  while (!window_.should_close()) {
    const auto now = Clock::now();
    frame(script_.empty() ? std::chrono::duration<double>(now - last).count() : kScriptFrame_s);
    last = now;
  }
  std::printf("view: closed at %.2f s\n", state_.time_s);
  return 0;
}

void Viewer::key(int key, int mods) {
  if (window_.ui_wants_keyboard()) return;  // typing into a panel
  if (const auto a = action_of_key(key, mods)) state_.post(*a);
}

void Viewer::button(int button, bool press, int mods, double time_s) {
  if (press && window_.ui_wants_mouse()) return;  // a release always ends a drag
  mouse_.button(button, press, mods, time_s, state_.pending);
}

void Viewer::cursor(double x, double y) { mouse_.move(x, y, window_.height(), state_.pending); }

void Viewer::scroll(double dy) {
  if (!window_.ui_wants_mouse()) state_.post({Command::camera_move, StepUnit::frame, 0, mjMOUSE_ZOOM, 0, -0.05 * dy});
}

void Viewer::frame(double wall_dt_s) {
  if (!script_.empty() && !run_script()) window_.close();
  take_remade_show();
  std::vector<Action> actions;
  actions.swap(state_.pending);
  for (const Action& a : actions) apply(a);
  state_.advance(wall_dt_s, show_->duration_s());
  // A long way ahead in simulation: 50 ms of stepping a frame, the clock
  // held until the robot gets there.
  state_.catching_up = !playback_->seek(state_.time_s, 0.05);
  // Paused: a Ctrl+drag moves the robot itself (the physics frozen).
  if (!state_.playing && playback_->move_paused(pert_)) sampled_at_s_ = -1;
  if (song_)
    song_->sync(playback_->time_s(), !state_.catching_up && state_.playing && std::abs(state_.speed - 1) < 1e-3);
  sample_body();
  const mjrRect viewport = scene_viewport();
  window_.clear();
  renderer_->render(*show_, *playback_, overlays_, viewport, status_line(*show_, *playback_), &pert_);
  if (std::exchange(scene_screenshot_, false))
    write_screenshot(screenshot_name(), renderer_->read_rgb(viewport), viewport);
  window_.begin_ui_frame();
  draw_panels();
  window_.end_ui_frame();
  for (const std::string& path : std::exchange(window_screenshots_, {}))
    write_screenshot(path, window_.read_shown_rgb(), window_.viewport());
  window_.swap();
  window_.poll();
}

void Viewer::apply(const Action& a) {
  const mjModel* m = show_->scene.get();
  switch (a.command) {
    case Command::quit: window_.close(); break;
    case Command::play_pause: state_.playing = !state_.playing; break;
    case Command::step: state_.step(show_->trajectory, a.unit, a.direction, show_->duration_s()); break;
    case Command::restart: state_.time_s = 0; break;
    case Command::switch_mode: switch_mode(); break;
    case Command::screenshot: scene_screenshot_ = true; break;
    case Command::camera_tracking:
      // Free: the camera stays where tracking left it.
      renderer_->camera.type = renderer_->camera.type == mjCAMERA_TRACKING ? mjCAMERA_FREE : mjCAMERA_TRACKING;
      break;
    case Command::camera_move: mjv_moveCamera(m, a.mouse, a.x, a.y, &renderer_->scene, &renderer_->camera); break;
    case Command::select: select_body(a.x, a.y); break;
    case Command::perturb_begin: begin_perturbation(a.mouse); break;
    case Command::perturb_move:
      if (pert_.active)
        mjv_movePerturb(m, playback_->data(), a.mouse, a.x, a.y, &renderer_->scene, &pert_), playback_->perturb(pert_);
      break;
    case Command::perturb_end: end_perturbation(); break;
  }
}

void Viewer::new_playback() {
  playback_.reset();
  playback_ = std::make_unique<Playback>(*show_, state_.mode);
  pert_.active = 0;
  sampled_at_s_ = -1;
}

void Viewer::switch_mode() {
  if (show_->recording_only()) {
    state_.message = "a recording plays kinematically: no robot to simulate";
    return;
  }
  state_.mode = state_.mode == PlaybackMode::simulation ? PlaybackMode::kinematic : PlaybackMode::simulation;
  new_playback();  // the view's time is kept: the simulation steps there
  body_.select(show_->scene.get(), body_.body);
}

void Viewer::select_body(double x, double y) {
  const int w = std::max(1, scene_width()), h = std::max(1, window_.height());
  if (x > w) return;  // on the panel
  mjtNum point[3];
  int geom = -1, skin = -1;
  const int body = mjv_select(show_->scene.get(), playback_->data(), &renderer_->option, static_cast<mjtNum>(w) / h,
                              x / w, (h - y) / h, &renderer_->scene, point, &geom, &skin);
  body_.select(show_->scene.get(), body);
  pert_.select = std::max(0, body_.body);
  pert_.active = 0;
  // The grab point in the body's frame, for a perturbation from there.
  if (body_.body > 0) {
    const mjData* d = playback_->data();
    mjtNum rel[3];
    mju_sub3(rel, point, d->xpos + 3 * body_.body);
    mju_mulMatTVec(pert_.localpos, d->xmat + 9 * body_.body, rel, 3, 3);
  }
  state_.message = body_.body > 0 ? "selected " + body_.name : "nothing selected";
  sampled_at_s_ = -1;
}

void Viewer::begin_perturbation(int kind) {
  if (pert_.select <= 0) {
    state_.message = "double-click a body first, then ctrl + drag it";
  } else if (state_.mode != PlaybackMode::simulation) {
    state_.message = "perturbation works in simulation: press k";
  } else {
    mjv_initPerturb(show_->scene.get(), playback_->data(), &renderer_->scene, &pert_);
    pert_.active = kind;
    playback_->perturb(pert_);
    if (!state_.playing) state_.message = "paused: the drag moves the robot; play (space) to see whether it recovers";
  }
}

void Viewer::end_perturbation() {
  pert_.active = 0;
  playback_->perturb(pert_);
}

void Viewer::sample_body() {
  if (body_.body < 0 || playback_->time_s() == sampled_at_s_) return;
  body_.sample(show_->scene.get(), playback_->data());
  sampled_at_s_ = playback_->time_s();
}

void Viewer::draw_panels() {
  const float height = static_cast<float>(window_.height());
  // On the right: the status line stays readable at the top left.
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(scene_width()) + 4, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth - 8, height - 16), ImGuiCond_FirstUseEver);
  ImGui::Begin("ginga");
  playback_panel(state_);
  timeline_panel(*show_, state_);
  beat_panel(*show_, *playback_);
  mode_panel(*show_, *playback_, state_);
  if (controls_ && ImGui::CollapsingHeader("dance", ImGuiTreeNodeFlags_DefaultOpen)) dance_section();
  if (!show_->recording_only() && ImGui::CollapsingHeader("simulation readouts")) readouts_panel(*playback_);
  if (ImGui::CollapsingHeader("selected body", ImGuiTreeNodeFlags_DefaultOpen)) body_panel(body_, state_.mode);
  if (ImGui::CollapsingHeader("overlays")) overlays_panel(overlays_);
  if (ImGui::CollapsingHeader("camera, keys and mouse")) {
    camera_panel(renderer_->camera, state_);
    keys_panel();
  }
  info_panel(*show_, state_.message);
  ImGui::End();
}

void Viewer::dance_section() {
  remake_pending_ |= controls_->panel();
  // Changes made while a re-synthesis runs wait for it, then go together.
  if (remake_pending_ && !remaking_.valid()) start_remake();
  if (remaking_.valid())
    ImGui::TextColored(ImVec4(1, 0.8f, 0.2f, 1), "re-synthesizing ... %.0f s%s", seconds_since(remake_started_),
                       remake_pending_ ? " (then again, with the newer changes)" : "");
  if (!remake_error_.empty()) ImGui::TextWrapped("error: %s", remake_error_.c_str());
}

void Viewer::start_remake() {
  remake_pending_ = false;
  remake_started_ = Clock::now();
  const ginga_app::Job edited = controls_->edited();
  std::printf("view: re-synthesizing (%s on %s, resolution %d, %s, seed %llu, %.0f BPM (0: own), %s)\n",
              edited.reference.empty() ? edited.path.c_str() : edited.reference.c_str(),
              fs::path(edited.robot).stem().c_str(), edited.resolution, edited.variability ? "variability" : "fixed",
              static_cast<unsigned long long>(edited.seed), edited.bpm, retarget::kFootModeNames.name(edited.mode));
  std::fflush(stdout);
  remaking_ = std::async(std::launch::async, [edited] { return show_of_job(edited); });
}

// A re-synthesis finished: the show swapped in, with a renderer for its
// model (the camera kept for the same robot).
void Viewer::take_remade_show() {
  if (!remaking_.valid() || remaking_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
  try {
    auto made = std::make_unique<DanceShow>(remaking_.get());
    const bool new_robot = made->scene_path != show_->scene_path;
    playback_.reset();
    show_ = std::move(made);
    new_playback();
    const mjvCamera camera = renderer_->camera;
    renderer_ = std::make_unique<DanceRenderer>(show_->scene.get());
    renderer_->frame_camera(*show_, *playback_);
    if (!new_robot) renderer_->camera = camera;
    body_.select(show_->scene.get(), new_robot ? -1 : body_.body);
    pert_.select = std::max(0, body_.body);
    state_.time_s = std::min(state_.time_s, show_->duration_s());
    remake_error_.clear();
    char took[32];
    std::snprintf(took, sizeof took, " in %.1f s", seconds_since(remake_started_));
    state_.message =
        "re-synthesized: " + show_->trajectory.robot_name + ", seed " + std::to_string(show_->trajectory.seed) + took;
    std::printf("view: %s\n", state_.message.c_str());
    open_song();
  } catch (const std::exception& e) {
    remake_error_ = e.what();
  }
}

void Viewer::open_song() {
  song_.reset();
  if (show_->song.empty()) return;
  try {
    song_ = std::make_unique<SongPlayer>(show_->song, show_->song_time(0));
    state_.message = song_->status();
  } catch (const std::exception& e) {
    state_.message = e.what();
  }
}

// The scene left of the panel, where the window is wide enough for both.
mjrRect Viewer::scene_viewport() const {
  mjrRect v = window_.viewport();
  v.width = v.width * scene_width() / std::max(1, window_.width());
  return v;
}

int Viewer::scene_width() const {
  const int w = window_.width();
  return w >= 2 * kPanelWidth ? w - kPanelWidth : w;
}

void Viewer::write_screenshot(const std::string& path, const std::vector<unsigned char>& rgb, const mjrRect& v) {
  try {
    write_png(path, rgb, v.width, v.height);
    state_.message = "screenshot: " + path;
    std::printf("view: screenshot %s\n", path.c_str());
  } catch (const std::exception& e) {
    state_.message = e.what();
  }
}

bool Viewer::run_script() {
  if (wait_frames_ > 0) return --wait_frames_, true;
  while (next_step_ < script_.size()) {
    const ScriptStep& s = script_[next_step_];
    if (!run_script_step(s)) return true;  // it lets frames pass
    ++next_step_;
    if (s.kind == ScriptStep::Kind::screenshot) return true;  // taken this frame, before later input
  }
  return false;
}

// True when the step is done; false to come back to it next frame.
bool Viewer::run_script_step(const ScriptStep& s) {
  using Kind = ScriptStep::Kind;
  const bool applied = state_.pending.empty();
  switch (s.kind) {
    case Kind::key:
      window_.inject_key(s.code, 1, s.mods), window_.inject_key(s.code, 0, s.mods);
      return true;  // GLFW_PRESS, GLFW_RELEASE
    case Kind::cursor: window_.inject_cursor(s.x, s.y); return true;
    case Kind::press: window_.inject_button(s.code, 1, s.mods); return true;
    case Kind::release: window_.inject_button(s.code, 0, s.mods); return true;
    case Kind::scroll: window_.inject_scroll(s.y); return true;
    case Kind::wait: wait_frames_ = std::max(0, s.frames - 1), ++next_step_; return false;  // this frame is the first
    case Kind::settle: {
      const bool reached = applied && !state_.catching_up && std::abs(playback_->time_s() - state_.time_s) < 1e-9;
      if (reached || ++settle_frames_ > 2000) return settle_frames_ = 0, true;
      return false;
    }
    case Kind::state:
      if (applied) print_state();
      return applied;
    case Kind::screenshot:
      if (applied) window_screenshots_.push_back(s.file);
      return applied;
  }
  return true;
}

void Viewer::print_state() const {
  const BeatAt b = beat_at(show_->trajectory, playback_->time_s());
  double force_n = 0, at[3] = {0, 0, 0};
  if (body_.body > 0) {
    force_n = mju_norm3(playback_->data()->xfrc_applied + 6 * body_.body);
    mju_copy3(at, playback_->data()->xpos + 3 * body_.body);
  }
  int chosen = 0;
  for (bool on : overlays_.sphere_joints) chosen += on;
  const mjvCamera& c = renderer_->camera;
  const double* dancer = renderer_->dancer;
  std::printf(
      "state: time=%.4f playback=%.4f beat=%d downbeat=%d since_beat=%.4f mode=%s playing=%d selected=%s joints=%zu "
      "perturbing=%d force_n=%.2f selected_at=%.4f,%.4f,%.4f fell=%d spheres=%d chosen=%d lookat=%.4f,%.4f "
      "dancer=%.4f,%.4f\n",
      state_.time_s, playback_->time_s(), b.beat + 1, b.downbeat ? 1 : 0, b.beat >= 0 ? b.since_s : -1,
      state_.mode == PlaybackMode::simulation ? "simulation" : "kinematic", state_.playing ? 1 : 0,
      body_.body > 0 ? body_.name.c_str() : "none", body_.joints.size(), pert_.active ? 1 : 0, force_n, at[0], at[1],
      at[2], playback_->fell() ? 1 : 0, renderer_->spheres_drawn, chosen, c.lookat[0], c.lookat[1], dancer[0],
      dancer[1]);
  std::fflush(stdout);
}

}  // namespace

int run_viewer(std::unique_ptr<DanceShow> show, const std::optional<ginga_app::Job>& job,
               const ViewerOptions& options) {
  Viewer viewer(std::move(show), job, options);
  return viewer.run();
}

}  // namespace ginga_view
