#include "cli.hpp"

#include <cmath>
#include <iostream>
#include <sstream>

#include "core/error.hpp"
#include "core/fileio.hpp"
#include "rig/gltf.hpp"

namespace anyrig::cli {

void progress(const std::string& line) { std::cerr << "anyrig: " << line << "\n" << std::flush; }

void write_json(const std::string& path, const json& j, OutputSet* outputs) {
  if (path.empty()) return;
  // bytes that are not UTF-8 (a file or joint name) become U+FFFD (docs/LIMITS.md)
  const std::string text = j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
  if (outputs) outputs->stage(path, text);
  else write_file_atomic(path, text);
  progress("wrote " + path);
}

namespace {

CLI::Validator bounded(double lo, bool open, double hi) {
  std::ostringstream desc;
  desc << (open ? "> " : ">= ") << lo;
  if (hi < 1e300) desc << ", <= " << hi;
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0;
        std::istringstream in(text);
        in >> v;
        const bool number = in && (in >> std::ws).eof() && std::isfinite(v);
        if (!number || (open ? !(v > lo) : !(v >= lo)) || v > hi) {
          std::ostringstream m;
          m << "'" << text << "' must be a number " << (open ? "above " : "of at least ") << lo;
          if (hi < 1e300) m << " and at most " << hi;
          return m.str();
        }
        return "";
      },
      desc.str());
}

}  // namespace

CLI::Validator above(double lo, double hi) { return bounded(lo, true, hi); }
CLI::Validator at_least(double lo, double hi) { return bounded(lo, false, hi); }

void add_backend(CLI::App* app, Globals& g) {
  app->add_option("--backend", g.backend,
                  "cpu (the reference), cpu-fast (SIMD), vulkan, or auto (a hardware GPU through Vulkan where "
                  "there is one, else cpu)")
      ->check(CLI::IsMember({"cpu", "cpu-fast", "vulkan", "auto"}));
  app->add_option("--device", g.device, "Vulkan device index (see anyrig devices); -1: the best one")
      ->check(at_least(-1, 1 << 20));
}

std::vector<Clip> load(const std::vector<std::string>& data, const ClipOptions& options, bool skip_bad, int* skipped) {
  std::vector<std::string> paths;
  bool gltf = false;  // glTF clips (their first animation) beside the BVH files
  for (const auto& p : list_files(data, {".bvh", ".gltf", ".glb"})) {
    paths.push_back(p.string());
    gltf = gltf || is_gltf_path(p);
  }
  progress("reading " + std::to_string(paths.size()) + (gltf ? " BVH and glTF file(s)" : " BVH file(s)"));
  LoadedClips r = load_clips(paths, options, skip_bad ? BadFiles::skip : BadFiles::stop, progress);
  if (skipped) *skipped = static_cast<int>(r.skipped.size());
  if (r.clips.empty()) throw InputError("no file could be used: " + std::to_string(r.skipped.size()) + " skipped");
  return std::move(r.clips);
}

std::vector<std::string> sources(const std::vector<Clip>& clips) {
  std::vector<std::string> out;
  for (const Clip& c : clips) out.push_back(c.source);
  return out;
}

void TrainArgs::add(CLI::App* app, bool data_required) {
  auto* d = app->add_option("--data", data, "BVH files or folders of them")->expected(1, -1);
  if (data_required) d->required();
  app->add_option("--fps", fps, "common frame rate (the paper's 30)")->check(at_least(1, 1000));
  app->add_option("--frames", frames,
                  "common length T (default: 60 frames a gait cycle; with --paper the shortest training clip)")
      ->check(at_least(2, 100000))
      ->default_str("");
  app->add_option("--features", features,
                  "position,offset,depth,children[,curve] (default: all four with --paper, else position,offset)");
  app->add_option("--k", k, "clusters (default: the largest joint count)")->check(at_least(1))->default_str("");
  app->add_option("--solver", solver, "gd (gradient descent, the paper's), exact, or auto (gd with --paper, else exact)")
      ->check(CLI::IsMember({"auto", "gd", "exact"}));
  app->add_option("--alpha", alpha, "gradient descent learning rate")->check(above(0));
  app->add_option("--iters", iters, "gradient descent iterations")->check(at_least(1, 100000000));
  app->add_option("--ridge", ridge, "ridge term of the exact solve (default: 0 with --paper, else chosen by cross-validation)")
      ->check(at_least(0))
      ->default_str("");
  app->add_flag("--paper", paper,
                "the paper's method: the first T frames of each clip, rotations regressed (default: gait cycles, "
                "canonical reference, positions solved on the rig)");
  app->add_flag("--no-heading", no_heading, "keep each clip's own walking direction");
  app->add_option("--align", align,
                  "with --paper: xcorr cuts each clip's T frames where its stride best matches the first clip's "
                  "(cross-correlation, the paper's future-work idea)")
      ->check(CLI::IsMember({"none", "xcorr"}));
  app->add_flag("--turns", turns, "keep walking cycles that turn (default: straight walking only)");
  app->add_flag("--skip-bad", skip_bad,
                "leave out the files that cannot be read or used, one line each on stderr (default: stop at the first)");
  app->add_option("--map", map, "a body map (JSON, docs/BODYMAP.md) setting joints' roles by name, for every rig read");
  app->add_option("--gait-cycles", gait_cycles,
                  "frames per time-normalised walking cycle (default 60); with --paper, train the paper's method on cycles")
      ->check(at_least(2, 100000))
      ->default_str("");
}

TrainOptions TrainArgs::options() const {
  TrainOptions o = default_train_options(paper ? Method::paper : Method::walk);
  o.clip.fps = fps;
  o.clip.heading = !no_heading;
  o.frames = frames;
  if (features != "auto") o.features = FeatureSet::parse(features);
  o.kmeans.k = k;
  if (solver != "auto") o.regression.solver = parse_solver(solver);
  o.regression.alpha = alpha;
  o.regression.iterations = iters;
  if (ridge >= 0) o.regression.ridge = ridge;  // else the method's; select() may choose another
  if (gait_cycles > 0) {
    if (frames > 0 && frames != gait_cycles) throw UsageError("--frames and --gait-cycles name two lengths: give one");
    o.frames = gait_cycles;
  }
  if (align != "none" && !paper) throw UsageError("--align is for --paper (the walk method aligns gait cycles)");
  if (align != "none" && gait_cycles > 0) throw UsageError("--align and --gait-cycles are two ways to align: choose one");
  if (paper && align == "xcorr") o.alignment = Alignment::xcorr;
  if (paper && gait_cycles > 0) o.alignment = Alignment::cycles;
  if (turns) o.gait.max_turn_degrees = 180;
  o.clip.body_map = read_map(map);
  o.check();
  return o;
}

std::shared_ptr<const RoleOverrides> read_map(const std::string& path) {
  if (path.empty()) return nullptr;
  return std::make_shared<const RoleOverrides>(read_role_overrides(path));
}

}  // namespace anyrig::cli
