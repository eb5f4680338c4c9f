// The anyrig command line: parsing, progress and printing; the algorithms live in src/.
// Exit codes: 0 done, 1 bad input (a file, a model, a device), 2 bad usage.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bvh.hpp"
#include "clip.hpp"
#include "compute.hpp"
#include "dtw.hpp"
#include "error.hpp"
#include "evaluate.hpp"
#include "fileio.hpp"
#include "generate.hpp"
#include "model.hpp"
#include "synth.hpp"

#ifdef ANYRIG_HAVE_VULKAN
#include "vulkan_compute.hpp"
#endif

using namespace anyrig;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

void progress(const std::string& line) { std::cerr << "anyrig: " << line << "\n" << std::flush; }

void write_json(const std::string& path, const json& j) {
  if (path.empty()) return;
  write_file_atomic(path, j.dump(2) + "\n");
  progress("wrote " + path);
}

std::string fixed(double v, int digits = 4) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

std::string units_guess(double height) {
  if (height >= 1.2 && height <= 2.3) return "metres";
  if (height >= 120 && height <= 230) return "centimetres";
  if (height >= 1200 && height <= 2300) return "millimetres";
  if (height >= 47 && height <= 91) return "inches";
  if (height >= 21 && height <= 41) return "CMU units (1 = 0.0564 m)";
  return "unknown";
}

// Options shared by the commands that train.
struct TrainArgs {
  std::vector<std::string> data;
  double fps = 30.0;
  int frames = 0;
  std::string features = "position,offset,depth,children";
  int k = 0;
  std::string solver = "gd";
  double alpha = 0.01;
  int iters = 1000;
  double ridge = 0.0;
  bool no_heading = false;

  void add(CLI::App* app) {
    app->add_option("--data", data, "BVH files or folders of them")->required()->expected(1, -1);
    app->add_option("--fps", fps, "common frame rate (the paper's 30)");
    app->add_option("--frames", frames, "common length T (default: the shortest training clip)");
    app->add_option("--features", features, "position,offset,depth,children[,curve]");
    app->add_option("--k", k, "clusters (default: the largest joint count)");
    app->add_option("--solver", solver, "gd (gradient descent, the paper's) or exact");
    app->add_option("--alpha", alpha, "gradient descent learning rate");
    app->add_option("--iters", iters, "gradient descent iterations");
    app->add_option("--ridge", ridge, "ridge term of the exact solve");
    app->add_flag("--no-heading", no_heading, "keep each clip's own walking direction");
  }
  TrainOptions options() const {
    TrainOptions o;
    o.clip.fps = fps;
    o.clip.heading = !no_heading;
    o.frames = frames;
    o.features = FeatureSet::parse(features);
    o.kmeans.k = k;
    o.regression.solver = solver;
    o.regression.alpha = alpha;
    o.regression.iterations = iters;
    o.regression.ridge = ridge;
    o.check();
    return o;
  }
};

std::vector<Clip> load(const std::vector<std::string>& data, const ClipOptions& options) {
  std::vector<std::string> paths;
  for (const auto& p : list_bvh_files(data)) paths.push_back(p.string());
  progress("reading " + std::to_string(paths.size()) + " BVH file(s)");
  return load_clips(paths, options, progress);
}

json scores_json(const Scores& s) {
  json d = json::object();
  for (const auto& [depth, g] : s.by_depth)
    d[std::to_string(depth)] = {{"dtw_translation", g.dtw_translation}, {"dtw_rotation", g.dtw_rotation}, {"joints", g.joints}};
  return {{"dtw_translation", s.dtw_translation}, {"dtw_rotation", s.dtw_rotation}, {"joints", s.joints}, {"by_depth", d}};
}

void print_scores(const char* label, const Scores& s) {
  std::printf("  %-14s translation %10.4f   rotation %10.2f deg   (%d joints)\n", label, s.dtw_translation,
              s.dtw_rotation, s.joints);
}

