#include "tools/view/window.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>

#include "tga/tga.h"

namespace ginga_view {

namespace {

std::string headless_hint(const std::string& command) {
  return "no X display (DISPLAY " +
         std::string(std::getenv("DISPLAY") ? std::string("'") + std::getenv("DISPLAY") + "' cannot be opened"
                                            : "is not set") +
         "): run it on a virtual one: xvfb-run -a ginga " + command + " ...";
}

InputHandler* handler_of(GLFWwindow* w) {
  const auto* window = static_cast<const Window*>(glfwGetWindowUserPointer(w));
  return window ? window->handler() : nullptr;
}

void on_key(GLFWwindow* w, int key, int, int action, int mods) {
  InputHandler* h = handler_of(w);
  if (h && action != GLFW_RELEASE) h->key(key, mods);
}

void on_button(GLFWwindow* w, int button, int action, int mods) {
  if (InputHandler* h = handler_of(w)) h->button(button, action == GLFW_PRESS, mods, glfwGetTime());
}

void on_cursor(GLFWwindow* w, double x, double y) {
  if (InputHandler* h = handler_of(w)) h->cursor(x, y);
}

void on_scroll(GLFWwindow* w, double, double dy) {
  if (InputHandler* h = handler_of(w)) h->scroll(dy);
}

}  // namespace

void require_display(const std::string& command) {
  if (!glfwInit()) throw tga::InputError("display", 0, headless_hint(command));
  glfwTerminate();
}

Window::Window(int width, int height, bool visible, const std::string& title) {
  if (!glfwInit()) throw tga::InputError("display", 0, headless_hint("view"));
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  w_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!w_) {
    glfwTerminate();
    throw tga::InputError("display", 0, "no OpenGL window could be created (headless: xvfb-run -a ginga ...)");
  }
  glfwSetWindowUserPointer(w_, this);
  glfwMakeContextCurrent(w_);
  glfwSwapInterval(visible ? 1 : 0);
}

Window::~Window() {
  if (imgui_) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  glfwDestroyWindow(w_);
  glfwTerminate();
}

void Window::attach(InputHandler* handler, bool imgui) {
  handler_ = handler;
  glfwSetKeyCallback(w_, on_key);
  glfwSetMouseButtonCallback(w_, on_button);
  glfwSetCursorPosCallback(w_, on_cursor);
  glfwSetScrollCallback(w_, on_scroll);
  if (!imgui || imgui_) return;
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;    // no imgui.ini in the user's folder
  ImGui_ImplGlfw_InitForOpenGL(w_, true);  // chains the callbacks above
  ImGui_ImplOpenGL3_Init("#version 130");
  imgui_ = true;
}

bool Window::should_close() const { return glfwWindowShouldClose(w_); }
void Window::close() { glfwSetWindowShouldClose(w_, GLFW_TRUE); }

mjrRect Window::viewport() const {
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(w_, &fw, &fh);
  return {0, 0, fw, fh};
}

int Window::width() const {
  int w = 0, h = 0;
  glfwGetWindowSize(w_, &w, &h);
  return w;
}

int Window::height() const {
  int w = 0, h = 0;
  glfwGetWindowSize(w_, &w, &h);
  return h;
}

void Window::clear() {
  const mjrRect v = viewport();
  glViewport(0, 0, v.width, v.height);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0.06f, 0.06f, 0.08f, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void Window::begin_ui_frame() {
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void Window::end_ui_frame() {
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

void Window::swap() { glfwSwapBuffers(w_); }
void Window::poll() { glfwPollEvents(); }
bool Window::ui_wants_mouse() const { return imgui_ && ImGui::GetIO().WantCaptureMouse; }
bool Window::ui_wants_keyboard() const { return imgui_ && ImGui::GetIO().WantCaptureKeyboard; }

std::vector<unsigned char> Window::read_shown_rgb() const {
  const mjrRect v = viewport();
  const size_t row = static_cast<size_t>(v.width) * 3;
  std::vector<unsigned char> up(row * static_cast<size_t>(v.height)), out(up.size());
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, v.width, v.height, GL_RGB, GL_UNSIGNED_BYTE, up.data());
  for (int y = 0; y < v.height; ++y)
    std::copy_n(&up[static_cast<size_t>(v.height - 1 - y) * row], row, &out[static_cast<size_t>(y) * row]);
  return out;
}

// The callbacks installed now (ImGui's when attached), read by swapping them out and back.
void Window::inject_key(int key, int action, int mods) {
  const GLFWkeyfun f = glfwSetKeyCallback(w_, nullptr);
  glfwSetKeyCallback(w_, f);
  if (f) f(w_, key, glfwGetKeyScancode(key), action, mods);
}

void Window::inject_button(int button, int action, int mods) {
  const GLFWmousebuttonfun f = glfwSetMouseButtonCallback(w_, nullptr);
  glfwSetMouseButtonCallback(w_, f);
  if (f) f(w_, button, action, mods);
}

void Window::inject_cursor(double x, double y) {
  // The pointer itself moves too, so ImGui (which polls it) sees the same place.
  glfwSetCursorPos(w_, x, y);
  const GLFWcursorposfun f = glfwSetCursorPosCallback(w_, nullptr);
  glfwSetCursorPosCallback(w_, f);
  if (f) f(w_, x, y);
}

void Window::inject_scroll(double dy) {
  const GLFWscrollfun f = glfwSetScrollCallback(w_, nullptr);
  glfwSetScrollCallback(w_, f);
  if (f) f(w_, 0, dy);
}

}  // namespace ginga_view
