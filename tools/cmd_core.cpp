// The core commands: info, synth, train, generate, evaluate.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "rig/bvh.hpp"
#include "cli.hpp"
#include "report_json.hpp"
#include "compute/compute.hpp"
#include "evaluation/dtw.hpp"
#include "core/error.hpp"
#include "evaluation/evaluate.hpp"
#include "evaluation/evaluate_walk.hpp"
#include "core/fileio.hpp"
#include "motion/gait.hpp"
#include "generation/generate.hpp"
#include "evaluation/plot.hpp"
#include "learning/select.hpp"
#include "synthesis/synth.hpp"
#include "preview.hpp"
#include "walk_files.hpp"

namespace anyrig::cli {

namespace {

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

void print_scores(const char* label, const Scores& s) {
  std::printf("  %-14s translation %10.4f   rotation %10.2f deg   (%d joints)\n", label, s.dtw_translation,
              s.dtw_rotation, s.joints);
}

int cmd_info(const std::string& file, const std::string& json_path) {
  const BvhFile b = read_rig_file(file);
  const Reference ref = make_rig(b.skeleton, &b.motion, b.source).reference;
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
  std::vector<Clip> clips = load(a.data, opt.clip);
  double seconds_select = 0;
  if (a.paper && a.align == "xcorr") {
    const int T = a.xcorr_frames(clips);
    clips = xcorr_aligned(clips, clips.front(), T);
    progress("aligned " + std::to_string(clips.size()) + " clips to " + clips.front().source +
             " by cross-correlation, " + std::to_string(T) + " frames each");
  }
  if (a.paper && a.gait_cycles > 0) {
    std::vector<std::string> skipped;
    const std::size_t files = clips.size();
    clips = walking_cycles(clips, a.gait_cycles, GaitOptions{}, &skipped);
    progress(std::to_string(clips.size()) + " straight walking cycles from " + std::to_string(files - skipped.size()) +
             " of " + std::to_string(files) + " clips, " + std::to_string(a.gait_cycles) + " frames each");
    if (clips.empty()) throw InputError("train: no straight walking cycle found in any clip");
  }
  const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  TrainOptions chosen_opt = opt;
  json selection = nullptr;
  if (a.select()) {
    const auto t1 = std::chrono::steady_clock::now();
    if (clips.size() >= 2) {
      Selection sel;
      chosen_opt = select_solver(clips, opt, SelectionOptions{}, *compute, &sel, progress);
      selection = {{"ridges", sel.ridges}, {"cv_error", sel.cv_error},
                   {"gd_error", std::isfinite(sel.gd_error) ? json(sel.gd_error) : json(nullptr)},
                   {"solver", sel.solver}, {"ridge", sel.ridge}, {"folds", sel.folds}, {"split", sel.split}};
    } else {
      progress("one clip: no cross-validation; exact solve with ridge " + fixed(kWalkRidge, 3));
    }
    seconds_select = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  }
  TrainReport rep;
  const Model model = train_model(clips, chosen_opt, *compute, &rep, progress);
  rep.seconds["read"] = read_s;
  if (a.select()) rep.seconds["select"] = seconds_select;
  save_model(out, model);
  std::printf("trained on %d clips, %d joints: k = %d, T = %d frames, k-means %d iterations%s\n", rep.clips,
              rep.joints, rep.k, rep.frames, rep.kmeans_iterations, rep.kmeans_converged ? "" : " (not converged)");
  std::printf("cost (mean squared residual / 2): gradient descent %s, exact solve %s%s\n",
              std::isnan(rep.gd_cost) ? "diverged" : fixed(rep.gd_cost, 6).c_str(), fixed(rep.exact_cost, 6).c_str(),
              chosen_opt.regression.ridge > 0 ? (" (ridge " + fixed(chosen_opt.regression.ridge, 6) + ")").c_str() : "");
  std::printf("method: %s; solver: %s%s; backend: %s\n", method_name(model.method),
              chosen_opt.regression.solver.c_str(), a.select() ? " (chosen by cross-validation)" : "",
              rep.backend.c_str());
  if (model.method == Method::walk)
    std::printf("walk: %d gait cycles, mean cycle %.3f s\n", model.train_cycles, model.cycle_seconds);
  std::printf("model written to %s\n", out.c_str());
  json sec = rep.seconds;
  write_json(json_path, {{"clips", rep.clips}, {"joints", rep.joints}, {"k", rep.k}, {"frames", rep.frames},
                         {"kmeans_iterations", rep.kmeans_iterations}, {"kmeans_converged", rep.kmeans_converged},
                         {"backend", rep.backend}, {"solver", chosen_opt.regression.solver},
                         {"ridge", chosen_opt.regression.ridge}, {"selection", selection},
                         {"method", method_name(model.method)}, {"cycles", model.train_cycles},
                         {"cycle_seconds", model.cycle_seconds},
                         {"gd_cost", std::isnan(rep.gd_cost) ? json(nullptr) : json(rep.gd_cost)},
                         {"exact_cost", rep.exact_cost}, {"seconds", sec}, {"model", out}});
  return 0;
}

struct GenerateArgs {
  std::string model, rig, out, plots;
  int frames = 0, cycles = 1;
  bool in_place = false, no_plant = false;
  int fps = 0;                  ///< the written walk's rate; 0: the model's
  std::string preview, out_dir;  ///< a preview page of the walk; the folder of walks for --rig DIR
};

void print_quality(const char* label, const WalkQuality& q) {
  std::printf("  %-22s pose error %6.2f cm   stride ratio %5.2f   foot skate %6.2f cm/s   penetration %5.2f cm\n", label,
              q.pose_error_cm, q.stride_ratio, q.foot_skate_cm_per_s, q.penetration_cm);
}

json quality_json(const WalkQuality& q) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"pose_error_cm", num(q.pose_error_cm)}, {"stride_ratio", num(q.stride_ratio)},
          {"foot_skate_cm_per_s", num(q.foot_skate_cm_per_s)}, {"penetration_cm", num(q.penetration_cm)}};
}