int cmd_info(const std::string& file, const std::string& json_path) {
  const BvhFile b = read_bvh(file);
  const Reference ref = reference_pose(b.skeleton, &b.motion, b.source);
  std::printf("%s\n", file.c_str());
  std::printf("  joints        %d\n", b.skeleton.size());
  std::printf("  channels      %d per frame\n", b.skeleton.channel_count());
  std::printf("  frames        %d\n", b.motion.frames);
  std::printf("  frame rate    %.4g fps (frame time %.7g s)\n", b.motion.fps(), b.motion.frame_time);
  std::printf("  rest height   %.6g (reference: %s)\n", ref.height, ref.source.c_str());
  std::printf("  units guess   %s\n", units_guess(ref.height).c_str());
  std::printf("  %-5s %-32s %-6s %s\n", "depth", "joint", "order", "channels");
  json joints = json::array();
  for (int j = 0; j < b.skeleton.size(); ++j) {
    const Joint& jt = b.skeleton.joints[j];
    std::string ch;
    json chj = json::array();
    for (ChannelType c : jt.channels) {
      ch += std::string(ch.empty() ? "" : " ") + channel_name(c);
      chj.push_back(channel_name(c));
    }
    const int d = b.skeleton.depth(j);
    std::printf("  %-5d %-32s %-6s %s\n", d, (std::string(2 * std::min(d, 12), ' ') + jt.name).c_str(),
                jt.rotation_order().c_str(), ch.c_str());
    joints.push_back({{"name", jt.name}, {"depth", d}, {"rotation_order", jt.rotation_order()}, {"channels", chj},
                      {"children", jt.children.size()}, {"end_site", jt.has_end_site}});
  }
  write_json(json_path, {{"file", file}, {"joints", joints}, {"joint_count", b.skeleton.size()},
                         {"frames", b.motion.frames}, {"fps", b.motion.fps()}, {"rest_height", ref.height},
                         {"reference", ref.source}, {"units_guess", units_guess(ref.height)}});
  return 0;
}

int cmd_synth(const std::string& out, int rigs, std::uint64_t seed, double seconds) {
  SynthParams p;
  p.rigs = rigs;
  p.seed = seed;
  p.seconds = seconds;
  p.check();
  progress("writing " + std::to_string(rigs) + " procedural walk(s), seed " + std::to_string(seed));
  const auto paths = write_synth(out, p);
  std::printf("wrote %zu BVH file(s) to %s\n", paths.size(), out.c_str());
  return 0;
}

int cmd_train(const TrainArgs& a, const std::string& out, const std::string& backend, int device,
              const std::string& json_path) {
  const TrainOptions opt = a.options();
  std::string chosen;
  auto compute = make_compute(backend, device, &chosen);
  progress(chosen);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Clip> clips = load(a.data, opt.clip);
  const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  TrainReport rep;
  const Model model = train_model(clips, opt, *compute, &rep, progress);
  rep.seconds["read"] = read_s;
  save_model(out, model);
  std::printf("trained on %d clips, %d joints: k = %d, T = %d frames, k-means %d iterations%s\n", rep.clips,
              rep.joints, rep.k, rep.frames, rep.kmeans_iterations, rep.kmeans_converged ? "" : " (not converged)");
  std::printf("cost (mean squared residual / 2): gradient descent %s, exact solve %s%s\n",
              std::isnan(rep.gd_cost) ? "diverged" : fixed(rep.gd_cost, 6).c_str(), fixed(rep.exact_cost, 6).c_str(),
              a.ridge > 0 ? (" (ridge " + fixed(a.ridge, 6) + ")").c_str() : "");
  std::printf("solver: %s; backend: %s\n", opt.regression.solver.c_str(), rep.backend.c_str());
  std::printf("model written to %s\n", out.c_str());
  json sec = rep.seconds;
  write_json(json_path, {{"clips", rep.clips}, {"joints", rep.joints}, {"k", rep.k}, {"frames", rep.frames},
                         {"kmeans_iterations", rep.kmeans_iterations}, {"kmeans_converged", rep.kmeans_converged},
                         {"backend", rep.backend}, {"solver", opt.regression.solver},
                         {"gd_cost", std::isnan(rep.gd_cost) ? json(nullptr) : json(rep.gd_cost)},
                         {"exact_cost", rep.exact_cost}, {"seconds", sec}, {"model", out}});
  return 0;
}

