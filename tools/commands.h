// The ginga subcommands: each registers its options on the app and runs
// through the libraries. Exit codes: 0 ok, 1 a check failed, 2 usage or
// input error.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace ginga_cli {

inline constexpr int kExitOk = 0, kExitCheckFailed = 1, kExitUsage = 2;

// The selected subcommand's action; returns the exit code.
using Action = std::function<int()>;

void add_motion_commands(CLI::App& app, Action& action);  // info, convert, reference, demo
void add_bench_command(CLI::App& app, Action& action);    // bench io

}  // namespace ginga_cli
