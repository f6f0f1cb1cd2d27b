// The viewer's platform adapter (as simulate's GLFW adapter): a GLFW window
// with an OpenGL context, Dear ImGui on it, and input passed to an
// InputHandler found through the window's user pointer (no globals).
// Scripted input goes in through the same callbacks GLFW calls.
#pragma once
#include <mujoco/mujoco.h>

#include <string>
#include <vector>

struct GLFWwindow;

namespace ginga_view {

// Fails at once, before any work (tga::InputError, exit 2), when no X
// display opens, saying how to run headless: "xvfb-run -a ginga <command> ...".
void require_display(const std::string& command);

class InputHandler {
 public:
  virtual ~InputHandler() = default;
  virtual void key(int key, int mods) = 0;  // a press or a repeat
  virtual void button(int button, bool press, int mods, double time_s) = 0;
  virtual void cursor(double x, double y) = 0;
  virtual void scroll(double dy) = 0;
};

class Window {
 public:
  Window(int width, int height, bool visible, const std::string& title);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;
  // Callbacks to the handler, then ImGui on top (its callbacks chain ours;
  // it gets the input first and says when it wants it).
  void attach(InputHandler* handler, bool imgui);
  InputHandler* handler() const { return handler_; }
  bool should_close() const;
  void close();
  mjrRect viewport() const;  // the framebuffer
  int width() const;         // the window, in cursor pixels
  int height() const;
  void clear();  // the whole framebuffer, before the scene is drawn
  void begin_ui_frame();
  void end_ui_frame();  // ImGui drawn over the scene
  void swap();
  void poll();
  bool ui_wants_mouse() const;
  bool ui_wants_keyboard() const;
  // The window as shown, RGB rows top-down (before swap()).
  std::vector<unsigned char> read_shown_rgb() const;
  // Input as GLFW delivers it: through the installed callbacks (ImGui's, then ours).
  void inject_key(int key, int action, int mods);
  void inject_button(int button, int action, int mods);
  void inject_cursor(double x, double y);
  void inject_scroll(double dy);

 private:
  GLFWwindow* w_ = nullptr;
  InputHandler* handler_ = nullptr;
  bool imgui_ = false;
};

}  // namespace ginga_view