// A clip's positions time-normalised to `T` frames (phase t/T) in the joints x 6T layout of the
// figures (translation only).
RowMatrix phase_curves(const Clip& c, int T) {
  const int n = c.rig.size();
  RowMatrix m = RowMatrix::Zero(n, kChannels * T);
  for (int t = 0; t < T; ++t) {
    const double s = static_cast<double>(t) * c.frames / T;
    const int i0 = std::min(static_cast<int>(s), c.frames - 1), i1 = std::min(i0 + 1, c.frames - 1);
    const double u = s - i0;
    for (int j = 0; j < n; ++j) {
      const Vec3 p = (1 - u) * c.pos(i0, j) + u * c.pos(i1, j);
      for (int a = 0; a < 3; ++a) m(j, target_index(a, t, T)) = p[a];
    }
  }
  return m;
}

// The lowest point of each foot (leg tip or its parent) over a clip, in cm for a 170 cm body.
std::vector<std::vector<double>> foot_heights(const Clip& c, int first, int count) {
  const RigLayout& L = c.rig.layout;
  std::vector<std::vector<double>> h(2);
  for (int l = 0; l < 2 && l < static_cast<int>(L.leg_tips.size()); ++l) {
    const int tip = L.leg_tips[l];
    for (int f = first; f < std::min(c.frames, first + count); ++f)
      h[l].push_back(170.0 * c.pos(f, lowest_foot_joint(c, tip, f)).y());
  }
  return h;
}

