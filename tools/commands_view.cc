// view: a humanoid dancing in a GLFW window (MuJoCo's mjv/mjr rendering,
// Dear ImGui panels): kinematic replay or PD tracking, live re-synthesis,
// overlays, readouts; --screenshot for headless renders (under Xvfb).
// render: every frame offscreen, to PNG files or an MP4 through ffmpeg.
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <random>

#include "tools/commands.h"
#include "tools/progress.h"
#include "tools/view/dance_view.h"
#include "tools/view/song_player.h"

namespace ginga_cli {

namespace {

namespace fs = std::filesystem;
using ginga_view::DanceRenderer;
using ginga_view::DanceShow;
using ginga_view::Playback;
using ginga_view::PlaybackMode;

struct ViewRequest {
  std::string input, robot, screenshot, audio;
  double at_s = 1.0, audio_offset = 0;
  int width = 1280, height = 720;
  int frames = 60;  // headless: frames rendered to measure the frame rate
  bool simulate = false;
};

struct RenderRequest {
  std::string input, robot, output, audio;
  double fps = 30, from_s = 0, to_s = 0, audio_offset = 0;  // to 0: the end
  int width = 1280, height = 720;
  bool simulate = false, no_song = false, overwrite = false;
};

// What an input dances: a job or TGA model with --robot (its scene) and
// --audio (danced to the song's beats) applied; none for a trajectory.
std::optional<retarget::Job> job_for(const std::string& input, const std::string& robot, const std::string& audio) {
  auto job = ginga_view::job_of_input(input, models_dir(), scenes_dir());
  if (job && !robot.empty()) job->scene = robot;
  if (job && !audio.empty() && job->recording.empty()) job->beats = audio;
  return job;
}

// The show: the job retargeted here, or a trajectory with the scene
// holding its robot (--audio: the song its beats came from).
DanceShow load_show(const std::optional<retarget::Job>& job, const std::string& input, const std::string& robot, const std::string& audio,
                    double audio_offset) {
  DanceShow show;
  if (job) {
    std::printf("retargeting %s%s ...\n", input.c_str(), audio.empty() ? "" : (" to the beats of " + audio).c_str());
    std::fflush(stdout);
    show = ginga_view::show_of_job(*job);
  } else {
    if (robot.empty()) throw CLI::ValidationError("--robot", "give the scene holding the trajectory's robot");
    show = ginga_view::show_of_trajectory(input, robot);
  }
  if (!audio.empty()) show.song = audio, show.song_offset_s = audio_offset;
  return show;
}

// A GLFW window with an OpenGL context: hidden for offscreen work.
struct Window {
  GLFWwindow* w = nullptr;
  Window(int width, int height, bool visible, const std::string& title) {
    if (!glfwInit()) throw tga::InputError("display", 0, "GLFW cannot start: no X server? (headless: xvfb-run -a ginga ...)");
    glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
    w = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!w) {
      glfwTerminate();
      throw tga::InputError("display", 0, "no OpenGL window could be created (headless: xvfb-run -a ginga ...)");
    }
    glfwMakeContextCurrent(w);
    glfwSwapInterval(visible ? 1 : 0);
  }
  ~Window() {
    glfwDestroyWindow(w);
    glfwTerminate();
  }
  mjrRect viewport() const {
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(w, &fw, &fh);
    return {0, 0, fw, fh};
  }
};

// Mouse as in MuJoCo's simulate: left drag rotates, right drag pans
// (horizontal plane), middle / scroll zooms.
struct Mouse {
  bool left = false, right = false, middle = false;
  double x = 0, y = 0;
};
struct CameraControl {
  const mjModel* m = nullptr;
  DanceRenderer* renderer = nullptr;
  Mouse mouse;
  // Keys pressed since the last frame: ImGui 1.86 polls key state once a
  // frame and misses a press released within it.
  std::vector<int> keys;
};
CameraControl g_camera;  // GLFW callbacks carry no user data we can type

void on_key(GLFWwindow*, int key, int, int action, int) {
  if (action == GLFW_PRESS || action == GLFW_REPEAT) g_camera.keys.push_back(key);
}

void on_button(GLFWwindow* w, int, int, int) {
  if (ImGui::GetIO().WantCaptureMouse) return;
  Mouse& ms = g_camera.mouse;
  ms.left = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  ms.right = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
  ms.middle = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
  glfwGetCursorPos(w, &ms.x, &ms.y);
}

void on_move(GLFWwindow* w, double x, double y) {
  Mouse& ms = g_camera.mouse;
  const double dx = x - ms.x, dy = y - ms.y;
  ms.x = x, ms.y = y;
  if (!ms.left && !ms.right && !ms.middle) return;
  int width = 1, height = 1;
  glfwGetWindowSize(w, &width, &height);
  const mjtMouse action = ms.right ? mjMOUSE_MOVE_H : ms.left ? mjMOUSE_ROTATE_V : mjMOUSE_ZOOM;
  mjv_moveCamera(g_camera.m, action, dx / height, dy / height, &g_camera.renderer->scene, &g_camera.renderer->camera);
}

void on_scroll(GLFWwindow*, double, double dy) {
  if (ImGui::GetIO().WantCaptureMouse) return;
  mjv_moveCamera(g_camera.m, mjMOUSE_ZOOM, 0, -0.05 * dy, &g_camera.renderer->scene, &g_camera.renderer->camera);
}

// A timeline marked with beats (short ticks) and bars (long ticks); a click
// or drag seeks. Returns true when the user moved the time.
bool timeline(const DanceShow& show, double& t) {
  const float width = 400, height = 28;
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("timeline", ImVec2(width, height));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(p, ImVec2(p.x + width, p.y + height), IM_COL32(40, 40, 48, 255));
  const double duration = show.duration_s(), start = show.trajectory.trajectory.start_s;
  const int bar = show.trajectory.beats_per_bar;
  for (size_t i = 0; i < show.trajectory.beat_times.size(); ++i) {
    const double bt = show.trajectory.beat_times[i] - start;
    if (bt < 0 || bt > duration) continue;
    const float x = p.x + static_cast<float>(bt / duration) * width;
    const bool downbeat = bar > 0 && i % static_cast<size_t>(bar) == 0;
    dl->AddLine(ImVec2(x, p.y + (downbeat ? 0 : height * 0.55f)), ImVec2(x, p.y + height), downbeat ? IM_COL32(255, 200, 80, 255) : IM_COL32(160, 160, 170, 255));
  }
  const float now = p.x + static_cast<float>(t / duration) * width;
  dl->AddLine(ImVec2(now, p.y), ImVec2(now, p.y + height), IM_COL32(255, 60, 60, 255), 2);
  if (ImGui::IsItemActive()) {
    t = std::clamp(static_cast<double>((ImGui::GetIO().MousePos.x - p.x) / width), 0.0, 1.0) * duration;
    return true;
  }
  return false;
}

void plot(const char* label, const std::deque<float>& values, const char* unit) {
  std::vector<float> v(values.begin(), values.end());
  char overlay[64];
  std::snprintf(overlay, sizeof overlay, "%.1f %s", v.empty() ? 0.0f : v.back(), unit);
  ImGui::PlotLines(label, v.data(), static_cast<int>(v.size()), 0, overlay, FLT_MAX, FLT_MAX, ImVec2(0, 50));
}

std::string screenshot_name() {
  char name[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(name, sizeof name, "ginga-%Y%m%d-%H%M%S.png", std::localtime(&now));
  return name;
}

// The dance controls of a job: what re-synthesis changes.
struct DanceControls {
  retarget::Job job;
  ginga_view::DanceSettings settings;
  std::vector<ginga_view::RobotChoice> robots;
  int dance = 0, resolution_index = 2, robot = -1;
  float bpm = 0;
  explicit DanceControls(const retarget::Job& j)
      : job(j), settings(ginga_view::settings_of_job(j)), robots(ginga_view::builtin_robots(models_dir(), scenes_dir())), bpm(static_cast<float>(j.bpm)) {
    for (int i = 0; i < 4; ++i)
      if (kResolutions[i] == j.resolution) resolution_index = i;
    for (size_t i = 0; i < robots.size(); ++i)
      if (fs::weakly_canonical(robots[i].robot) == fs::weakly_canonical(j.robot)) robot = static_cast<int>(i);
  }
  static constexpr int kResolutions[4] = {1, 2, 4, 8};
  // The panel; true when the dance must be made again.
  bool panel() {
    bool changed = false;
    const char* dances[] = {"the job's own", "samba (reference)", "Charleston (reference)"};
    changed |= ImGui::Combo("dance", &dance, dances, 3);
    const char* resolutions[] = {"1 (beats)", "2 (half beats)", "4 (quarter beats)", "8 (eighth beats)"};
    const bool fixed_model = !job.model.empty() && dance == 0;  // a model file carries its own resolution
    if (fixed_model) ImGui::BeginDisabled();
    changed |= ImGui::Combo("resolution", &resolution_index, resolutions, 4);
    if (fixed_model) ImGui::EndDisabled();
    changed |= ImGui::Checkbox("variability", &settings.variability);
    ImGui::SameLine();
    if (ImGui::Button("re-roll seed")) settings.seed = std::random_device{}() % 1000000, changed = true;
    ImGui::SameLine();
    ImGui::Text("seed %llu", static_cast<unsigned long long>(settings.seed));
    ImGui::SliderFloat("tempo (BPM, 0: own)", &bpm, 0, 200, "%.0f");
    changed |= ImGui::IsItemDeactivatedAfterEdit();
    if (!robots.empty()) {
      std::vector<const char*> names;
      for (const auto& r : robots) names.push_back(r.name.c_str());
      changed |= ImGui::Combo("robot", &robot, names.data(), static_cast<int>(names.size()));
    }
    changed |= ImGui::Checkbox("feet follow the dancer (off: planted)", &settings.follow);
    settings.dance = static_cast<ginga_view::DanceSettings::Dance>(dance);
    settings.resolution = kResolutions[resolution_index];
    settings.bpm = bpm;
    if (robot >= 0) settings.robot = robots[static_cast<size_t>(robot)];
    return changed;
  }
};

int run_view(const ViewRequest& q) {
  const auto job = job_for(q.input, q.robot, q.audio);
  auto show = std::make_unique<DanceShow>(load_show(job, q.input, q.robot, q.audio, q.audio_offset));
  const bool headless = !q.screenshot.empty();
  Window window(q.width, q.height, !headless, "ginga view: " + q.input);
  PlaybackMode mode = q.simulate ? PlaybackMode::simulation : PlaybackMode::kinematic;
  auto playback = std::make_unique<Playback>(*show, mode);
  auto renderer = std::make_unique<DanceRenderer>(show->scene.get());
  renderer->frame_camera(*show, *playback);
  ginga_view::Overlays overlays;

  if (headless) {
    // Frames rendered at the same instant measure the frame rate.
    playback->seek(q.at_s);
    const mjrRect viewport = window.viewport();
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < q.frames; ++i) {
      renderer->render(*show, *playback, overlays, viewport, ginga_view::status_line(*show, *playback));
      glfwSwapBuffers(window.w);
    }
    const double fps = q.frames / std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ginga_view::write_png(q.screenshot, renderer->read_rgb(viewport), viewport.width, viewport.height);
    std::printf("view: %dx%d screenshot at t %.2f s (%s) -> %s; %d frames rendered at %.1f frames/s\n", viewport.width, viewport.height, playback->time_s(),
                mode == PlaybackMode::simulation ? "simulation" : "kinematic", q.screenshot.c_str(), q.frames, fps);
    return kExitOk;
  }

  g_camera.m = show->scene.get(), g_camera.renderer = renderer.get();
  glfwSetMouseButtonCallback(window.w, on_button);
  glfwSetCursorPosCallback(window.w, on_move);
  glfwSetScrollCallback(window.w, on_scroll);
  glfwSetKeyCallback(window.w, on_key);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui_ImplGlfw_InitForOpenGL(window.w, true);  // chains the callbacks above
  ImGui_ImplOpenGL3_Init("#version 130");

  std::optional<DanceControls> controls;  // on the job as given: --robot and --audio kept
  if (job) controls.emplace(*job);
  std::future<DanceShow> remaking;
  bool pending = false;
  auto remake_started = std::chrono::steady_clock::now();
  std::string message, remake_error;
  std::unique_ptr<ginga_view::SongPlayer> song;
  auto open_song = [&] {
    song.reset();
    if (show->song.empty()) return;
    try {
      song = std::make_unique<ginga_view::SongPlayer>(show->song, show->song_time(0));
      message = song->status();
    } catch (const std::exception& e) {
      message = e.what();
    }
  };
  open_song();

  double time_s = 0, speed = 1;
  bool catching_up = false;
  bool playing = true, loop = true, show_help = false;
  auto last = std::chrono::steady_clock::now();
  while (!glfwWindowShouldClose(window.w)) {
    const auto now = std::chrono::steady_clock::now();
    const double wall_dt = std::chrono::duration<double>(now - last).count();
    last = now;
    // A re-synthesis finished: swap the show in, with a renderer for its model.
    if (remaking.valid() && remaking.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      try {
        auto made = std::make_unique<DanceShow>(remaking.get());
        const bool new_robot = made->scene_path != show->scene_path;
        playback.reset();
        show = std::move(made);
        playback = std::make_unique<Playback>(*show, mode);
        // A new show holds a new mjModel: the renderer is made again (the
        // camera kept for the same robot).
        const mjvCamera camera = renderer->camera;
        renderer = std::make_unique<DanceRenderer>(show->scene.get());
        renderer->frame_camera(*show, *playback);
        if (!new_robot) renderer->camera = camera;
        g_camera.m = show->scene.get(), g_camera.renderer = renderer.get();
        time_s = std::min(time_s, show->duration_s());
        remake_error.clear();
        message = "re-synthesized: " + show->trajectory.robot_name + ", seed " + std::to_string(show->trajectory.seed);
        open_song();
      } catch (const std::exception& e) {
        remake_error = e.what();
      }
    }
    const double duration = show->duration_s();
    if (playing && !catching_up) time_s += wall_dt * speed;
    if (time_s > duration) time_s = loop ? std::fmod(time_s, duration) : duration;
    // A long way ahead in simulation: 50 ms of stepping a frame, the clock
    // held until the robot gets there.
    catching_up = !playback->seek(time_s, 0.05);
    if (song) song->sync(playback->time_s(), !catching_up && playing && std::abs(speed - 1) < 1e-3);
    const mjrRect viewport = window.viewport();
    renderer->render(*show, *playback, overlays, viewport, ginga_view::status_line(*show, *playback));
    bool take_screenshot = false;

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    ImGui::SetNextWindowPos(ImVec2(10, 40), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.7f);  // the captured dancer stands behind it
    ImGui::Begin("ginga", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    if (ImGui::Button(playing ? "pause" : "play")) playing = !playing;
    ImGui::SameLine();
    const double frame = 1 / show->trajectory.trajectory.rate_hz;
    if (ImGui::Button("<")) time_s = std::max(0.0, time_s - 10 * frame), playing = false;
    ImGui::SameLine();
    if (ImGui::Button(">")) time_s = std::min(duration, time_s + 10 * frame), playing = false;
    ImGui::SameLine();
    ImGui::Checkbox("loop", &loop);
    ImGui::SameLine();
    if (ImGui::Button("screenshot")) take_screenshot = true;
    if (timeline(*show, time_s)) playing = false;
    float sp = static_cast<float>(speed);
    if (ImGui::SliderFloat("speed", &sp, 0.1f, 2.0f)) speed = sp;
    const ginga_view::BeatAt beat = ginga_view::beat_at(show->trajectory, playback->time_s());
    const bool flash = beat.flash();
    ImGui::TextColored(flash ? ImVec4(1, beat.downbeat ? 0.2f : 0.8f, 0.2f, 1) : ImVec4(0.5f, 0.5f, 0.5f, 1), "%s beat %d of %zu",
                       flash ? (beat.downbeat ? "DOWNBEAT" : "BEAT    ") : "        ", beat.beat + 1, show->trajectory.beat_times.size());
    int m = mode == PlaybackMode::simulation ? 1 : 0;
    ImGui::RadioButton("kinematic (reference)", &m, 0);
    ImGui::SameLine();
    ImGui::RadioButton("simulation (PD tracking)", &m, 1);
    if (m != (mode == PlaybackMode::simulation ? 1 : 0)) {
      mode = m ? PlaybackMode::simulation : PlaybackMode::kinematic;
      playback = std::make_unique<Playback>(*show, mode);
    }
    if (catching_up) ImGui::TextColored(ImVec4(1, 0.8f, 0.2f, 1), "simulating to %.2f s: at %.2f s", time_s, playback->time_s());
    if (mode == PlaybackMode::simulation) {
      const auto& r = playback->readouts();
      plot("CoP margin", r.cop_margin_mm, "mm");
      plot("peak torque", r.torque_share, "of limit");
      plot("tracking", r.tracking_error_deg, "deg");
      if (playback->fell()) ImGui::TextColored(ImVec4(1, 0.3f, 0.3f, 1), "fell at %.2f s", playback->fell_at_s());
    }
    if (ImGui::CollapsingHeader("overlays")) {
      const std::pair<const char*, bool*> toggles[] = {
          {"COM ground projection", &overlays.com}, {"support polygon", &overlays.support},   {"centre of pressure", &overlays.cop},
          {"contact forces", &overlays.contact_forces}, {"self-collision", &overlays.self_collision}, {"stick figures", &overlays.stick_figures},
          {"TGA spheres", &overlays.spheres},          {"centroid paths", &overlays.centroid_paths}};
      for (size_t i = 0; i < std::size(toggles); ++i) {
        if (i % 2) ImGui::SameLine();
        ImGui::Checkbox(toggles[i].first, toggles[i].second);
      }
      ImGui::TextUnformatted("spheres and paths of:");
      for (int j = 0; j < tga::kTga20JointCount; ++j) {
        bool on = overlays.sphere_joints[static_cast<size_t>(j)];
        if (j % 4) ImGui::SameLine();
        if (ImGui::Checkbox(std::string(tga::tga20_name(j)).c_str(), &on)) overlays.sphere_joints[static_cast<size_t>(j)] = on;
      }
    }
    if (controls && ImGui::CollapsingHeader("dance", ImGuiTreeNodeFlags_DefaultOpen)) {
      pending |= controls->panel();
      if (pending && !remaking.valid()) {
        // Changes made while a re-synthesis runs wait for it, then go together.
        pending = false;
        remake_started = std::chrono::steady_clock::now();
        const retarget::Job edited = ginga_view::apply_settings(controls->job, controls->settings);
        std::printf("view: re-synthesizing (%s on %s, resolution %d, %s, seed %llu, %.0f BPM (0: own), %s)\n", edited.reference.empty() ? edited.path.c_str() : edited.reference.c_str(), fs::path(edited.robot).stem().c_str(),
                    edited.resolution, edited.variability ? "variability" : "fixed", static_cast<unsigned long long>(edited.seed), edited.bpm, edited.mode.c_str());
        std::fflush(stdout);
        remaking = std::async(std::launch::async, [edited] { return ginga_view::show_of_job(edited); });
      }
      if (remaking.valid())
        ImGui::TextColored(ImVec4(1, 0.8f, 0.2f, 1), "re-synthesizing ... %.0f s%s", std::chrono::duration<double>(now - remake_started).count(),
                           pending ? " (then again, with the newer changes)" : "");
      if (!remake_error.empty()) ImGui::TextWrapped("error: %s", remake_error.c_str());
    }
    bool tracking = renderer->camera.type == mjCAMERA_TRACKING;
    if (ImGui::Checkbox("camera tracks the robot", &tracking)) {
      // Free: the camera stays where tracking left it (mjv_updateScene
      // keeps its lookat on the tracked body while tracking).
      renderer->camera.type = tracking ? mjCAMERA_TRACKING : mjCAMERA_FREE;
    }
    ImGui::SameLine();
    ImGui::Checkbox("help", &show_help);
    if (show_help)
      ImGui::TextUnformatted(
          "space play/pause   left/right step   home restart\n"
          "k kinematic / simulation   p screenshot (PNG)   t camera tracking\n"
          "mouse: left drag rotate, right drag pan, scroll zoom");
    ImGui::Text("robot %s, %d frames at %.0f Hz, %s", show->trajectory.robot_name.c_str(), show->trajectory.trajectory.frames,
                show->trajectory.trajectory.rate_hz, show->trajectory.mode.c_str());
    if (!message.empty()) ImGui::TextWrapped("%s", message.c_str());
    ImGui::End();
    for (const int key : g_camera.keys) {
      if (ImGui::GetIO().WantCaptureKeyboard) break;  // typing into a panel
      if (key == GLFW_KEY_SPACE) playing = !playing;
      if (key == GLFW_KEY_RIGHT) time_s = std::min(duration, time_s + frame), playing = false;
      if (key == GLFW_KEY_LEFT) time_s = std::max(0.0, time_s - frame), playing = false;
      if (key == GLFW_KEY_HOME) time_s = 0;
      if (key == GLFW_KEY_P) take_screenshot = true;
      if (key == GLFW_KEY_T) renderer->camera.type = renderer->camera.type == mjCAMERA_TRACKING ? mjCAMERA_FREE : mjCAMERA_TRACKING;
      if (key == GLFW_KEY_K) {
        mode = mode == PlaybackMode::simulation ? PlaybackMode::kinematic : PlaybackMode::simulation;
        playback = std::make_unique<Playback>(*show, mode);
      }
    }
    g_camera.keys.clear();
    if (take_screenshot) {
      // The scene without the panels, as rendered this frame.
      const std::string name = screenshot_name();
      try {
        ginga_view::write_png(name, renderer->read_rgb(viewport), viewport.width, viewport.height);
        message = "screenshot: " + name;
      } catch (const std::exception& e) {
        message = e.what();
      }
    }
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    glfwSwapBuffers(window.w);
    glfwPollEvents();
  }
  if (remaking.valid()) remaking.wait();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  renderer.reset();
  return kExitOk;
}

bool is_video(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  return ext == ".mp4" || ext == ".mkv" || ext == ".mov";
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

int run_render(const RenderRequest& q) {
  const bool video = is_video(q.output);
  if (!q.overwrite && fs::exists(q.output) && (video || !fs::is_empty(q.output)))
    throw tga::InputError(q.output, 0, "exists (give --overwrite to replace it)");
  const DanceShow show = load_show(job_for(q.input, q.robot, q.audio), q.input, q.robot, q.audio, q.audio_offset);
  const double end = q.to_s > 0 ? std::min(q.to_s, show.duration_s()) : show.duration_s();
  if (q.from_s >= end) throw CLI::ValidationError("--from", "starts after the dance ends (" + std::to_string(show.duration_s()) + " s)");
  const int frames = static_cast<int>(std::floor((end - q.from_s) * q.fps + 1e-9)) + 1;
  Window window(q.width, q.height, false, "ginga render");
  const mjrRect viewport = window.viewport();
  if (viewport.width != q.width || viewport.height != q.height)
    throw tga::InputError("display", 0, "the frame is " + std::to_string(viewport.width) + "x" + std::to_string(viewport.height) +
                                            ", not the size asked: is the X screen smaller? (xvfb-run -a -s '-screen 0 1920x1080x24')");
  Playback playback(show, q.simulate ? PlaybackMode::simulation : PlaybackMode::kinematic);
  DanceRenderer renderer(show.scene.get());
  renderer.frame_camera(show, playback);
  const ginga_view::Overlays overlays;

  // MP4: raw RGB frames into ffmpeg (H.264), the song muxed from the
  // dance's start; written to a temporary file renamed at the end.
  FILE* pipe = nullptr;
  const std::string tmp = video ? (fs::path(q.output).parent_path() / ("." + fs::path(q.output).filename().string() + ".tmp" + fs::path(q.output).extension().string())).string() : "";
  const bool with_song = video && !show.song.empty() && !q.no_song;
  if (video) {
    std::string cmd = "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " + std::to_string(q.width) + "x" + std::to_string(q.height) + " -r " +
                      std::to_string(q.fps) + " -i -";
    if (with_song) {
      const double song_start = show.song_time(q.from_s);
      cmd += song_start >= 0 ? " -ss " + std::to_string(song_start) + " -i " + quoted(show.song)
                             : " -itsoffset " + std::to_string(-song_start) + " -i " + quoted(show.song);
      cmd += " -map 0:v -map 1:a -c:a aac -shortest";
    }
    cmd += " -c:v libx264 -pix_fmt yuv420p -preset veryfast " + quoted(tmp);
    pipe = popen(cmd.c_str(), "w");
    if (!pipe) throw tga::InputError(q.output, 0, "cannot start ffmpeg (install it: tools/install-deps.sh)");
  } else {
    fs::create_directories(q.output);
  }
  std::printf("render: %d frames %dx%d at %.0f frames/s (%.2f-%.2f s, %s)%s -> %s\n", frames, q.width, q.height, q.fps, q.from_s, end,
              q.simulate ? "simulation" : "kinematic", with_song ? (", song " + show.song).c_str() : "", q.output.c_str());
  std::fflush(stdout);
  Progress bar("render", frames, " frames");
  const auto start = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) {
    playback.seek(q.from_s + f / q.fps);
    renderer.render(show, playback, overlays, viewport, ginga_view::status_line(show, playback));
    const std::vector<unsigned char> rgb = renderer.read_rgb(viewport);
    if (pipe) {
      if (std::fwrite(rgb.data(), 1, rgb.size(), pipe) != rgb.size()) {
        pclose(pipe);
        std::remove(tmp.c_str());
        throw tga::InputError(q.output, 0, "ffmpeg stopped taking frames");
      }
    } else {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", f);
      ginga_view::write_png((fs::path(q.output) / name).string(), rgb, viewport.width, viewport.height);
    }
    glfwSwapBuffers(window.w);
    bar.update(f + 1);
  }
  if (pipe) {
    const int rc = pclose(pipe);
    if (rc != 0 || !fs::exists(tmp)) {
      std::remove(tmp.c_str());
      throw tga::InputError(q.output, 0, "ffmpeg failed (exit " + std::to_string(rc) + ")");
    }
    fs::rename(tmp, q.output);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("render: %d frames in %.1f s (%.1f frames/s)%s -> %s\n", frames, wall, frames / wall, playback.fell() ? "; the robot fell" : "", q.output.c_str());
  return kExitOk;
}

void add_show_options(CLI::App* cmd, std::string& input, std::string& robot, std::string& audio, double& audio_offset, bool& simulate) {
  cmd->add_option("INPUT", input, "Job (.yaml), TGA model (.yaml, danced on ginga_mini) or trajectory (.json from ginga retarget)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--robot", robot, "Scene MJCF holding the robot (default for a job: its scene)")->check(CLI::ExistingFile);
  cmd->add_option("--audio", audio, "The song: a job dances to its beats (aubio); a trajectory's beats came from it")->check(CLI::ExistingFile);
  cmd->add_option("--audio-offset", audio_offset, "With --audio: the song time (s) of the beats' clock zero (0: the beats came from the song)")
      ->capture_default_str();
  cmd->add_flag("--simulate", simulate, "Simulation mode (PD tracking in MuJoCo, as ginga check); default: kinematic replay");
}

}  // namespace

int render_video(const VideoRequest& v) {
  RenderRequest q;
  q.input = v.trajectory, q.robot = v.scene, q.audio = v.song, q.output = v.output, q.overwrite = v.overwrite;
  q.width = v.width, q.height = v.height;
  return run_render(q);
}

int view_window(const std::string& trajectory, const std::string& scene, const std::string& song) {
  ViewRequest q;
  q.input = trajectory, q.robot = scene, q.audio = song;
  return run_view(q);
}

void add_view_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("view", "Watch the dance in a window (MuJoCo rendering, ImGui panels), or write a screenshot");
  auto q = std::make_shared<ViewRequest>();
  add_show_options(cmd, q->input, q->robot, q->audio, q->audio_offset, q->simulate);
  cmd->add_option("--screenshot", q->screenshot, "Render offscreen (hidden window; works under xvfb-run) and write this PNG");
  cmd->add_option("--at", q->at_s, "Screenshot time (s into the dance)")->capture_default_str()->check(CLI::Range(0.0, 36000.0));
  cmd->add_option("--width", q->width, "Window width (pixels)")->capture_default_str()->check(CLI::Range(64, 8192));
  cmd->add_option("--height", q->height, "Window height (pixels)")->capture_default_str()->check(CLI::Range(64, 8192));
  cmd->add_option("--frames", q->frames, "Screenshot: frames rendered first (the frame rate is reported)")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->callback([=, &action] { action = [=] { return run_view(*q); }; });
}

void add_render_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("render", "Render the dance offscreen to PNG frames (a folder) or an MP4 (ffmpeg), beat indicator burnt in");
  auto q = std::make_shared<RenderRequest>();
  add_show_options(cmd, q->input, q->robot, q->audio, q->audio_offset, q->simulate);
  cmd->add_option("-o,--output", q->output, "out.mp4 (.mkv, .mov) or a folder for frame_NNNNN.png")->required();
  cmd->add_option("--fps", q->fps, "Frames per second")->capture_default_str()->check(CLI::Range(1.0, 240.0));
  cmd->add_option("--from", q->from_s, "Start (s into the dance)")->capture_default_str()->check(CLI::Range(0.0, 36000.0));
  cmd->add_option("--to", q->to_s, "End (s into the dance; 0: the end)")->capture_default_str()->check(CLI::Range(0.0, 36000.0));
  cmd->add_option("--width", q->width, "Frame width (pixels, even for MP4)")->capture_default_str()->check(CLI::Range(64, 8192));
  cmd->add_option("--height", q->height, "Frame height (pixels, even for MP4)")->capture_default_str()->check(CLI::Range(64, 8192));
  cmd->add_flag("--no-song", q->no_song, "MP4 without the song");
  cmd->add_flag("--overwrite", q->overwrite, "Replace an existing output");
  cmd->callback([=, &action] {
    if (is_video(q->output) && (q->width % 2 || q->height % 2)) throw CLI::ValidationError("--width/--height", "H.264 needs even frame sizes");
    action = [=] { return run_render(*q); };
  });
}

}  // namespace ginga_cli
