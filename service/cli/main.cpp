// `pose`: the POSE engine's command line.
#include <cstdio>
#include <exception>
#include <memory>

#include "cli/commands.hpp"
#include "pose/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"POSE: pose-aware semantic exploration engine"};
  app.require_subcommand(1);
  const pose::cli::CommandRunner demo = pose::cli::addDemoCommand(app);
  const pose::cli::CommandRunner tsp = pose::cli::addTspCommand(app);
  const pose::cli::CommandRunner sim = pose::cli::addSimCommand(app);
  const pose::cli::CommandRunner room_demo = pose::cli::addRoomDemoCommand(app);
  const pose::cli::CommandRunner bench = pose::cli::addBenchCommand(app);
  const pose::cli::CommandRunner serve = pose::cli::addServeCommand(app);
  const pose::cli::CommandRunner robot = pose::cli::addRobotCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (app.got_subcommand("demo")) return demo();
    if (app.got_subcommand("tsp")) return tsp();
    if (app.got_subcommand("sim")) return sim();
    if (app.got_subcommand("room-demo")) return room_demo();
    if (app.got_subcommand("bench")) return bench();
    if (app.got_subcommand("serve")) return serve();
    if (app.got_subcommand("robot")) return robot();
  } catch (const pose::Error& e) {
    std::fprintf(stderr, "pose: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pose: unexpected error: %s\n", e.what());
    return 1;
  }
  return 0;
}