int cmd_generate(const std::string& model_path, const std::string& rig_path, const std::string& out, int frames,
                 const std::string& backend, int device, const std::string& json_path) {
  const Model model = load_model(model_path);
  const BvhFile rig = read_bvh(rig_path);
  const Reference ref = reference_pose(rig.skeleton, &rig.motion, rig.source);
  GenerateOptions g;
  g.frames = frames;
  const RowMatrix curves = predict_curves(model, rig.skeleton, ref);
  const Motion motion = curves_to_motion(rig.skeleton, ref, curves, model.frames, model.fps, g);
  write_bvh(out, rig.skeleton, motion);
  std::printf("wrote %s: %d joints, %d frames at %.4g fps\n", out.c_str(), rig.skeleton.size(), motion.frames,
              model.fps);
  json j = {{"output", out}, {"joints", rig.skeleton.size()}, {"frames", motion.frames}, {"fps", model.fps}};
  if (rig.motion.frames >= 2) {
    // The rig came with its own walk (the generator's ground truth, say): score against it.
    ClipOptions co;
    co.fps = model.fps;
    co.heading = model.heading;
    const Clip truth = prepare_clip(rig, co);
    auto compute = make_compute(backend, device);
    const Scores s = score_curves({curves}, {truth}, model.frames, *compute);
    std::printf("DTW error against the rig's own motion (%d frames): translation %.4f (height 1), rotation %.2f deg\n",
                std::min(model.frames, truth.frames), s.dtw_translation, s.dtw_rotation);
    j["dtw_translation"] = s.dtw_translation;
    j["dtw_rotation"] = s.dtw_rotation;
  }
  write_json(json_path, j);
  return 0;
}

