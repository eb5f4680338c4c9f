// Shared pieces of the command line: each command lives in its own tools/cmd_*.cpp and adds
// itself to the app through a registration function listed here.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/fileio.hpp"
#include "motion/clip.hpp"
#include "learning/model.hpp"
#include "learning/train.hpp"

namespace anyrig::cli {

using json = nlohmann::json;

/// Options every computing command shares.
struct Globals {
  std::string backend = "auto";
  int device = -1;
  std::string json_path;
};

/// A registered subcommand and what runs it.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// Checks of option values with one-line messages: a number above `lo` (or at least `lo`), and
/// at most `hi`.
CLI::Validator above(double lo, double hi = 1e300);
CLI::Validator at_least(double lo, double hi = 1e300);

/// A progress line on stderr ("anyrig: ...").
void progress(const std::string& line);
/// Writes `j` to `path` atomically (nothing when path is empty) and says so; with `outputs`,
/// stages it there instead (one of its paths), to be committed with the others.
void write_json(const std::string& path, const json& j, OutputSet* outputs = nullptr);
/// Adds --backend and --device to a subcommand.
void add_backend(CLI::App* app, Globals& g);
/// Reads and prepares the clips named by files or folders. `skip_bad`: files that cannot be
/// used are left out (one line each on stderr), their count in `skipped`; none left is an error.
std::vector<Clip> load(const std::vector<std::string>& data, const ClipOptions& options, bool skip_bad = false,
                       int* skipped = nullptr);
/// The body map overrides of `--map FILE` (none for an empty path); InputError naming the file.
std::shared_ptr<const RoleOverrides> read_map(const std::string& path);
/// The files the clips came from, in order.
std::vector<std::string> sources(const std::vector<Clip>& clips);

/// The options of the commands that train (train, evaluate): what the command line says,
/// turned into TrainOptions by options(). Values of 0 (or "auto") mean "not given": the
/// method's default.
struct TrainArgs {
  std::vector<std::string> data;
  double fps = 30.0;
  int frames = 0;
  std::string features = "auto";  ///< auto: the paper's four for --paper, position,offset for the walk method
  int k = 0;
  std::string solver = "auto";  ///< auto: gd for --paper, exact (or chosen by cross-validation) for the walk method
  double alpha = 0.01;
  int iters = 1000;
  double ridge = -1;            ///< < 0: 0 for --paper, chosen by cross-validation for the walk method
  bool no_heading = false;
  bool paper = false;           ///< the paper's method (first T frames, rotations regressed)
  int gait_cycles = 0;  ///< > 0: frames per walking cycle; with --paper, train the paper's method on cycles
  std::string align = "none";  ///< --paper: "xcorr" aligns each clip's T frames to the first clip's by cross-correlation
  bool turns = false;   ///< cycles may turn (the default keeps straight walking only)
  bool skip_bad = false;  ///< --skip-bad: leave out the files that cannot be used
  std::string map;        ///< --map: a body map (docs/BODYMAP.md) for every rig read

  void add(CLI::App* app, bool data_required = true);
  TrainOptions options() const;  ///< throws std::invalid_argument
  /// Whether the solver and ridge are left to cross-validation (the walk method, neither given).
  bool select() const { return !paper && ridge < 0 && solver == "auto"; }
};

// The commands, in the order `anyrig --help` lists them.
std::vector<Command> add_core_commands(CLI::App& app, Globals& g);  // info synth train generate evaluate
std::vector<Command> add_reproduce_command(CLI::App& app, Globals& g);  // reproduce
std::vector<Command> add_bench_commands(CLI::App& app, Globals& g);  // devices bench
std::vector<Command> add_preview_command(CLI::App& app, Globals& g);  // preview

}  // namespace anyrig::cli
