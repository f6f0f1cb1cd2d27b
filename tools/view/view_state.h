// The viewer's state, apart from the window and the panels (as MuJoCo's
// simulate keeps its state apart from its platform adapter): the dance
// time and mode, and the actions input posts, applied once per frame. Also
// the key bindings (one table for the keys, the help panel and view
// --help), the stepping by frame, beat or bar, the mouse gestures (drag,
// double-click, Ctrl+drag) as actions, and the selected body's joint
// readouts. No OpenGL here: tested without a display.
#pragma once
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "retarget/trajectory_io.h"
#include "tools/view/dance_view.h"

namespace ginga_view {

enum class StepUnit { frame, beat, bar };

// Where a step from dance time t lands: the next (direction > 0) or the
// previous (< 0) frame, beat or downbeat, clamped to [0, duration]; with no
// beats a beat is half a second and a bar two (the timeline still moves).
double step_time(const retarget::TrajectoryFile& trajectory, double t, StepUnit unit, int direction);

enum class Command {
  quit,
  play_pause,
  step,  // unit, direction
  restart,
  switch_mode,  // kinematic <-> simulation, at the same dance time
  screenshot,
  camera_tracking,  // toggle
  camera_move,      // mouse (mjtMouse), dx, dy as fractions of the window height
  select,           // x, y in window pixels
  perturb_begin,    // mouse: mjPERT_TRANSLATE or mjPERT_ROTATE
  perturb_move,     // mouse (mjtMouse), dx, dy
  perturb_end,
};

struct Action {
  Command command;
  StepUnit unit = StepUnit::frame;
  int direction = 0;
  int mouse = 0;
  double x = 0, y = 0;
};

// GLFW key codes and modifier bits (GLFW_MOD_SHIFT 1, GLFW_MOD_CONTROL 2).
struct KeyBinding {
  int key, mods;
  const char* keys;  // as the help shows it
  const char* what;
  Action action;
};
const std::vector<KeyBinding>& key_bindings();
std::optional<Action> action_of_key(int key, int mods);
// The keys and mouse gestures, one per line (view --help and the panel).
std::string keys_help();

// Mouse buttons and gestures turned into actions, as in simulate: left drag
// rotates the camera, right drag pans, middle drag and scroll zoom; a
// double-click selects a body; Ctrl + right drag pushes the selected body,
// Ctrl + left drag twists it (simulation); shift held at the press: the
// horizontal variants.
class MouseGestures {
 public:
  static constexpr double kDoubleClickS = 0.35, kDoubleClickPx = 6;
  // press: true on press, false on release; time_s: the event's clock.
  void button(int button, bool press, int mods, double time_s, std::vector<Action>& out);
  void move(double x, double y, int window_height, std::vector<Action>& out);
  bool dragging() const { return left_ || right_ || middle_; }

 private:
  bool left_ = false, right_ = false, middle_ = false, perturbing_ = false, shift_ = false;  // shift: held at the press
  double x_ = 0, y_ = 0, last_press_s_ = -1, last_press_x_ = 0, last_press_y_ = 0;
};

struct ViewState {
  double time_s = 0, speed = 1;
  bool playing = true, loop = true;
  bool catching_up = false;  // simulation: the robot is still stepping towards time_s
  PlaybackMode mode = PlaybackMode::kinematic;
  bool show_help = false;
  std::string message;  // the last thing worth telling the user
  std::vector<Action> pending;
  void post(const Action& a) { pending.push_back(a); }
  // The clock moved by a frame of wall time (playing, not catching up,
  // looping or stopping at the end).
  void advance(double wall_dt_s, double duration_s);
  // A step, pausing the dance (as simulate's arrow keys do).
  void step(const retarget::TrajectoryFile& trajectory, StepUnit unit, int direction, double duration_s);
};

// The joints of a selected body: angle, velocity and actuator torque with
// their limits, a history of each for the plots.
struct JointReadout {
  std::string name;
  int joint = -1, actuator = -1;  // actuator: -1 when none drives it
  bool limited = false;
  double range[2] = {0, 0};    // rad
  double torque_limit_nm = 0;  // 0: none stated
  std::deque<float> angle_deg, velocity_deg_s, torque_nm;
};
struct BodyReadouts {
  static constexpr size_t kSamples = 300;
  int body = -1;
  std::string name;
  std::vector<JointReadout> joints;  // the body's hinge joints
  // The body's joints (body <= 0: none selected).
  void select(const mjModel* m, int body);
  // One sample of each joint from d.
  void sample(const mjModel* m, const mjData* d);
};

}  // namespace ginga_view