int cmd_evaluate(const TrainArgs& a, const std::string& model_path, double split, std::uint64_t seed,
                 const std::string& backend, int device, const std::string& json_path) {
  std::string chosen;
  auto compute = make_compute(backend, device, &chosen);
  progress(chosen);
  if (!model_path.empty()) {
    const Model model = load_model(model_path);
    ClipOptions co;
    co.fps = model.fps;
    co.heading = model.heading;
    const std::vector<Clip> clips = load(a.data, co);
    const Scores s = evaluate_model(model, clips, *compute);
    std::printf("model %s on %zu clip(s), T = %d\n", model_path.c_str(), clips.size(), model.frames);
    print_scores("model", s);
    write_json(json_path, {{"dtw_translation", s.dtw_translation}, {"dtw_rotation", s.dtw_rotation},
                           {"joints", s.joints}, {"by_depth", scores_json(s)["by_depth"]}, {"test_clips", clips.size()},
                           {"model", model_path}});
    return 0;
  }
  const TrainOptions opt = a.options();
  EvaluateOptions e;
  e.split = split;
  e.seed = seed;
  e.check();
  const std::vector<Clip> clips = load(a.data, opt.clip);
  const SplitReport r = evaluate_split(clips, opt, e, *compute, progress);
  std::printf("split by clip: %d train, %d test (seed %llu), T = %d; mean DTW per joint\n", r.train_clips,
              r.test_clips, static_cast<unsigned long long>(seed), r.train.frames);
  print_scores("method", r.method);
  print_scores("all points", r.all_points);
  print_scores("nearest joint", r.nearest_joint);
  std::printf("  by depth (method):\n");
  for (const auto& [d, g] : r.method.by_depth)
    std::printf("    depth %2d: translation %8.4f   rotation %9.2f deg   (%d joints)\n", d, g.dtw_translation,
                g.dtw_rotation, g.joints);
  json j = scores_json(r.method);
  j["baselines"] = {{"all_points", scores_json(r.all_points)}, {"nearest_joint", scores_json(r.nearest_joint)}};
  j["train_clips"] = r.train_clips;
  j["test_clips"] = r.test_clips;
  j["test_sources"] = r.test_sources;
  j["frames"] = r.train.frames;
  j["backend"] = compute->name();
  write_json(json_path, j);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"anyrig: learn walk cycles from mocap on many skeletons, generate them for any rig"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "anyrig 0.1.0");
  std::string backend = "auto";
  int device = -1;
  auto add_backend = [&](CLI::App* c) {
    c->add_option("--backend", backend, "cpu, vulkan or auto (Vulkan where a device answers)")
        ->check(CLI::IsMember({"cpu", "vulkan", "auto"}));
    c->add_option("--device", device, "Vulkan device index (see anyrig devices)");
  };
  std::string json_path;

  std::string info_file;
  auto* info = app.add_subcommand("info", "describe a BVH file: joints, channels, frames, rate, height, units");
  info->add_option("file", info_file, "BVH file")->required();
  info->add_option("--json", json_path, "write the description as JSON");

  std::string synth_out;
  int synth_rigs = 40;
  std::uint64_t synth_seed = 1;
  double synth_seconds = 4.0;
  auto* synth = app.add_subcommand("synth", "write procedural walk clips on varied humanoid rigs");
  synth->add_option("--out", synth_out, "output folder")->required();
  synth->add_option("--rigs", synth_rigs, "number of clips");
  synth->add_option("--seed", synth_seed, "seed (same seed, same bytes)");
  synth->add_option("--seconds", synth_seconds, "length of each walk");

  TrainArgs train_args;
  std::string model_out;
  auto* train = app.add_subcommand("train", "train a model (k-means + regression per cluster)");
  train_args.add(train);
  train->add_option("-o,--out", model_out, "model file to write")->required();
  train->add_option("--json", json_path, "write the training summary as JSON");
  add_backend(train);

  std::string gen_model, gen_rig, gen_out;
  int gen_frames = 0;
  auto* gen = app.add_subcommand("generate", "generate a walk for a rig");
  gen->add_option("--model", gen_model, "model file")->required();
  gen->add_option("--rig", gen_rig, "BVH file of the rig (its motion, if any, is used only to score)")->required();
  gen->add_option("-o,--out", gen_out, "BVH file to write")->required();
  gen->add_option("--frames", gen_frames, "frames to write (default: the model's T)");
  gen->add_option("--json", json_path, "write a summary as JSON");
  add_backend(gen);

  TrainArgs eval_args;
  std::string eval_model;
  double eval_split = 0.8;
  std::uint64_t eval_seed = 1;
  auto* eval = app.add_subcommand("evaluate", "split by clip, train, score held-out clips against baselines");
  eval_args.add(eval);
  eval->add_option("--model", eval_model, "score this model on every clip given instead of splitting");
  eval->add_option("--split", eval_split, "share of clips for training");
  eval->add_option("--seed", eval_seed, "seed of the split");
  eval->add_option("--json", json_path, "write the scores as JSON");
  add_backend(eval);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (*info) return cmd_info(info_file, json_path);
    if (*synth) return cmd_synth(synth_out, synth_rigs, synth_seed, synth_seconds);
    if (*train) return cmd_train(train_args, model_out, backend, device, json_path);
    if (*gen) return cmd_generate(gen_model, gen_rig, gen_out, gen_frames, backend, device, json_path);
    if (*eval) return cmd_evaluate(eval_args, eval_model, eval_split, eval_seed, backend, device, json_path);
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
