#include "cli.hpp"

#include <cmath>
#include <iostream>

#include "core/error.hpp"
#include "core/fileio.hpp"
#include "rig/gltf.hpp"

namespace anyrig::cli {

void progress(const std::string& line) { std::cerr << "anyrig: " << line << "\n" << std::flush; }

void write_json(const std::string& path, const json& j) {
  if (path.empty()) return;
  write_file_atomic(path, j.dump(2) + "\n");
  progress("wrote " + path);
}

void add_backend(CLI::App* app, Globals& g) {
  app->add_option("--backend", g.backend, "cpu, vulkan or auto (Vulkan where a device answers)")
      ->check(CLI::IsMember({"cpu", "vulkan", "auto"}));
  app->add_option("--device", g.device, "Vulkan device index (see anyrig devices)");
}

std::vector<Clip> load(const std::vector<std::string>& data, const ClipOptions& options) {
  std::vector<std::string> paths;
  bool gltf = false;  // glTF clips (their first animation) beside the BVH files
  for (const auto& p : list_files(data, {".bvh", ".gltf", ".glb"})) {
    paths.push_back(p.string());
    gltf = gltf || is_gltf_path(p);
  }
  progress("reading " + std::to_string(paths.size()) + (gltf ? " BVH and glTF file(s)" : " BVH file(s)"));
  return load_clips(paths, options, progress);
}

void TrainArgs::add(CLI::App* app, bool data_required) {
  auto* d = app->add_option("--data", data, "BVH files or folders of them")->expected(1, -1);
  if (data_required) d->required();
  app->add_option("--fps", fps, "common frame rate (the paper's 30)");
  app->add_option("--frames", frames, "common length T (default: the shortest training clip)");
  app->add_option("--features", features,
                  "position,offset,depth,children[,curve] (default: all four with --paper, else position,offset)");
  app->add_option("--k", k, "clusters (default: the largest joint count)");
  app->add_option("--solver", solver, "gd (gradient descent, the paper's), exact, or auto (gd with --paper, else exact)");
  app->add_option("--alpha", alpha, "gradient descent learning rate");
  app->add_option("--iters", iters, "gradient descent iterations");
  app->add_option("--ridge", ridge, "ridge term of the exact solve (default: 0 with --paper, else chosen by cross-validation)");
  app->add_flag("--paper", paper,
                "the paper's method: the first T frames of each clip, rotations regressed (default: gait cycles, "
                "canonical reference, positions solved on the rig)");
  app->add_flag("--no-heading", no_heading, "keep each clip's own walking direction");
  app->add_option("--align", align,
                  "with --paper: xcorr cuts each clip's T frames where its stride best matches the first clip's "
                  "(cross-correlation, the paper's future-work idea)")
      ->check(CLI::IsMember({"none", "xcorr"}));
  app->add_flag("--turns", turns, "keep walking cycles that turn (default: straight walking only)");
  app->add_option("--gait-cycles", gait_cycles,
                  "frames per time-normalised walking cycle (default 60); with --paper, train the paper's method on cycles");
}

TrainOptions TrainArgs::options() const {
  TrainOptions o = default_train_options(paper ? Method::paper : Method::walk);
  o.clip.fps = fps;
  o.clip.heading = !no_heading;
  o.frames = frames;
  if (features != "auto") o.features = FeatureSet::parse(features);
  o.kmeans.k = k;
  if (solver != "auto") o.regression.solver = solver;
  o.regression.alpha = alpha;
  o.regression.iterations = iters;
  if (ridge >= 0) o.regression.ridge = ridge;  // else the method's; select() may choose another
  if (gait_cycles < 0 || gait_cycles == 1) throw std::invalid_argument("--gait-cycles needs at least 2 frames");
  if (gait_cycles > 0) o.frames = gait_cycles;
  if (align != "none" && !paper) throw std::invalid_argument("--align is for --paper (the walk method aligns gait cycles)");
  if (align != "none" && gait_cycles > 0) throw std::invalid_argument("--align and --gait-cycles are two ways to align: choose one");
  if (turns) o.gait.max_turn_degrees = 180;
  o.check();
  return o;
}

int TrainArgs::xcorr_frames(const std::vector<Clip>& clips) const {
  if (frames > 0) return frames;
  int shortest = 1 << 30;
  for (const Clip& c : clips) shortest = std::min(shortest, c.frames);
  const int T = shortest - static_cast<int>(std::lround(1.2 * fps));
  if (T < 2) throw InputError("--align xcorr: the shortest clip (" + std::to_string(shortest) + " frames) leaves no room for a lag; give --frames");
  return T;
}

}  // namespace anyrig::cli
