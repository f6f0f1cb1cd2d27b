// Without handlers MuJoCo appends its warnings and errors to MUJOCO_LOG.TXT
// in the working folder (issue 13: no such file) and exits with 1 on an
// error, which ctest reports as a bare failure; the tests' go to stderr, as
// ginga's own warnings do (tools/ginga.cc), and an error aborts with its
// message (MuJoCo's error handler must not return, and an exception cannot
// unwind through its C frames). Linked into every test binary that runs
// MuJoCo; set before main, so before any test.
#include <mujoco/mujoco.h>

#include <cstdio>
#include <cstdlib>

namespace {

void print_warning(const char* text) { std::fprintf(stderr, "MuJoCo warning: %s\n", text); }

[[noreturn]] void abort_on_error(const char* text) {
  std::fprintf(stderr, "MuJoCo error (the test binary aborts): %s\n", text);
  std::fflush(stderr);
  std::abort();
}

const bool kInstalled = (mju_user_warning = print_warning, mju_user_error = abort_on_error, true);

}  // namespace
