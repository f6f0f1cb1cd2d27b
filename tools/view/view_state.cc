#include "tools/view/view_state.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>

namespace ginga_view {

namespace {

// Dance times (s from the start) of the beats, or of the downbeats.
std::vector<double> marks(const retarget::TrajectoryFile& tf, StepUnit unit) {
  std::vector<double> out;
  const double start = tf.trajectory.start_s;
  const size_t bar = tf.beats_per_bar > 0 ? static_cast<size_t>(tf.beats_per_bar) : 4;
  for (size_t i = 0; i < tf.beat_times.size(); ++i)
    if (unit == StepUnit::beat || i % bar == 0) out.push_back(tf.beat_times[i] - start);
  return out;
}

}  // namespace

double step_time(const retarget::TrajectoryFile& tf, double t, StepUnit unit, int direction) {
  const double duration = (tf.trajectory.frames - 1) / tf.trajectory.rate_hz;
  const double eps = 1e-6;
  double to = t;
  if (unit == StepUnit::frame) {
    // To the neighbouring frame of the grid (a time between frames goes to the next one on).
    const double f = t * tf.trajectory.rate_hz;
    to = (direction > 0 ? std::floor(f + eps) + 1 : std::ceil(f - eps) - 1) / tf.trajectory.rate_hz;
  } else {
    const std::vector<double> m = marks(tf, unit);
    if (m.empty()) {
      to = t + (direction > 0 ? 1 : -1) * (unit == StepUnit::beat ? 0.5 : 2.0);
    } else if (direction > 0) {
      const auto it = std::upper_bound(m.begin(), m.end(), t + eps);
      to = it == m.end() ? duration : *it;
    } else {
      const auto it = std::lower_bound(m.begin(), m.end(), t - eps);
      to = it == m.begin() ? 0 : *(it - 1);
    }
  }
  return std::clamp(to, 0.0, duration);
}

const std::vector<KeyBinding>& key_bindings() {
  static const std::vector<KeyBinding> bindings = {
      {GLFW_KEY_ESCAPE, 0, "Esc, q", "quit", {Command::quit}},
      {GLFW_KEY_Q, 0, "", "", {Command::quit}},
      {GLFW_KEY_SPACE, 0, "space", "play / pause", {Command::play_pause}},
      {GLFW_KEY_RIGHT, 0, "right / left", "a frame on / back (pauses)", {Command::step, StepUnit::frame, 1}},
      {GLFW_KEY_LEFT, 0, "", "", {Command::step, StepUnit::frame, -1}},
      {GLFW_KEY_RIGHT, GLFW_MOD_SHIFT, "shift + right / left", "a beat on / back", {Command::step, StepUnit::beat, 1}},
      {GLFW_KEY_LEFT, GLFW_MOD_SHIFT, "", "", {Command::step, StepUnit::beat, -1}},
      {GLFW_KEY_RIGHT, GLFW_MOD_CONTROL, "ctrl + right / left", "a bar on / back", {Command::step, StepUnit::bar, 1}},
      {GLFW_KEY_LEFT, GLFW_MOD_CONTROL, "", "", {Command::step, StepUnit::bar, -1}},
      {GLFW_KEY_HOME, 0, "home", "back to the start", {Command::restart}},
      {GLFW_KEY_K, 0, "k", "kinematic <-> simulation, at the same time", {Command::switch_mode}},
      {GLFW_KEY_P, 0, "p", "screenshot (PNG, the scene without panels)", {Command::screenshot}},
      {GLFW_KEY_T, 0, "t", "camera tracks the robot / stays", {Command::camera_tracking}},
  };
  return bindings;
}

std::optional<Action> action_of_key(int key, int mods) {
  const int relevant = mods & (GLFW_MOD_SHIFT | GLFW_MOD_CONTROL);
  for (const KeyBinding& b : key_bindings())
    if (b.key == key && b.mods == relevant) return b.action;
  return std::nullopt;
}

std::string keys_help() {
  std::string out;
  for (const KeyBinding& b : key_bindings())
    if (*b.keys)
      out +=
          std::string(b.keys) + std::string(std::max<size_t>(2, 24 - std::string(b.keys).size()), ' ') + b.what + "\n";
  out +=
      "left drag               rotate the camera\n"
      "right drag              pan\n"
      "scroll, middle drag     zoom\n"
      "double-click            select a body (its joints' plots); on the floor: none\n"
      "ctrl + right drag       push the selected body (simulation; paused: slide the robot)\n"
      "ctrl + left drag        twist the selected body (simulation; paused: turn the robot)\n";
  return out;
}

void MouseGestures::button(int button, bool press, int mods, double time_s, std::vector<Action>& out) {
  bool* held = button == GLFW_MOUSE_BUTTON_LEFT     ? &left_
               : button == GLFW_MOUSE_BUTTON_RIGHT  ? &right_
               : button == GLFW_MOUSE_BUTTON_MIDDLE ? &middle_
                                                    : nullptr;
  if (!held) return;
  *held = press;
  if (press) shift_ = mods & GLFW_MOD_SHIFT;
  if (!press) {
    if (perturbing_ && !left_ && !right_) out.push_back({Command::perturb_end}), perturbing_ = false;
    return;
  }
  if ((mods & GLFW_MOD_CONTROL) && button != GLFW_MOUSE_BUTTON_MIDDLE) {
    out.push_back({Command::perturb_begin, StepUnit::frame, 0,
                   button == GLFW_MOUSE_BUTTON_RIGHT ? mjPERT_TRANSLATE : mjPERT_ROTATE});
    perturbing_ = true;
    return;
  }
  const bool twice = button == GLFW_MOUSE_BUTTON_LEFT && last_press_s_ >= 0 && time_s - last_press_s_ < kDoubleClickS &&
                     std::hypot(x_ - last_press_x_, y_ - last_press_y_) < kDoubleClickPx;
  if (twice) {
    out.push_back({Command::select, StepUnit::frame, 0, 0, x_, y_});
    last_press_s_ = -1;
  } else if (button == GLFW_MOUSE_BUTTON_LEFT) {
    last_press_s_ = time_s, last_press_x_ = x_, last_press_y_ = y_;
  }
}

void MouseGestures::move(double x, double y, int window_height, std::vector<Action>& out) {
  const bool shift = shift_;
  const double dx = (x - x_) / std::max(1, window_height), dy = (y - y_) / std::max(1, window_height);
  x_ = x, y_ = y;
  if (!dragging() || (dx == 0 && dy == 0)) return;
  if (perturbing_) {
    // As simulate: right drag moves (vertical plane, shift: horizontal), left rotates.
    const int action =
        right_ ? (shift ? mjMOUSE_MOVE_H : mjMOUSE_MOVE_V) : (shift ? mjMOUSE_ROTATE_H : mjMOUSE_ROTATE_V);
    out.push_back({Command::perturb_move, StepUnit::frame, 0, action, dx, dy});
    return;
  }
  const int action = right_ ? mjMOUSE_MOVE_H : left_ ? (shift ? mjMOUSE_ROTATE_H : mjMOUSE_ROTATE_V) : mjMOUSE_ZOOM;
  out.push_back({Command::camera_move, StepUnit::frame, 0, action, dx, dy});
}

void ViewState::advance(double wall_dt_s, double duration_s) {
  if (playing && !catching_up) time_s += wall_dt_s * speed;
  if (time_s > duration_s) time_s = loop && duration_s > 0 ? std::fmod(time_s, duration_s) : duration_s;
}

void ViewState::step(const retarget::TrajectoryFile& trajectory, StepUnit unit, int direction, double duration_s) {
  time_s = std::min(duration_s, step_time(trajectory, time_s, unit, direction));
  playing = false;
}

void BodyReadouts::select(const mjModel* m, int b) {
  joints.clear();
  body = b > 0 && b < m->nbody ? b : -1;
  name.clear();
  if (body < 0) return;
  const char* n = mj_id2name(m, mjOBJ_BODY, body);
  name = n ? n : "body " + std::to_string(body);
  for (int j = m->body_jntadr[body]; j >= 0 && j < m->body_jntadr[body] + m->body_jntnum[body]; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE) continue;
    JointReadout r;
    r.joint = j;
    const char* jn = mj_id2name(m, mjOBJ_JOINT, j);
    r.name = jn ? jn : "joint " + std::to_string(j);
    r.limited = m->jnt_limited[j];
    r.range[0] = m->jnt_range[2 * j], r.range[1] = m->jnt_range[2 * j + 1];
    for (int a = 0; a < m->nu; ++a)
      if (m->actuator_trntype[a] == mjTRN_JOINT && m->actuator_trnid[2 * a] == j) {
        r.actuator = a;
        if (m->actuator_forcelimited[a])
          r.torque_limit_nm =
              std::max(std::abs(m->actuator_forcerange[2 * a]), std::abs(m->actuator_forcerange[2 * a + 1]));
      }
    joints.push_back(std::move(r));
  }
}

void BodyReadouts::sample(const mjModel* m, const mjData* d) {
  for (JointReadout& r : joints) {
    push_sample(r.angle_deg, d->qpos[m->jnt_qposadr[r.joint]] * 180 / M_PI, kSamples);
    push_sample(r.velocity_deg_s, d->qvel[m->jnt_dofadr[r.joint]] * 180 / M_PI, kSamples);
    push_sample(r.torque_nm, r.actuator >= 0 ? d->actuator_force[r.actuator] : 0, kSamples);
  }
}

}  // namespace ginga_view
