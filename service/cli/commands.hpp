#pragma once
// Sub-commands of the `pose` executable. Each registers itself on the CLI11 app and returns
// the process exit code when run.
#include <CLI/CLI.hpp>

#include <functional>

namespace pose::cli {

/// A registered sub-command: call it after parsing when it was chosen.
using CommandRunner = std::function<int()>;

/// `pose demo`: engine demo in the built-in room (scans → map → statistics, PLY).
CommandRunner addDemoCommand(CLI::App& app);

/// `pose tsp FILE`: TSPLIB instance → tour solver → length (or one JSON line).
CommandRunner addTspCommand(CLI::App& app);

}  // namespace pose::cli
