#include "tools/view/input_script.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <sstream>

#include "tga/tga.h"

namespace ginga_view {

namespace {

using Kind = ScriptStep::Kind;

struct LineReader {
  const std::string& path;
  int line;
  std::istringstream words;

  [[noreturn]] void fail(const std::string& what) const { throw tga::InputError(path, line, what); }
  double number(const char* what) {
    double v = 0;
    if (!(words >> v)) fail(std::string("expected ") + what);
    return v;
  }
  // Trailing modifier words.
  int mods() {
    int m = 0;
    for (std::string w; words >> w;) {
      if (w == "shift")
        m |= GLFW_MOD_SHIFT;
      else if (w == "ctrl")
        m |= GLFW_MOD_CONTROL;
      else
        fail("unknown modifier '" + w + "' (shift, ctrl)");
    }
    return m;
  }
  int button() {
    std::string b;
    words >> b;
    if (b == "left") return GLFW_MOUSE_BUTTON_LEFT;
    if (b == "right") return GLFW_MOUSE_BUTTON_RIGHT;
    if (b == "middle") return GLFW_MOUSE_BUTTON_MIDDLE;
    fail("unknown mouse button '" + b + "' (left, right, middle)");
  }
};

void click(std::vector<ScriptStep>& out, double x, double y, int times, int line) {
  out.push_back({Kind::cursor, 0, 0, x, y, 0, "", line});
  for (int i = 0; i < times; ++i) {
    out.push_back({Kind::press, GLFW_MOUSE_BUTTON_LEFT, 0, 0, 0, 0, "", line});
    out.push_back({Kind::release, GLFW_MOUSE_BUTTON_LEFT, 0, 0, 0, 0, "", line});
  }
  out.push_back({Kind::wait, 0, 0, 0, 0, 1, "", line});
}

void drag(LineReader& r, std::vector<ScriptStep>& out) {
  const int button = r.button();
  const double x0 = r.number("X0"), y0 = r.number("Y0"), x1 = r.number("X1"), y1 = r.number("Y1");
  const int mods = r.mods();
  out.push_back({Kind::cursor, 0, 0, x0, y0, 0, "", r.line});
  out.push_back({Kind::press, button, mods, 0, 0, 0, "", r.line});
  const int steps = 10;
  for (int i = 1; i <= steps; ++i) {
    out.push_back({Kind::cursor, 0, 0, x0 + (x1 - x0) * i / steps, y0 + (y1 - y0) * i / steps, 0, "", r.line});
    out.push_back({Kind::wait, 0, 0, 0, 0, 1, "", r.line});
  }
  out.push_back({Kind::release, button, mods, 0, 0, 0, "", r.line});
}

void parse_line(LineReader& r, const std::string& verb, std::vector<ScriptStep>& out) {
  const int line = r.line;
  if (verb == "key") {
    std::string name;
    r.words >> name;
    const int key = key_of_name(name);
    if (key < 0) r.fail("unknown key '" + name + "'");
    out.push_back({Kind::key, key, r.mods(), 0, 0, 0, "", line});
  } else if (verb == "click" || verb == "doubleclick") {
    const double x = r.number("X"), y = r.number("Y");
    click(out, x, y, verb == "click" ? 1 : 2, line);
  } else if (verb == "drag") {
    drag(r, out);
  } else if (verb == "move") {
    const double x = r.number("X"), y = r.number("Y");
    out.push_back({Kind::cursor, 0, 0, x, y, 0, "", line});
  } else if (verb == "press" || verb == "release") {
    const int button = r.button();
    out.push_back({verb == "press" ? Kind::press : Kind::release, button, r.mods(), 0, 0, 0, "", line});
  } else if (verb == "scroll") {
    out.push_back({Kind::scroll, 0, 0, 0, r.number("DY"), 0, "", line});
  } else if (verb == "wait") {
    const double n = r.number("FRAMES");
    if (n < 0 || n > 1e6) r.fail("FRAMES out of 0..1000000");
    out.push_back({Kind::wait, 0, 0, 0, 0, static_cast<int>(n), "", line});
  } else if (verb == "settle" || verb == "state") {
    out.push_back({verb == "settle" ? Kind::settle : Kind::state, 0, 0, 0, 0, 0, "", line});
  } else if (verb == "screenshot") {
    std::string file;
    if (!(r.words >> file)) r.fail("expected FILE.png");
    out.push_back({Kind::screenshot, 0, 0, 0, 0, 0, file, line});
  } else {
    r.fail("unknown step '" + verb +
           "' (key click doubleclick drag move press release scroll wait settle state screenshot)");
  }
}

}  // namespace

int key_of_name(const std::string& name) {
  std::string n;
  for (char c : name) n += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (n.size() == 1 && n[0] >= 'a' && n[0] <= 'z') return GLFW_KEY_A + (n[0] - 'a');
  if (n.size() == 1 && n[0] >= '0' && n[0] <= '9') return GLFW_KEY_0 + (n[0] - '0');
  const std::pair<const char*, int> named[] = {
      {"space", GLFW_KEY_SPACE}, {"escape", GLFW_KEY_ESCAPE}, {"left", GLFW_KEY_LEFT}, {"right", GLFW_KEY_RIGHT},
      {"up", GLFW_KEY_UP},       {"down", GLFW_KEY_DOWN},     {"home", GLFW_KEY_HOME}, {"end", GLFW_KEY_END}};
  for (const auto& [word, key] : named)
    if (n == word) return key;
  return -1;
}

std::vector<ScriptStep> read_input_script(const std::string& path) {
  std::vector<ScriptStep> out;
  std::istringstream text(tga::read_file(path));
  int line = 0;
  for (std::string s; std::getline(text, s);) {
    ++line;
    if (const size_t hash = s.find('#'); hash != std::string::npos) s.erase(hash);
    LineReader r{path, line, std::istringstream(s)};
    std::string verb;
    if (!(r.words >> verb)) continue;
    parse_line(r, verb, out);
  }
  return out;
}

}  // namespace ginga_view
