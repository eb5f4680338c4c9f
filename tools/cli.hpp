// Shared pieces of the command line: each command lives in its own tools/cmd_*.cpp and adds
// itself to the app through a registration function listed here.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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

/// A progress line on stderr ("anyrig: ...").
void progress(const std::string& line);
/// Writes `j` to `path` atomically (nothing when path is empty) and says so.
void write_json(const std::string& path, const json& j);
/// Adds --backend and --device to a subcommand.
void add_backend(CLI::App* app, Globals& g);
/// Reads and prepares the clips named by files or folders.
std::vector<Clip> load(const std::vector<std::string>& data, const ClipOptions& options);

/// The options of the commands that train (train, evaluate, reproduce).
struct TrainArgs {
  std::vector<std::string> data;
  double fps = 30.0;
  int frames = 0;
  std::string features = "auto";  ///< auto: the paper's four for --paper, position,offset for the walk method
  int k = 0;
  std::string solver = "auto";  ///< auto: gd for --paper, exact for the walk method
  double alpha = 0.01;
  int iters = 1000;
  double ridge = -1;            ///< < 0: 0 for --paper, chosen by cross-validation for the walk method
  bool no_heading = false;
  bool paper = false;           ///< the paper's method (first T frames, rotations regressed)
  int gait_cycles = 0;  ///< > 0: train on straight walking cycles time-normalised to this many frames
  std::string align = "none";  ///< --paper: "xcorr" aligns each clip's T frames to the first clip's by cross-correlation
  bool turns = false;   ///< cycles may turn (the default keeps straight walking only)
  /// T for --align xcorr: --frames, else the shortest clip less 1.2 s (room for a lag of a cycle).
  int xcorr_frames(const std::vector<Clip>& clips) const;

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
