#include <catch2/catch.hpp>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <filesystem>

#include "test_util.h"
#include "tools/view/input_script.h"
#include "tools/view/inputs.h"
#include "tools/view/view_state.h"

// The viewer's state without a window: steps, keys, mouse gestures, the
// selected body's joints, the input kinds and the input script.
namespace {
namespace fs = std::filesystem;
const std::string kSrc = GINGA_SOURCE_DIR;

// Beats every 0.5 s from clock 1.0 (the dance's zero), 2 a bar; 10 s at 100 Hz.
retarget::TrajectoryFile beats_every_half_second() {
  retarget::TrajectoryFile t;
  t.trajectory.start_s = 1.0;
  t.trajectory.rate_hz = 100;
  t.trajectory.frames = 1001;
  for (int i = 0; i < 12; ++i) t.beat_times.push_back(1.0 + 0.5 * i);
  t.beats_per_bar = 2;
  return t;
}

std::vector<ginga_view::Action> click(ginga_view::MouseGestures& g, double x, double y, double t, int mods = 0) {
  std::vector<ginga_view::Action> out;
  g.move(x, y, 720, out);
  out.clear();
  g.button(GLFW_MOUSE_BUTTON_LEFT, true, mods, t, out);
  g.button(GLFW_MOUSE_BUTTON_LEFT, false, mods, t + 0.01, out);
  return out;
}
}  // namespace

TEST_CASE("Steps by frame, beat and bar on the dance's clock", "[view]") {
  using ginga_view::StepUnit;
  const auto t = beats_every_half_second();
  CHECK(ginga_view::step_time(t, 0, StepUnit::frame, 1) == Approx(0.01));
  CHECK(ginga_view::step_time(t, 0.015, StepUnit::frame, 1) == Approx(0.02));
  CHECK(ginga_view::step_time(t, 0.015, StepUnit::frame, -1) == Approx(0.01));
  CHECK(ginga_view::step_time(t, 0, StepUnit::frame, -1) == 0);  // clamped at the start
  CHECK(ginga_view::step_time(t, 0, StepUnit::beat, 1) == Approx(0.5));
  CHECK(ginga_view::step_time(t, 0.5, StepUnit::beat, 1) == Approx(1.0));  // from a beat: the next one
  CHECK(ginga_view::step_time(t, 0.7, StepUnit::beat, -1) == Approx(0.5));
  CHECK(ginga_view::step_time(t, 0.5, StepUnit::beat, -1) == Approx(0.0));
  CHECK(ginga_view::step_time(t, 0.2, StepUnit::bar, 1) == Approx(1.0));  // downbeats: beats 0, 2, 4 ...
  CHECK(ginga_view::step_time(t, 1.0, StepUnit::bar, 1) == Approx(2.0));
  CHECK(ginga_view::step_time(t, 1.5, StepUnit::bar, -1) == Approx(1.0));
  CHECK(ginga_view::step_time(t, 9.9, StepUnit::beat, 1) == Approx(10.0));  // past the last beat: the end
  auto no_beats = t;
  no_beats.beat_times.clear();
  CHECK(ginga_view::step_time(no_beats, 1, StepUnit::beat, 1) == Approx(1.5));
  CHECK(ginga_view::step_time(no_beats, 1, StepUnit::bar, -1) == Approx(0));
}

TEST_CASE("The view state: stepping pauses, the clock loops or stops", "[view]") {
  const auto t = beats_every_half_second();
  ginga_view::ViewState s;
  s.time_s = 0.2;
  s.step(t, ginga_view::StepUnit::beat, 1, 10);
  CHECK(s.time_s == Approx(0.5));
  CHECK_FALSE(s.playing);
  s.playing = true;
  s.advance(0.25, 10);
  CHECK(s.time_s == Approx(0.75));
  s.catching_up = true;  // simulation behind: the clock waits
  s.advance(0.25, 10);
  CHECK(s.time_s == Approx(0.75));
  s.catching_up = false;
  s.time_s = 9.9;
  s.advance(0.2, 10);
  CHECK(s.time_s == Approx(0.1));
  s.loop = false, s.time_s = 9.9;
  s.advance(0.2, 10);
  CHECK(s.time_s == 10);
}

TEST_CASE("Keys: one binding table for the window and the help", "[view]") {
  using ginga_view::Command;
  CHECK(ginga_view::action_of_key(GLFW_KEY_ESCAPE, 0)->command == Command::quit);
  CHECK(ginga_view::action_of_key(GLFW_KEY_Q, 0)->command == Command::quit);
  CHECK(ginga_view::action_of_key(GLFW_KEY_K, 0)->command == Command::switch_mode);
  const auto beat = ginga_view::action_of_key(GLFW_KEY_RIGHT, GLFW_MOD_SHIFT);
  REQUIRE(beat);
  CHECK(beat->unit == ginga_view::StepUnit::beat);
  CHECK(beat->direction == 1);
  const auto bar = ginga_view::action_of_key(GLFW_KEY_LEFT, GLFW_MOD_CONTROL | GLFW_MOD_ALT);  // alt ignored
  REQUIRE(bar);
  CHECK(bar->unit == ginga_view::StepUnit::bar);
  CHECK(bar->direction == -1);
  CHECK_FALSE(ginga_view::action_of_key(GLFW_KEY_Z, 0));
  const std::string help = ginga_view::keys_help();
  for (const char* k : {"Esc, q", "shift + right", "ctrl + right", "double-click", "ctrl + right drag"})
    CHECK_THAT(help, Catch::Contains(k));
}