// Side-view strip of one generated and one real cycle, and foot height over two cycles.
void write_walk_figures(const std::string& dir, const std::string& stem, const Rig& rig, const Clip& truth,
                        const std::vector<GaitCycle>& cycles, const Clip& generated_one, const Clip& generated_two,
                        const std::string& subtitle) {
  std::filesystem::create_directories(dir);
  const Clip real = cycle_clip(truth, cycles.front(), cycles.front().end - cycles.front().start, 0);
  PoseFigure pf;
  pf.title = "generated and real walk, one gait cycle, side view: " + stem;
  pf.subtitle = subtitle;
  for (const Joint& j : rig.skeleton.joints) pf.parents.push_back(j.parent);
  pf.frames = 30;
  pf.truth = phase_curves(real, pf.frames);
  pf.predicted = phase_curves(generated_one, pf.frames);
  pf.show = {0, 6, 12, 18, 24};
  pf.centre = rig.layout.hub;
  pf.fps = pf.frames / (real.frames / truth.fps);
  const std::string strip = dir + "/" + stem + "_strip.png";
  write_pose_figure(strip, pf);
  SeriesFigure sf;
  sf.title = "foot height over time: " + stem;
  sf.subtitle = subtitle + "; solid: generated (feet planted), dashed: the real walk";
  sf.xlabel = "time (s)";
  sf.ylabel = "lowest point of the foot (cm, 170 cm body)";
  const auto gen = foot_heights(generated_two, 0, generated_two.frames);
  const auto tru = foot_heights(truth, cycles.front().start, generated_two.frames);
  const char* side[] = {"left", "right"};
  for (int l = 0; l < 2; ++l) {
    SeriesFigure::Series g{std::string("generated, ") + side[l] + " foot", {}, gen[l], l, false};
    for (std::size_t i = 0; i < gen[l].size(); ++i) g.x.push_back(i / generated_two.fps);
    SeriesFigure::Series t{std::string("real, ") + side[l] + " foot", {}, tru[l], l, true};
    for (std::size_t i = 0; i < tru[l].size(); ++i) t.x.push_back(i / truth.fps);
    sf.series.push_back(std::move(g));
    sf.series.push_back(std::move(t));
  }
  const std::string feet = dir + "/" + stem + "_feet.png";
  write_series_figure(feet, sf);
  progress("wrote " + strip + " and " + feet);
}

