// The ginga subcommands: each registers its options on the app and runs
// through the libraries. Exit codes: 0 ok, 1 a check failed, 2 usage or
// input error.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

#include "tga/tga.h"

namespace ginga_cli {

inline constexpr int kExitOk = 0, kExitCheckFailed = 1, kExitUsage = 2;

// The selected subcommand's action; returns the exit code.
using Action = std::function<int()>;

void add_motion_commands(CLI::App& app, Action& action);  // info, convert, reference
void add_tga_commands(CLI::App& app, Action& action);     // beats, analyze
void add_demo_command(CLI::App& app, Action& action);     // demo
void add_bench_command(CLI::App& app, Action& action);    // bench io, bench analysis

// Reports shared by several commands.
void print_import_summary(const tga::ImportedMotion& m, bool show_map);
void print_model_summary(const tga::TgaModel& model);

}  // namespace ginga_cli