TEST_CASE("Mouse gestures: drags, double-click, Ctrl+drag", "[view]") {
  using ginga_view::Command;
  ginga_view::MouseGestures g;
  CHECK(click(g, 100, 100, 1.0).empty());
  const auto twice = click(g, 101, 100, 1.2);  // within 0.35 s and 6 px
  REQUIRE(twice.size() == 1);
  CHECK(twice[0].command == Command::select);
  CHECK(twice[0].x == 101);
  CHECK(click(g, 300, 100, 2.0).empty());
  CHECK(click(g, 300, 100, 2.5).empty());  // too slow: no double-click
  std::vector<ginga_view::Action> out;
  g.button(GLFW_MOUSE_BUTTON_LEFT, true, 0, 3.0, out);
  g.move(372, 100, 720, out);  // a drag rotates the camera: dx as a share of the height
  REQUIRE(out.size() == 1);
  CHECK(out[0].command == Command::camera_move);
  CHECK(out[0].mouse == mjMOUSE_ROTATE_V);
  CHECK(out[0].x == Approx(0.1));
  g.button(GLFW_MOUSE_BUTTON_LEFT, false, 0, 3.1, out);
  out.clear();
  g.button(GLFW_MOUSE_BUTTON_RIGHT, true, GLFW_MOD_CONTROL, 4.0, out);
  g.move(372, 172, 720, out);
  g.button(GLFW_MOUSE_BUTTON_RIGHT, false, GLFW_MOD_CONTROL, 4.1, out);
  REQUIRE(out.size() == 3);
  CHECK(out[0].command == Command::perturb_begin);
  CHECK(out[0].mouse == mjPERT_TRANSLATE);
  CHECK(out[1].command == Command::perturb_move);
  CHECK(out[1].mouse == mjMOUSE_MOVE_V);
  CHECK(out[1].y == Approx(0.1));
  CHECK(out[2].command == Command::perturb_end);
}

TEST_CASE("A selected body's joints, limits and samples", "[view]") {
  const retarget::ModelPtr m = retarget::load_model(kSrc + "/models/ginga_mini/ginga_mini.xml");
  const int head = mj_name2id(m.get(), mjOBJ_BODY, "head");
  REQUIRE(head > 0);
  ginga_view::BodyReadouts b;
  b.select(m.get(), head);
  CHECK(b.name == "head");
  REQUIRE(b.joints.size() == static_cast<size_t>(m->body_jntnum[head]));
  const ginga_view::JointReadout& j = b.joints[0];
  CHECK(j.name == mj_id2name(m.get(), mjOBJ_JOINT, m->body_jntadr[head]));
  CHECK(j.range[0] == m->jnt_range[2 * j.joint]);
  retarget::DataPtr d = retarget::make_data(m.get());
  d->qpos[m->jnt_qposadr[j.joint]] = 0.5;
  d->qvel[m->jnt_dofadr[j.joint]] = -1.0;
  b.sample(m.get(), d.get());
  REQUIRE(b.joints[0].angle_deg.size() == 1);
  CHECK(b.joints[0].angle_deg.back() == Approx(0.5 * 180 / M_PI));
  CHECK(b.joints[0].velocity_deg_s.back() == Approx(-180 / M_PI));
  b.select(m.get(), 0);  // the world (the floor): nothing
  CHECK(b.body == -1);
  CHECK(b.joints.empty());
}

TEST_CASE("A trajectory's robot: the built-in scene for it, or its own file", "[view]") {
  const std::string models = kSrc + "/models", scenes = kSrc + "/scenes";
  retarget::TrajectoryFile t;
  t.robot_path = models + "/ginga_h/ginga_h.xml";
  t.robot_name = "ginga_h";
  CHECK(fs::path(ginga_view::scene_of_trajectory(t, "/elsewhere/t.json", models, scenes)).filename() ==
        "ginga_h_floor.xml");
  t.robot_path = "models/ginga_mini/ginga_mini.xml";  // written from another working folder
  t.robot_name = "ginga_mini";
  CHECK(fs::path(ginga_view::scene_of_trajectory(t, "/elsewhere/t.json", models, scenes)).filename() ==
        "ginga_mini_floor.xml");
  t.robot_path = "/nowhere/robot.xml";
  t.robot_name = "robot";
  CHECK_THAT(test_util::error_of([&] { ginga_view::scene_of_trajectory(t, "t.json", models, scenes); }),
             Catch::Contains("--robot"));
}

TEST_CASE("The input script: steps, expansions, errors named", "[view]") {
  using Kind = ginga_view::ScriptStep::Kind;
  const fs::path dir = test_util::temp_dir("view-script");
  const std::string path = (dir / "keys.txt").string();
  tga::write_file_atomic(path, "# a test\nkey right shift\ndoubleclick 10 20\nwait 5\nstate\nscreenshot a.png\n");
  const auto steps = ginga_view::read_input_script(path);
  REQUIRE(steps.size() == 10);
  CHECK(steps[0].kind == Kind::key);
  CHECK(steps[0].code == GLFW_KEY_RIGHT);
  CHECK(steps[0].mods == GLFW_MOD_SHIFT);
  CHECK(steps[1].kind == Kind::cursor);
  CHECK(steps[1].x == 10);
  CHECK(steps[2].kind == Kind::press);
  CHECK(steps[4].kind == Kind::press);  // twice
  CHECK(steps[6].kind == Kind::wait);
  CHECK(steps[7].frames == 5);
  CHECK(steps[9].file == "a.png");
  tga::write_file_atomic(path, "wait 1\nkey nosuchkey\n");
  CHECK_THAT(test_util::error_of([&] { ginga_view::read_input_script(path); }),
             Catch::Contains("keys.txt:2") && Catch::Contains("nosuchkey"));
  CHECK(ginga_view::key_of_name("Escape") == GLFW_KEY_ESCAPE);
  CHECK(ginga_view::key_of_name("q") == GLFW_KEY_Q);
}