int cmd_generate(const GenerateArgs& a, const std::string& backend, int device, const std::string& json_path) {
  const Model model = load_model(a.model);
  const RigInput input = read_rig_input(a.rig);
  const BvhFile& rig = input.file;
  const Rig target = make_rig(rig.skeleton, &rig.motion, rig.source, model.reference);
  if (model.method == Method::walk) {
    WalkOptions w;
    w.cycles = a.cycles;
    w.in_place = a.in_place;
    w.plant_feet = !a.no_plant;
    w.fps = a.fps > 0 ? a.fps : model.fps;
    w.cycle_seconds = model.cycle_seconds;
    w.check();
    const int per = w.cycle_frames();
    const int cycles = w.cycles;
    // Exactly --frames frames (else whole cycles), and a glTF walk one more: its closing key.
    const int keep = (a.frames > 0 ? a.frames : w.cycles * per) + (writes_gltf(a.out) ? 1 : 0);
    w.cycles = (keep + per - 1) / per;  // enough cycles, then cut
    Motion motion = generate_walk(model, target, w, a.fps);
    motion.frames = keep;
    motion.values.resize(static_cast<std::size_t>(keep) * motion.channels);
    write_walk(a.out, input, target, motion);
    std::printf("wrote %s: %d joints, %d frames at %.4g fps (%d cycle(s) of %.3f s%s)\n", a.out.c_str(),
                rig.skeleton.size(), motion.frames, w.fps, a.frames > 0 ? w.cycles : cycles, model.cycle_seconds,
                a.in_place ? ", in place" : "");
    json j = {{"output", a.out}, {"joints", rig.skeleton.size()}, {"frames", motion.frames}, {"fps", w.fps},
              {"method", "walk"}, {"cycles", a.frames > 0 ? w.cycles : cycles}, {"in_place", a.in_place}};
    if (!a.preview.empty()) write_preview(a.preview, a.out, "");
    if (rig.motion.frames >= 2) {
      // The rig came with its own walk: score against its straight walking cycles.
      ClipOptions co;
      co.fps = model.fps;
      co.heading = model.heading;
      co.reference = model.reference;
      const Clip truth = prepare_clip(target, rig.motion, rig.source, co);
      const std::vector<Clip> cycles = true_cycles(truth, GaitOptions{});
      if (cycles.empty()) {
        std::printf("the rig's own motion has no straight walking cycle to score against\n");
      } else {
        w.cycles = 1;
        w.in_place = false;
        const Clip pred = motion_as_clip(target, generate_walk(model, target, w), rig.source);
        const WalkQuality q = mean_quality(pred, cycles, QualityOptions{});
        std::printf("against the rig's own %zu walking cycle(s):\n", cycles.size());
        print_quality("generated", q);
        j.update(quality_json(q));
        if (!a.plots.empty()) {
          w.cycles = 2;
          const Clip two = motion_as_clip(target, generate_walk(model, target, w), rig.source);
          char sub[160];
          std::snprintf(sub, sizeof sub, "model %s; pose error %.1f cm, stride ratio %.2f, foot skate %.1f cm/s",
                        std::filesystem::path(a.model).filename().string().c_str(), q.pose_error_cm, q.stride_ratio,
                        q.foot_skate_cm_per_s);
          write_walk_figures(a.plots, std::filesystem::path(a.rig).stem().string(), target, truth,
                             find_cycles(truth, GaitOptions{}), pred, two, sub);
        }
      }
    }
    write_json(json_path, j);
    return 0;
  }
  if (a.fps > 0) throw UsageError("--fps is for walk models: a --paper model writes at the rate it was trained at");
  GenerateOptions g;
  g.frames = a.frames;
  const RowMatrix curves = predict_curves(model, target);
  const Motion motion = curves_to_motion(target, curves, model.frames, model.fps, g);
  write_walk(a.out, input, target, motion);
  if (!a.preview.empty()) write_preview(a.preview, a.out, "");
  std::printf("wrote %s: %d joints, %d frames at %.4g fps\n", a.out.c_str(), rig.skeleton.size(), motion.frames,
              model.fps);
  json j = {{"output", a.out}, {"joints", rig.skeleton.size()}, {"frames", motion.frames}, {"fps", model.fps},
            {"method", "paper"}};
  if (rig.motion.frames >= 2) {
    // The rig came with its own walk (the generator's ground truth, say): score against it.
    ClipOptions co;
    co.fps = model.fps;
    co.heading = model.heading;
    co.reference = model.reference;
    const Clip truth = prepare_clip(target, rig.motion, rig.source, co);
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

struct EvaluateArgs {
  std::string model;
  double split = 0.8;
  std::uint64_t seed = 1;
  std::string by = "auto";            ///< subject or clip (auto: subject for the walk method, clip for --paper)
  std::vector<std::string> families;  ///< folders of other rigs, each scored with a model trained on --data
};

json walk_json(const WalkEvaluation& ev) {
  json j = json::object();
  auto row = [&](const std::string& name) -> json {
    json r = ev.rows.count(name) ? quality_json(ev.rows.at(name)) : json::object();
    if (ev.dtw.count(name)) r.update(scores_json(ev.dtw.at(name)));
    if (ev.scored.count(name)) r["clips_scored"] = ev.scored.at(name);
    return r;
  };
  j = row("method");
  json b = json::object();
  for (const char* name : {"paper", "all_points", "nearest_joint", "nearest_joint_relative", "real_walk"})
    if (ev.rows.count(name)) b[name] = row(name);
  j["baselines"] = b;
  j["train_clips"] = ev.train_clips;
  j["test_clips"] = ev.test_clips;
  j["test_cycles"] = ev.test_cycles;
  j["test_sources"] = ev.test_sources;
  j["skipped"] = ev.skipped;
  j["cycle_seconds"] = ev.cycle_seconds;
  if (!ev.solver.empty()) j["solver"] = ev.solver, j["ridge"] = ev.ridge;
  if (ev.rows.count("method") && ev.rows.count("real_walk"))
    j["real_walk_foot_skate_cm_per_s"] = ev.rows.at("real_walk").foot_skate_cm_per_s;
  return j;
}

void print_walk(const std::string& title, const WalkEvaluation& ev) {
  std::printf("%s: %d train clips, %d held-out clips (%d walking cycles; %zu without one)\n", title.c_str(),
              ev.train_clips, ev.test_clips, ev.test_cycles, ev.skipped.size());
  for (const char* name : {"method", "paper", "all_points", "nearest_joint", "nearest_joint_relative", "real_walk"})
    if (ev.rows.count(name)) print_quality(name, ev.rows.at(name));
}

int cmd_evaluate_walk(const TrainArgs& a, const EvaluateArgs& e, const std::string& backend, int device,
                      const std::string& json_path) {
  std::string chosen;
  auto compute = make_compute(backend, device, &chosen);
  progress(chosen);
  WalkEvaluateOptions w;
  w.split.split = e.split;
  w.split.seed = e.seed;
  w.by_subject = e.by != "clip";
  w.select = a.select();
  w.check();
  json j;
  if (!e.model.empty()) {
    const Model model = load_model(e.model);
    if (model.method != Method::walk) throw InputError(e.model, 0, "a --paper model: evaluate it with --paper");
    ClipOptions co;
    co.fps = model.fps;
    co.heading = model.heading;
    co.reference = model.reference;
    const WalkEvaluation ev = evaluate_walk_model(model, load(a.data, co), w);
    print_walk("model " + e.model, ev);
    j = walk_json(ev);
    json fam = json::object();
    for (const std::string& f : e.families) {
      const WalkEvaluation fe = evaluate_walk_model(model, load({f}, co), w);
      print_walk(f, fe);
      fam[f] = walk_json(fe);
    }
    if (!e.families.empty()) j["families"] = fam;
    j["model"] = e.model;
    write_json(json_path, j);
    return 0;
  }
  const TrainOptions walk = a.options();
  TrainArgs pa = a;
  pa.paper = true;
  const TrainOptions paper = pa.options();
  const std::vector<Clip> clips = load(a.data, walk.clip);
  const std::vector<Clip> paper_clips = load(a.data, paper.clip);
  const WalkEvaluation ev = evaluate_walk_split(clips, paper_clips, walk, paper, w, *compute, progress);
  print_walk(std::string("split by ") + (w.by_subject ? "subject" : "clip") + " (seed " + std::to_string(e.seed) + ")", ev);
  j = walk_json(ev);
  j["split"] = w.by_subject ? "subject" : "clip";
  json fam = json::object();
  for (const std::string& f : e.families) {
    const WalkEvaluation fe = evaluate_walk_transfer(clips, paper_clips, load({f}, walk.clip), load({f}, paper.clip),
                                                     walk, paper, w, *compute, progress);
    print_walk(f + " (trained on every --data clip)", fe);
    fam[f] = walk_json(fe);
  }
  if (!e.families.empty()) j["families"] = fam;
  j["backend"] = compute->name();
  write_json(json_path, j);
  return 0;
}

int cmd_evaluate(const TrainArgs& a, const EvaluateArgs& ea, const std::string& backend, int device,
                 const std::string& json_path) {
  if (!a.paper) return cmd_evaluate_walk(a, ea, backend, device, json_path);
  if (!ea.families.empty()) throw UsageError("--family is for the walk method (leave out --paper)");
  if (ea.by == "subject") throw UsageError("--by subject is for the walk method (reproduce splits by subject for the paper's)");
  const std::string& model_path = ea.model;
  const double split = ea.split;
  const std::uint64_t seed = ea.seed;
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
  e.cycle_frames = a.gait_cycles;
  e.check();
  const std::vector<Clip> clips = load(a.data, opt.clip);
  if (a.align == "xcorr") e.xcorr_frames = a.xcorr_frames(clips);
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

std::vector<Command> add_core_commands(CLI::App& app, Globals& g) {
  struct State {
    std::string info_file, synth_out, model_out;
    EvaluateArgs eval;
    int synth_rigs = 40;
    GenerateArgs gen;
    std::uint64_t synth_seed = 1;
    double synth_seconds = 4.0;
    TrainArgs train_args, eval_args;
  };
  auto s = std::make_shared<State>();
  std::vector<Command> out;

  auto* info = app.add_subcommand("info", "describe a rig (BVH, glTF or GLB): joints, channels, frames, rate, height, units");
  info->add_option("file", s->info_file, "BVH, glTF or GLB file")->required();
  info->add_option("--json", g.json_path, "write the description as JSON");

  auto* synth = app.add_subcommand("synth", "write procedural walk clips on varied humanoid rigs");
  synth->add_option("--out", s->synth_out, "output folder")->required();
  synth->add_option("--rigs", s->synth_rigs, "number of clips");
  synth->add_option("--seed", s->synth_seed, "seed (same seed, same bytes)");
  synth->add_option("--seconds", s->synth_seconds, "length of each walk");

  auto* train = app.add_subcommand("train", "train a model (k-means + regression per cluster)");
  s->train_args.add(train);
  train->add_option("-o,--out", s->model_out, "model file to write")->required();
  train->add_option("--json", g.json_path, "write the training summary as JSON");
  add_backend(train, g);

  auto* gen = app.add_subcommand("generate", "generate a walk for a rig");
  gen->add_option("--model", s->gen.model, "model file")->required();
  gen->add_option("--rig", s->gen.rig,
                  "the rig: a BVH, glTF or GLB file (its motion, if any, is used only to score), or a folder of them "
                  "with --out-dir")->required();
  gen->add_option("-o,--out", s->gen.out, "the walk to write: .bvh, or .glb/.gltf (a glTF rig's whole asset with the walk added)");
  gen->add_option("--out-dir", s->gen.out_dir, "with --rig FOLDER: write one walk per rig here (RIG_walk.EXT)");
  gen->add_option("--fps", s->gen.fps, "frame rate of the written walk (default: the model's)")
      ->check(CLI::IsMember({24, 30, 60, 120}));
  gen->add_option("--preview", s->gen.preview, "also write a preview page of the walk (HTML, opens in any browser)");
  gen->add_option("--frames", s->gen.frames, "frames to write (default: one cycle, or the paper model's T)");
  gen->add_option("--cycles", s->gen.cycles, "gait cycles to write; the last flows into the first (walk models)");
  gen->add_flag("--in-place", s->gen.in_place, "no horizontal root travel (walk models)");
  gen->add_option("--plots", s->gen.plots,
                  "with a rig that has its own walk: write a side-view strip and foot heights (PNG) into this folder");
  gen->add_flag("--no-plant", s->gen.no_plant, "keep the predicted root path and height, feet unplanted (walk models)");
  gen->add_option("--json", g.json_path, "write a summary as JSON");
  add_backend(gen, g);

  auto* eval = app.add_subcommand("evaluate", "split, train, score held-out clips (and other rig families) against baselines");
  s->eval_args.add(eval, true);
  eval->add_option("--model", s->eval.model, "score this model on every clip given instead of splitting");
  eval->add_option("--split", s->eval.split, "share of clips (or subjects) for training");
  eval->add_option("--seed", s->eval.seed, "seed of the split");
  eval->add_option("--by", s->eval.by, "split by subject or clip (default: subject, or clip with --paper)")
      ->check(CLI::IsMember({"auto", "subject", "clip"}));
  eval->add_option("--family", s->eval.families,
                   "a folder of another skeleton family, scored with a model trained on every --data clip (repeatable)");
  eval->add_option("--json", g.json_path, "write the scores as JSON");
  add_backend(eval, g);

  out.push_back({info, [s, &g] { return cmd_info(s->info_file, g.json_path); }});
  out.push_back({synth, [s] { return cmd_synth(s->synth_out, s->synth_rigs, s->synth_seed, s->synth_seconds); }});
  out.push_back({train, [s, &g] { return cmd_train(s->train_args, s->model_out, g.backend, g.device, g.json_path); }});
  out.push_back({gen, [s, &g] {
    if (!std::filesystem::is_directory(s->gen.rig)) {
      if (s->gen.out.empty() || !s->gen.out_dir.empty()) throw UsageError("generate: give -o FILE for one rig (--out-dir is for a folder of rigs)");
      return cmd_generate(s->gen, g.backend, g.device, g.json_path);
    }
    if (s->gen.out_dir.empty() || !s->gen.out.empty() || !s->gen.preview.empty())
      throw UsageError("generate: --rig FOLDER writes one walk per rig into --out-dir (no -o or --preview)");
    json summary;
    const int rc = generate_folder(s->gen.rig, s->gen.out_dir, [&](const std::string& rig, const std::string& out) {
      GenerateArgs one = s->gen;
      one.rig = rig;
      one.out = out;
      return cmd_generate(one, g.backend, g.device, "");
    }, summary);
    write_json(g.json_path, {{"rigs", summary}});
    return rc;
  }});
  out.push_back({eval, [s, &g] {
    return cmd_evaluate(s->eval_args, s->eval, g.backend, g.device, g.json_path);
  }});
  return out;
}

}  // namespace anyrig::cli
