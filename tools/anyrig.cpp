// The anyrig command line: parsing, progress and printing; the algorithms live in src/.
// Each command is in its own tools/cmd_*.cpp. Exit codes: 0 done, 1 bad input (a file, a
// model, a device), 2 bad usage.
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "core/error.hpp"

using namespace anyrig;

namespace {

// Levenshtein distance, for suggesting the command a user mistyped.
std::size_t distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// "unknown command 'infoo' (did you mean 'info'?); the commands: info, synth, ...", or "" when
// the first argument is an option or a command.
std::string unknown_command(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return "";
  const std::string word = argv[1];
  std::string names, nearest;
  std::size_t best = 3;  // suggest only near misses
  for (const CLI::App* sub : app.get_subcommands({})) {
    if (sub->get_name() == word) return "";
    names += (names.empty() ? "" : ", ") + sub->get_name();
    if (const std::size_t d = distance(word, sub->get_name()); d < best) best = d, nearest = sub->get_name();
  }
  return "unknown command '" + word + "'" + (nearest.empty() ? "" : " (did you mean '" + nearest + "'?)") +
         "; the commands: " + names + " (anyrig --help)";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"anyrig: learn walk cycles from mocap on many skeletons, generate them for any rig"};
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();  // --help shows every default
  app.set_version_flag("--version", "anyrig 0.1.0");
  cli::Globals globals;
  std::vector<cli::Command> commands = cli::add_core_commands(app, globals);
  for (auto& c : cli::add_reproduce_command(app, globals)) commands.push_back(c);
  for (auto& c : cli::add_bench_commands(app, globals)) commands.push_back(c);
  for (auto& c : cli::add_preview_command(app, globals)) commands.push_back(c);
  if (const std::string e = unknown_command(app, argc, argv); !e.empty()) {
    std::cerr << "anyrig: " << e << "\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "anyrig: " << e.what() << " (see anyrig " << (argc > 1 ? argv[1] : "") << " --help)\n";
    return 2;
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
