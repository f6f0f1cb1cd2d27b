// ginga: dance motion capture -> beat-synchronous, checked robot trajectories.
#include <mujoco/mujoco.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <set>
#include <string>

#include "tga/error.h"
#include "tga/output.h"
#include "tools/commands.h"
#include "tools/progress.h"

namespace ginga_cli {

std::string models_dir() {
  const char* env = std::getenv("GINGA_MODELS_DIR");
  return env ? env : GINGA_MODELS_DIR;
}

std::string scenes_dir() { return (std::filesystem::path(models_dir()) / ".." / "scenes").lexically_normal().string(); }

namespace {

// MuJoCo's warnings go to ginga's stderr, each distinct text once, instead
// of MUJOCO_LOG.TXT in the working folder. The checks see them through
// mjData::warning, not through this text. Sweeps warn from several threads.
void print_mujoco_warning(const char* text) {
  static std::mutex mutex;
  static std::set<std::string> seen;
  const std::lock_guard<std::mutex> lock(mutex);
  if (seen.insert(text).second) std::fprintf(stderr, "ginga: MuJoCo warning: %s\n", text);
}

// MuJoCo's errors (mju_error: e.g. a scene whose arena is too small for a
// step) must not return to MuJoCo and cannot unwind through its C frames:
// one line naming MuJoCo, the temporaries removed, exit 2 (the input
// cannot run), instead of MuJoCo's exit 1 that reads as a failed check.
[[noreturn]] void exit_on_mujoco_error(const char* text) {
  std::fflush(stdout);  // the progress printed so far
  std::fprintf(stderr, "ginga: error: MuJoCo: %s (%s)\n", text,
               std::strstr(text, "tack") ? "a model of this run needs a larger arena: raise <size nstack> in its MJCF"
                                         : "a model of this run cannot be simulated");
  tga::remove_temporaries_and_exit(kExitUsage);
}

}  // namespace

}  // namespace ginga_cli

int main(int argc, char** argv) {
  using namespace ginga_cli;
  mju_user_warning = print_mujoco_warning;
  mju_user_error = exit_on_mujoco_error;
  tga::remove_temporaries_on_signal();  // no *.ginga-tmp.XXXXXX left by Ctrl-C or a kill
  CLI::App app{"ginga: dance motion capture -> beat-synchronous, physically checked humanoid trajectories"};
  app.require_subcommand(1);
  app.add_flag("-q,--quiet", Progress::quiet(), "No progress bars (for logs)");
  app.fallthrough();  // --quiet after the command too
  Action action;

  auto* version = app.add_subcommand("version", "Print the ginga and MuJoCo versions");
  version->callback([&] {
    action = [] {
      std::printf("ginga %s\nMuJoCo %s (headers %d)\n", GINGA_VERSION, mj_versionString(), mjVERSION_HEADER);
      return kExitOk;
    };
  });
  add_motion_commands(app, action);
  add_tga_commands(app, action);
  add_synth_commands(app, action);
  add_retarget_commands(app, action);
  add_check_command(app, action);
  add_sweep_command(app, action);
  add_export_command(app, action);
  add_view_command(app, action);
  add_render_command(app, action);
  add_demo_command(app, action);
  add_bench_command(app, action);
  add_robot_commands(app, action);
  add_dance_command(app, action);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "ginga: " << e.what() << " (see --help)\n";
    return kExitUsage;
  }
  try {
    return action ? action() : kExitUsage;
  } catch (const tga::InputError& e) {
    std::cerr << "ginga: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const tga::BeatsNotFound& e) {  // the input is fine; the search found nothing
    std::cerr << "ginga: " << e.what() << "\n";
    return kExitCheckFailed;
  } catch (const tga::InternalError& e) {  // an invariant of ginga's own broke: not the input's fault
    std::cerr << "ginga: internal error: " << e.what() << " (please report it with the command line)\n";
    return kExitInternal;
  } catch (const std::exception& e) {
    std::cerr << "ginga: error: " << e.what() << "\n";
    return kExitUsage;
  }
}
