// view: a humanoid dancing in a GLFW window (MuJoCo's mjv/mjr rendering,
// Dear ImGui panels), kinematic replay of a checked trajectory; and
// --screenshot for headless renders (under Xvfb).
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <cairo.h>
#include <imgui.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "retarget/balance.h"
#include "sim/sweep.h"
#include "tools/commands.h"

namespace ginga_cli {

namespace {

namespace fs = std::filesystem;

struct ViewRequest {
  std::string input, robot, screenshot;
  double at_s = 1.0;
  int width = 1280, height = 720;
  int frames = 60;  // headless: frames rendered to measure the frame rate
};

// Mouse as in MuJoCo's simulate: left drag rotates, right drag pans
// (horizontal plane), middle / scroll zooms.
struct Mouse {
  bool left = false, right = false, middle = false;
  double x = 0, y = 0;
};

struct Viewer {
  const mjModel* m = nullptr;
  mjData* d = nullptr;
  mjvCamera cam;
  mjvOption opt;
  mjvScene scn;
  mjrContext con;
  Mouse mouse;
};
Viewer* g_viewer = nullptr;  // GLFW callbacks carry no user data we can type

void on_button(GLFWwindow* w, int, int, int) {
  if (ImGui::GetIO().WantCaptureMouse) return;
  Mouse& ms = g_viewer->mouse;
  ms.left = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  ms.right = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
  ms.middle = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
  glfwGetCursorPos(w, &ms.x, &ms.y);
}

void on_move(GLFWwindow* w, double x, double y) {
  Mouse& ms = g_viewer->mouse;
  const double dx = x - ms.x, dy = y - ms.y;
  ms.x = x, ms.y = y;
  if (!ms.left && !ms.right && !ms.middle) return;
  int width = 1, height = 1;
  glfwGetWindowSize(w, &width, &height);
  const mjtMouse action = ms.right ? mjMOUSE_MOVE_H : ms.left ? mjMOUSE_ROTATE_V : mjMOUSE_ZOOM;
  mjv_moveCamera(g_viewer->m, action, dx / height, dy / height, &g_viewer->scn, &g_viewer->cam);
}

void on_scroll(GLFWwindow*, double, double dy) {
  if (ImGui::GetIO().WantCaptureMouse) return;
  mjv_moveCamera(g_viewer->m, mjMOUSE_ZOOM, 0, -0.05 * dy, &g_viewer->scn, &g_viewer->cam);
}

// RGB rows bottom-up (mjr_readPixels) -> PNG through cairo.
void write_png(const std::string& path, const std::vector<unsigned char>& rgb, int w, int h) {
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
  unsigned char* px = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  cairo_surface_flush(s);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned char* src = &rgb[static_cast<size_t>(((h - 1 - y) * w + x) * 3)];
      uint32_t* dst = reinterpret_cast<uint32_t*>(px + y * stride) + x;
      *dst = (uint32_t{src[0]} << 16) | (uint32_t{src[1]} << 8) | src[2];
    }
  cairo_surface_mark_dirty(s);
  const std::string tmp = path + ".tmp.png";
  const cairo_status_t st = cairo_surface_write_to_png(s, tmp.c_str());
  cairo_surface_destroy(s);
  if (st != CAIRO_STATUS_SUCCESS || std::rename(tmp.c_str(), path.c_str()) != 0)
    throw tga::InputError(path, 0, std::string("cannot write the screenshot: ") + cairo_status_to_string(st));
}

int run_view(const ViewRequest& q) {
  // The dance: a job (retargeted here) or a trajectory with its scene.
  retarget::TrajectoryFile t;
  std::string scene = q.robot;
  const std::string ext = fs::path(q.input).extension().string();
  if (ext == ".yaml" || ext == ".yml") {
    const retarget::Job job = retarget::load_job(q.input);
    if (scene.empty()) scene = job.scene;
    std::printf("view: retargeting %s ...\n", q.input.c_str());
    t = retarget_dance(request_of_job(job)).file;
  } else {
    if (scene.empty()) throw CLI::ValidationError("--robot", "give the scene holding the robot");
    t = sim::read_trajectory_json(q.input);
  }
  const retarget::ModelPtr m = retarget::load_model(scene);
  if (m->nq != t.nq) throw tga::InputError(scene, 0, "the scene's robot has nq " + std::to_string(m->nq) + ", the trajectory " + std::to_string(t.nq));
  retarget::DataPtr dp = retarget::make_data(m.get());
  mjData* d = dp.get();
  const double lift = -retarget::lowest_geom_z(m.get(), d, t.trajectory.qpos.data());
  const int fj = retarget::free_joint_of(m.get()), root_q = fj >= 0 ? m->jnt_qposadr[fj] : -1, root_body = fj >= 0 ? m->jnt_bodyid[fj] : -1;
  mj_forward(m.get(), d);  // the first pose (lowest_geom_z set it): the COM height frames the camera
  const double duration = (t.trajectory.frames - 1) / t.trajectory.rate_hz;

  if (!glfwInit()) throw tga::InputError("display", 0, "GLFW cannot start: no X server? (headless: xvfb-run -a ginga view ...)");
  const bool headless = !q.screenshot.empty();
  glfwWindowHint(GLFW_VISIBLE, headless ? GLFW_FALSE : GLFW_TRUE);
  GLFWwindow* window = glfwCreateWindow(q.width, q.height, ("ginga view: " + q.input).c_str(), nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    throw tga::InputError("display", 0, "no OpenGL window could be created (headless: xvfb-run -a ginga view ...)");
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(headless ? 0 : 1);
  Viewer v;
  v.m = m.get(), v.d = d;
  g_viewer = &v;
  mjv_defaultCamera(&v.cam);
  mjv_defaultOption(&v.opt);
  mjv_defaultScene(&v.scn);
  mjr_defaultContext(&v.con);
  mjv_makeScene(m.get(), &v.scn, 2000);
  mjr_makeContext(m.get(), &v.con, mjFONTSCALE_100);
  v.cam.type = mjCAMERA_TRACKING;
  v.cam.trackbodyid = std::max(root_body, 0);
  // Framed on the robot, whatever the floor's size: four COM heights away.
  v.cam.distance = root_body >= 0 ? 4.0 * (d->subtree_com[3 * root_body + 2] + lift) : 2.0 * m->stat.extent;
  v.cam.elevation = -15;
  v.cam.azimuth = 150;
  glfwSetMouseButtonCallback(window, on_button);
  glfwSetCursorPosCallback(window, on_move);
  glfwSetScrollCallback(window, on_scroll);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui_ImplGlfw_InitForOpenGL(window, true);  // chains the callbacks above
  ImGui_ImplOpenGL3_Init("#version 130");

  double time_s = headless ? q.at_s : 0, speed = 1;
  bool playing = !headless, loop = true, show_com = true, show_contacts = false, show_help = false;
  auto last = std::chrono::steady_clock::now();
  int rendered = 0;
  const auto start = std::chrono::steady_clock::now();
  std::vector<unsigned char> rgb;
  while (!glfwWindowShouldClose(window)) {
    const auto now = std::chrono::steady_clock::now();
    const double wall_dt = std::chrono::duration<double>(now - last).count();
    last = now;
    if (playing) time_s += wall_dt * speed;
    if (time_s > duration) time_s = loop ? std::fmod(time_s, duration) : duration;
    // Kinematic replay: the reference pose, standing on the floor.
    const int f = std::clamp(static_cast<int>(std::lround(time_s * t.trajectory.rate_hz)), 0, t.trajectory.frames - 1);
    mju_copy(d->qpos, &t.trajectory.qpos[static_cast<size_t>(f * m->nq)], m->nq);
    if (root_q >= 0) d->qpos[root_q + 2] += lift;
    mj_forward(m.get(), d);
    // Beat and bar: the last beat at or before now.
    int beat = -1;
    for (size_t i = 0; i < t.beat_times.size(); ++i)
      if (t.beat_times[i] - t.trajectory.start_s <= time_s) beat = static_cast<int>(i);
    const double since_beat = beat >= 0 ? time_s - (t.beat_times[static_cast<size_t>(beat)] - t.trajectory.start_s) : 1e9;

    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    const mjrRect viewport{0, 0, fw, fh};
    v.opt.flags[mjVIS_CONTACTPOINT] = show_contacts;
    v.opt.flags[mjVIS_CONTACTFORCE] = show_contacts;
    mjv_updateScene(m.get(), d, &v.opt, nullptr, &v.cam, mjCAT_ALL, &v.scn);
    if (show_com && root_body >= 0 && v.scn.ngeom < v.scn.maxgeom) {
      // The COM's ground projection: a small red disc on the floor.
      mjvGeom* g = &v.scn.geoms[v.scn.ngeom++];
      const double r = 0.04 * (d->subtree_com[3 * root_body + 2]);
      const double size[3] = {r, r, 0.002};
      const double pos[3] = {d->subtree_com[3 * root_body], d->subtree_com[3 * root_body + 1], 0.003};
      const float rgba[4] = {0.9f, 0.1f, 0.1f, 1};
      mjv_initGeom(g, mjGEOM_CYLINDER, size, pos, nullptr, rgba);
    }
    mjr_render(viewport, &v.scn, &v.con);
    // The beat indicator, burnt into the frame (screenshots too).
    const bool flash = since_beat < 0.12;
    const bool downbeat = beat >= 0 && t.beats_per_bar > 0 && beat % t.beats_per_bar == 0;
    char status[160];
    std::snprintf(status, sizeof status, "%s  t %.2f / %.2f s  beat %d%s", flash ? (downbeat ? "[ DOWNBEAT ]" : "[ BEAT ]") : "            ", time_s,
                  duration, beat + 1, playing ? "" : "  (paused)");
    mjr_overlay(mjFONT_BIG, mjGRID_TOPLEFT, viewport, status, nullptr, &v.con);

    if (headless) {
      ++rendered;
      if (rendered >= q.frames) {
        rgb.resize(static_cast<size_t>(fw * fh * 3));
        mjr_readPixels(rgb.data(), nullptr, viewport, &v.con);
        write_png(q.screenshot, rgb, fw, fh);
        const double fps = rendered / std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("view: %dx%d screenshot at t %.2f s -> %s; %d frames rendered at %.1f frames/s\n", fw, fh, time_s, q.screenshot.c_str(), rendered, fps);
        break;
      }
      glfwSwapBuffers(window);
      continue;
    }
    // Panels.
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    ImGui::Begin("ginga");
    if (ImGui::Button(playing ? "pause" : "play")) playing = !playing;
    ImGui::SameLine();
    if (ImGui::Button("<")) time_s = std::max(0.0, time_s - 1 / t.trajectory.rate_hz * 10), playing = false;
    ImGui::SameLine();
    if (ImGui::Button(">")) time_s = std::min(duration, time_s + 1 / t.trajectory.rate_hz * 10), playing = false;
    ImGui::SameLine();
    ImGui::Checkbox("loop", &loop);
    float ts = static_cast<float>(time_s), sp = static_cast<float>(speed);
    if (ImGui::SliderFloat("time (s)", &ts, 0, static_cast<float>(duration))) time_s = ts;
    if (ImGui::SliderFloat("speed", &sp, 0.1f, 2.0f)) speed = sp;
    ImGui::TextColored(flash ? ImVec4(1, downbeat ? 0.2f : 0.8f, 0.2f, 1) : ImVec4(0.5f, 0.5f, 0.5f, 1), "%s beat %d of %zu",
                       flash ? (downbeat ? "DOWNBEAT" : "BEAT") : "    ", beat + 1, t.beat_times.size());
    ImGui::Checkbox("COM ground projection", &show_com);
    ImGui::Checkbox("contacts and forces", &show_contacts);
    ImGui::Checkbox("help", &show_help);
    if (show_help)
      ImGui::TextUnformatted("space: play/pause   left/right: step   home: restart\nmouse: left drag rotate, right drag pan, scroll zoom");
    ImGui::Text("robot %s, %d frames at %.0f Hz, mode %s", t.robot_name.c_str(), t.trajectory.frames, t.trajectory.rate_hz, t.mode.c_str());
    ImGui::End();
    if (!ImGui::GetIO().WantCaptureKeyboard) {
      if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space))) playing = !playing;
      if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_RightArrow))) time_s = std::min(duration, time_s + 0.02), playing = false;
      if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_LeftArrow))) time_s = std::max(0.0, time_s - 0.02), playing = false;
      if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Home))) time_s = 0;
    }
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    glfwSwapBuffers(window);
    glfwPollEvents();
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  mjv_freeScene(&v.scn);
  mjr_freeContext(&v.con);
  glfwDestroyWindow(window);
  glfwTerminate();
  g_viewer = nullptr;
  return kExitOk;
}

}  // namespace

void add_view_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("view", "Watch the dance in a window (MuJoCo rendering, ImGui panels), or write a screenshot");
  auto q = std::make_shared<ViewRequest>();
  cmd->add_option("INPUT", q->input, "Job (.yaml, retargeted first) or trajectory (.json) from ginga retarget")->required()->check(CLI::ExistingFile);
  cmd->add_option("--robot", q->robot, "Scene MJCF holding the robot (default for a job: its scene)")->check(CLI::ExistingFile);
  cmd->add_option("--screenshot", q->screenshot, "Render offscreen (hidden window; works under xvfb-run) and write this PNG");
  cmd->add_option("--at", q->at_s, "Screenshot time (s into the dance)")->capture_default_str()->check(CLI::Range(0.0, 36000.0));
  cmd->add_option("--width", q->width, "Window width (pixels)")->capture_default_str()->check(CLI::Range(64, 8192));
  cmd->add_option("--height", q->height, "Window height (pixels)")->capture_default_str()->check(CLI::Range(64, 8192));
  cmd->add_option("--frames", q->frames, "Screenshot: frames rendered first (the frame rate is reported)")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->callback([=, &action] { action = [=] { return run_view(*q); }; });
}

}  // namespace ginga_cli
