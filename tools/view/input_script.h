// Scripted input for the viewer (view --script FILE): key presses and mouse
// gestures replayed through the window's own input callbacks, frame by
// frame, with screenshots and state lines for tests. One step a line, '#'
// starts a comment; coordinates in window pixels from the top left:
//   key NAME [shift] [ctrl]        press and release (NAME: a letter, a digit,
//                                  space escape left right up down home end)
//   click X Y | doubleclick X Y    left button
//   drag left|right|middle X0 Y0 X1 Y1 [shift] [ctrl]   over 10 frames
//   move X Y | press BUTTON [shift] [ctrl] | release BUTTON   the parts of a drag
//   scroll DY
//   wait FRAMES                    let frames pass (each 1/60 s of the
//                                  view's clock when playing, whatever
//                                  the machine's drawing speed)
//   settle                         frames pass until the simulation has
//                                  reached the view's time (at most 2000)
//   state                          print the view's state on stdout
//   screenshot FILE.png            the window as shown, panels included
// state and screenshot wait for the actions posted before them to apply.
// The window closes after the last step.
#pragma once
#include <string>
#include <vector>

namespace ginga_view {

struct ScriptStep {
  enum class Kind { key, cursor, press, release, scroll, wait, settle, state, screenshot } kind;
  int code = 0, mods = 0;  // key: GLFW key; press/release: GLFW mouse button
  double x = 0, y = 0;     // cursor: position; scroll: y = lines
  int frames = 0;          // wait
  std::string file;        // screenshot
  int line = 0;
};

// Throws tga::InputError naming the file, line and word.
std::vector<ScriptStep> read_input_script(const std::string& path);

// GLFW key code of a name (case-insensitive); -1 if unknown.
int key_of_name(const std::string& name);

}  // namespace ginga_view
