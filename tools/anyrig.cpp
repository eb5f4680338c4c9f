// The anyrig command line: parsing, progress and printing; the algorithms live in src/.
// Each command is in its own tools/cmd_*.cpp. Exit codes: 0 done, 1 bad input (a file, a
// model, a device), 2 bad usage.
#include <iostream>

#include "cli.hpp"
#include "core/error.hpp"

using namespace anyrig;

int main(int argc, char** argv) {
  CLI::App app{"anyrig: learn walk cycles from mocap on many skeletons, generate them for any rig"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "anyrig 0.1.0");
  cli::Globals globals;
  std::vector<cli::Command> commands = cli::add_core_commands(app, globals);
  for (auto& c : cli::add_reproduce_command(app, globals)) commands.push_back(c);
  for (auto& c : cli::add_bench_commands(app, globals)) commands.push_back(c);
  for (auto& c : cli::add_preview_command(app, globals)) commands.push_back(c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    for (const auto& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const InputError& e) {
    std::cerr << "anyrig: " << e.what() << "\n";
    return 1;
  } catch (const BackendError& e) {
    std::cerr << "anyrig: " << e.what() << "\n";
    return 1;
  } catch (const UsageError& e) {
    std::cerr << "anyrig: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "anyrig: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "anyrig: internal error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
