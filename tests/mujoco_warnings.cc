// Without a handler MuJoCo appends its warnings to MUJOCO_LOG.TXT in the
// working folder (issue 13: no such file); the tests' go to stderr, as
// ginga's own do (tools/ginga.cc). Linked into every test binary that runs
// MuJoCo; set before main, so before any test.
#include <mujoco/mujoco.h>

#include <cstdio>

namespace {

void print_warning(const char* text) { std::fprintf(stderr, "MuJoCo warning: %s\n", text); }

const bool kInstalled = (mju_user_warning = print_warning, true);

}  // namespace
