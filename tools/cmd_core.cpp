// The core commands: info, synth, train, generate, evaluate. Each turns its arguments into the
// library's option structs, runs the library, and prints or writes what comes back.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cli.hpp"
#include "compute/compute.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"
#include "core/limits.hpp"
#include "evaluation/evaluate.hpp"
#include "evaluation/evaluate_walk.hpp"
#include "evaluation/walk_figures.hpp"
#include "generation/generate.hpp"
#include "learning/select.hpp"
#include "motion/gait.hpp"
#include "report_json.hpp"
#include "rig/bvh.hpp"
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

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void print_scores(const char* label, const Scores& s) {
  std::printf("  %-14s translation %10.4f   rotation %10.2f deg   (%d joints)\n", label, s.dtw_translation,
              s.dtw_rotation, s.joints);
}

void print_quality(const char* label, const WalkQuality& q) {
  std::printf("  %-22s pose error %6.2f cm   stride ratio %5.2f   foot skate %6.2f cm/s   penetration %5.2f cm   "
              "foot lift ratio %5.2f (of means %5.2f)   arm swing ratio %5.2f (of means %5.2f)\n",
              label, q.pose_error_cm, q.stride_ratio, q.foot_skate_cm_per_s, q.penetration_cm, q.foot_lift_ratio,
              q.foot_lift_ratio_of_means, q.arm_swing_ratio, q.arm_swing_ratio_of_means);
}

json quality_json(const WalkQuality& q) {
  return {{"pose_error_cm", finite_or_null(q.pose_error_cm)}, {"stride_ratio", finite_or_null(q.stride_ratio)},
          {"foot_skate_cm_per_s", finite_or_null(q.foot_skate_cm_per_s)},
          {"penetration_cm", finite_or_null(q.penetration_cm)},
          {"foot_lift_ratio", finite_or_null(q.foot_lift_ratio)},
          {"arm_swing_ratio", finite_or_null(q.arm_swing_ratio)},
          {"foot_lift_cm", finite_or_null(q.foot_lift_cm)},
          {"true_foot_lift_cm", finite_or_null(q.true_foot_lift_cm)},
          {"arm_swing_cm", finite_or_null(q.arm_swing_cm)},
          {"true_arm_swing_cm", finite_or_null(q.true_arm_swing_cm)},
          {"foot_lift_ratio_of_means", finite_or_null(q.foot_lift_ratio_of_means)},
          {"arm_swing_ratio_of_means", finite_or_null(q.arm_swing_ratio_of_means)}};
}

// ---------------------------------------------------------------------------------------------
// info, synth

// The body map, one line per joint: name, role, side, reason.
void print_map(const Rig& rig) {
  std::printf("  body map (%s)\n", body_map_summary(rig).c_str());
  std::printf("  %-32s %-7s %-6s %s\n", "joint", "role", "side", "reason");
  const json m = body_map_json(rig);
  for (int j = 0; j < rig.size(); ++j) {
    const int d = rig.skeleton.depth(j);
    std::printf("  %-32s %-7s %-6s %s\n", (std::string(2 * std::min(d, 12), ' ') + rig.skeleton.joints[j].name).c_str(),
                m[j]["role"].get<std::string>().c_str(), m[j]["side"].get<std::string>().c_str(),
                m[j]["reason"].get<std::string>().c_str());
  }
}

int cmd_info(const std::string& file, const std::string& json_path, bool map) {
  const RigInput in = read_rig_input(file);
  const BvhFile& b = in.file;
  const Rig rig = make_rig(in, ReferenceMode::paper);
  const Reference& ref = rig.reference;
  std::printf("%s\n", file.c_str());
  std::printf("  joints        %d\n", b.skeleton.size());
  std::printf("  channels      %d per frame\n", b.skeleton.channel_count());
  std::printf("  frames        %d\n", b.motion.frames);
  std::printf("  frame rate    %.4g fps (frame time %.7g s)\n", b.motion.fps(), b.motion.frame_time);
  std::printf("  rest height   %.6g (reference: %s)\n", ref.height, ref.source.c_str());
  std::printf("  units guess   %s\n", units_guess(ref.height).c_str());
  if (!rig.sole.from.empty())
    std::printf("  floor         the lowest foot joints stand %.4g above it (%s)\n", rig.sole.depth,
                rig.sole.from == "mesh" ? "the mesh's soles" : "its own motion over its ground root");
  if (map) {
    print_map(rig);
    write_json(json_path, {{"file", file}, {"joint_count", b.skeleton.size()}, {"rest_height", ref.height},
                           {"body_map", body_map_json(rig)}, {"missing", rig.layout.missing()}});
    return 0;
  }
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
                         {"reference", ref.source}, {"units_guess", units_guess(ref.height)},
                         {"sole_depth", rig.sole.depth}, {"sole_from", rig.sole.from}});
  return 0;
}

int cmd_synth(const std::string& out, const SynthParams& p) {
  p.check();
  progress("writing " + std::to_string(p.rigs) + " procedural walk(s), seed " + std::to_string(p.seed));
  const auto paths = write_synth(out, p);
  std::printf("wrote %zu BVH file(s) to %s\n", paths.size(), out.c_str());
  return 0;
}

// ---------------------------------------------------------------------------------------------
// train

json selection_json(const Selection& sel) {
  return {{"ridges", sel.ridges}, {"cv_error", sel.cv_error}, {"gd_error", finite_or_null(sel.gd_error)},
          {"solver", solver_name(sel.solver)}, {"ridge", sel.ridge}, {"folds", sel.folds}, {"split", sel.split}};
}

void print_training(const TrainReport& rep, const Model& model, const TrainOptions& chosen, bool selected,
                    const std::string& out) {
  std::printf("trained on %d clips, %d joints: k = %d, T = %d frames, k-means %d iterations%s\n", rep.clips,
              rep.joints, rep.k, rep.frames, rep.kmeans_iterations, rep.kmeans_converged ? "" : " (not converged)");
  std::printf("cost (mean squared residual / 2): gradient descent %s, exact solve %s%s\n",
              std::isnan(rep.gd_cost) ? "diverged" : fixed(rep.gd_cost, 6).c_str(), fixed(rep.exact_cost, 6).c_str(),
              chosen.regression.ridge > 0 ? (" (ridge " + fixed(chosen.regression.ridge, 6) + ")").c_str() : "");
  std::printf("method: %s; solver: %s%s; backend: %s\n", method_name(model.method),
              solver_name(chosen.regression.solver), selected ? " (chosen by cross-validation)" : "",
              rep.backend.c_str());
  if (model.method == Method::walk)
    std::printf("walk: %d gait cycles, mean cycle %.3f s\n", model.train_cycles, model.cycle_seconds);
  std::printf("model written to %s\n", out.c_str());
}

int cmd_train(const TrainArgs& a, const std::string& out, const Globals& g) {
  const TrainOptions opt = a.options();
  OutputSet outputs({out, g.json_path});  // all or none: checked now, committed at the end
  std::string chosen;
  auto compute = make_compute(g.backend, g.device, &chosen);
  progress(chosen);
  const auto t0 = std::chrono::steady_clock::now();
  int skipped_files = 0;
  const std::vector<Clip> clips = load(a.data, opt.clip, a.skip_bad, &skipped_files);
  const double read_s = seconds_since(t0);
  TrainOptions chosen_opt = opt;
  json selection = nullptr;
  double select_s = 0;
  if (a.select()) {
    const auto t1 = std::chrono::steady_clock::now();
    if (clips.size() >= 2) {
      Selection sel;
      chosen_opt = select_solver(clips, opt, SelectionOptions{}, *compute, &sel, progress);
      selection = selection_json(sel);
    } else {
      progress("one clip: no cross-validation; exact solve with ridge " + fixed(kWalkRidge, 3));
    }
    select_s = seconds_since(t1);
  }
  TrainReport rep;
  const Model model = train_model(clips, chosen_opt, *compute, &rep, progress);
  rep.seconds["read"] = read_s;
  if (a.select()) rep.seconds["select"] = select_s;
  save_model(outputs, out, model);
  print_training(rep, model, chosen_opt, a.select(), out);
  json summary = {{"clips", rep.clips}, {"joints", rep.joints}, {"k", rep.k}, {"frames", rep.frames},
                           {"kmeans_iterations", rep.kmeans_iterations}, {"kmeans_converged", rep.kmeans_converged},
                           {"backend", rep.backend}, {"solver", solver_name(chosen_opt.regression.solver)},
                           {"ridge", chosen_opt.regression.ridge}, {"selection", selection},
                           {"method", method_name(model.method)}, {"cycles", model.train_cycles},
                           {"cycle_seconds", model.cycle_seconds}, {"gd_cost", finite_or_null(rep.gd_cost)},
                           {"exact_cost", rep.exact_cost}, {"seconds", json(rep.seconds)}, {"model", out}};
  if (a.skip_bad) summary["skipped_files"] = skipped_files;
  write_json(g.json_path, summary, &outputs);
  outputs.commit();
  return 0;
}

// ---------------------------------------------------------------------------------------------
// generate

struct GenerateArgs {
  std::string model, rig, out, plots;
  std::string map;  ///< --map: a body map (docs/BODYMAP.md)
  int frames = 0;   ///< 0: not given (one cycle, or the paper model's T)
  int cycles = 0;   ///< 0: not given (one)
  bool in_place = false, no_plant = false;
  std::string root_motion = "auto";  ///< which joint carries the travel (walk models)
  int fps = 0;                  ///< the written walk's rate; 0: the model's
  std::string preview, out_dir;  ///< a preview page of the walk; the folder of walks for --rig DIR
  Pace pace;                    ///< --speed, --cadence (walk models); 0: not given
};

/// The rig's own motion, prepared as the model prepares its clips, with its straight walking
/// cycles; where it has none, `cycles` is empty.
struct OwnWalk {
  Clip truth;
  std::vector<Clip> cycles;
};
OwnWalk own_walk(const Rig& rig, const BvhFile& file, const Model& model) {
  OwnWalk w;
  w.truth = prepare_clip(rig, file.motion, file.source, model.clip);
  w.cycles = true_cycles(w.truth, GaitOptions{});
  return w;
}

// Scores a walk model's walk for a rig against the rig's own walking cycles, and draws it.
void score_walk(const GenerateArgs& a, const Model& model, const Rig& rig, const BvhFile& file, WalkOptions w, json& j) {
  const OwnWalk own = own_walk(rig, file, model);
  if (own.cycles.empty()) {
    std::printf("the rig's own motion has no straight walking cycle to score against\n");
    return;
  }
  w.cycles = 1;
  w.frames = 0;
  w.in_place = false;
  if (w.root_motion == RootMotion::none) w.root_motion = RootMotion::automatic;  // the same body, travelling
  const Clip one = motion_as_clip(rig, generate_walk(model, rig, w, a.pace), file.source);
  const QualityOptions quality;
  const WalkQuality q = mean_quality(one, own.cycles, quality);
  std::printf("against the rig's own %zu walking cycle(s):\n", own.cycles.size());
  print_quality("generated", q);
  j.update(quality_json(q));
  if (a.plots.empty()) return;
  w.cycles = 2;
  const Clip two = motion_as_clip(rig, generate_walk(model, rig, w, a.pace), file.source);
  char sub[224];
  std::snprintf(sub, sizeof sub,
                "model %s; pose error %.1f cm, stride ratio %.2f, foot skate %.1f cm/s, foot lift %.2f, arm swing %.2f",
                std::filesystem::path(a.model).filename().string().c_str(), q.pose_error_cm, q.stride_ratio,
                q.foot_skate_cm_per_s, q.foot_lift_ratio_of_means, q.arm_swing_ratio_of_means);
  const WalkFigures figures{a.plots, std::filesystem::path(a.rig).stem().string(), sub, quality};
  const std::vector<std::string> paths = write_walk_figures(figures, own.truth, find_cycles(own.truth, GaitOptions{}), one, two);
  std::string wrote;
  for (std::size_t i = 0; i < paths.size(); ++i) wrote += (i == 0 ? "" : i + 1 == paths.size() ? " and " : ", ") + paths[i];
  progress("wrote " + wrote);
}

json generate_walk_file(const GenerateArgs& a, const Model& model, const Rig& rig, const RigInput& input,
                        OutputSet& outputs) {
  const BvhFile& file = input.file;
  WalkOptions w;
  w.cycles = a.cycles > 0 ? a.cycles : 1;
  w.frames = a.frames;
  w.fps = a.fps;  // 0: the model's
  w.in_place = a.in_place;
  w.root_motion = parse_root_motion(a.root_motion);
  w.plant_feet = !a.no_plant;
  w = walk_options_for(model, w);
  w.check();
  limits::check_motion_size(a.frames, 0, "--frames");
  PaceResult pace;
  if (a.pace.asked()) {  // the pace sets the cycle's duration: know it before counting frames
    generate_walk(model, rig, w, a.pace, &pace);
    w.cycle_seconds = 120.0 / pace.cadence;
  }
  WalkOptions written = w;
  // A glTF walk has one frame more, its closing key (the first pose again), so players loop it.
  if (writes_gltf(a.out)) written.frames = w.total_frames() + 1;
  const Motion motion = generate_walk(model, rig, written, a.pace, &pace);
  write_walk(outputs, a.out, input, rig, motion);
  const int per = w.cycle_frames();
  const int cycles = a.frames > 0 ? (a.frames + per - 1) / per : w.cycles;
  const bool in_place = a.in_place || w.root_motion == RootMotion::none;
  std::printf("wrote %s: %d joints, %d frames at %.4g fps (%d cycle(s) of %.3f s%s)\n", a.out.c_str(), rig.size(),
              motion.frames, w.fps, cycles, w.cycle_seconds, in_place ? ", in place" : "");
  const std::string& carrier = rig.skeleton.joints[travel_joint(rig.skeleton, rig.layout, rig.reference.root, w.root_motion)].name;
  if (rig.reference.root.present)
    std::printf("root motion %s: %s %s the travel; the root %s keeps its own rotation\n", root_motion_name(w.root_motion),
                carrier.c_str(), in_place ? "would carry" : "carries", rig.skeleton.joints[0].name.c_str());
  json j = {{"output", a.out}, {"joints", rig.size()}, {"frames", motion.frames}, {"fps", w.fps},
            {"method", "walk"}, {"cycles", cycles}, {"in_place", in_place}, {"speed_m_per_s", pace.speed},
            {"cadence_steps_per_min", pace.cadence}, {"stride_heights", pace.stride}};
  if (rig.reference.root.present) j.update({{"root_motion", root_motion_name(w.root_motion)}, {"travel_joint", carrier}});
  if (!rig.sole.from.empty()) {
    std::printf("floor: the lowest foot joints stand %.4g rig units (%.3f of the body's height) above it: %s\n",
                rig.sole.depth, rig.sole.depth / rig.reference.height,
                rig.sole.from == "mesh" ? "the mesh's soles are under them"
                                        : "as in the rig's own motion over its ground root");
    j.update({{"sole_depth", rig.sole.depth}, {"sole_from", rig.sole.from}});
  }
  std::printf("pace: %.2f m/s (1.70 m body), %.1f steps/min, stride %.3f body heights\n", pace.speed, pace.cadence,
              pace.stride);
  if (a.pace.speed > 0 && std::abs(pace.speed / a.pace.speed - 1) > 0.05)
    progress("warning: the walk goes at " + fixed(pace.speed, 2) + " m/s, not the " + fixed(a.pace.speed, 2) +
             " asked: at " + fixed(a.pace.cadence, 1) + " steps/min that needs a stride the model's poses do not reach");
  if (file.motion.frames >= 2) score_walk(a, model, rig, file, w, j);
  return j;
}

json generate_paper_file(const GenerateArgs& a, const Model& model, const Rig& rig, const RigInput& input,
                         Compute& compute, OutputSet& outputs) {
  const BvhFile& file = input.file;
  if (a.cycles > 0 || a.in_place || a.no_plant || !a.plots.empty() || a.fps > 0 || a.pace.asked() ||
      a.root_motion != "auto")
    throw UsageError("--cycles, --in-place, --root-motion, --no-plant, --plots, --fps, --speed and --cadence are for walk "
                     "models; " + a.model + " is a --paper model (it writes at the rate it was trained at)");
  GenerateOptions g;
  g.frames = a.frames;
  const RowMatrix curves = predict_curves(model, rig);
  const Motion motion = curves_to_motion(rig, curves, model.frames, model.clip.fps, g);
  write_walk(outputs, a.out, input, rig, motion);
  std::printf("wrote %s: %d joints, %d frames at %.4g fps\n", a.out.c_str(), rig.size(), motion.frames,
              model.clip.fps);
  json j = {{"output", a.out}, {"joints", rig.size()}, {"frames", motion.frames}, {"fps", model.clip.fps},
            {"method", "paper"}};
  if (file.motion.frames >= 2) {
    // The rig came with its own walk (the generator's ground truth, say): score against it.
    const Clip truth = prepare_clip(rig, file.motion, file.source, model.clip);
    const Scores s = score_curves({curves}, {truth}, model.frames, compute);
    std::printf("DTW error against the rig's own motion (%d frames): translation %.4f (height 1), rotation %.2f deg\n",
                std::min(model.frames, truth.frames), s.dtw_translation, s.dtw_rotation);
    j["dtw_translation"] = s.dtw_translation;
    j["dtw_rotation"] = s.dtw_rotation;
  }
  return j;
}

int cmd_generate(const GenerateArgs& a, const Globals& g) {
  OutputSet outputs({a.out, g.json_path});  // all or none: checked now, committed at the end
  const Model model = load_model(a.model);
  auto compute = make_compute(g.backend, g.device);  // refuses a backend or device that cannot run
  const RigInput input = read_rig_input(a.rig);
  const std::shared_ptr<const RoleOverrides> map = read_map(a.map);
  const Rig rig = make_rig(input, model.clip.reference, map.get());
  progress(body_map_summary(rig));
  if (!rig.layout.missing().empty()) throw InputError(a.rig, 0, "no walk for this rig: " + rig.layout.missing());
  json j = model.method == Method::walk ? generate_walk_file(a, model, rig, input, outputs)
                                        : generate_paper_file(a, model, rig, input, *compute, outputs);
  j["body_map"] = body_map_json(rig);
  write_json(g.json_path, j, &outputs);
  outputs.commit();
  if (!a.preview.empty()) write_preview(a.preview, a.out, "");
  return 0;
}

// generate with --rig FILE -o OUT, or --rig FOLDER --out-dir DIR: one walk per rig there.
int cmd_generate_rigs(const GenerateArgs& a, const Globals& g) {
  if (!std::filesystem::is_directory(a.rig)) {
    if (a.out.empty() || !a.out_dir.empty())
      throw UsageError("generate: give -o FILE for one rig (--out-dir is for a folder of rigs)");
    return cmd_generate(a, g);
  }
  if (a.out_dir.empty() || !a.out.empty() || !a.preview.empty())
    throw UsageError("generate: --rig FOLDER writes one walk per rig into --out-dir (no -o or --preview)");
  Globals quiet = g;
  quiet.json_path.clear();  // one summary for the folder, below
  json summary;
  const int rc = generate_folder(a.rig, a.out_dir, [&](const std::string& rig, const std::string& out) {
    GenerateArgs one = a;
    one.rig = rig;
    one.out = out;
    return cmd_generate(one, quiet);
  }, summary);
  write_json(g.json_path, {{"rigs", summary}});
  return rc;
}

// ---------------------------------------------------------------------------------------------
// evaluate

struct EvaluateArgs {
  std::string model;
  double split = 0.8;
  std::uint64_t seed = 1;
  std::string by = "auto";            ///< subject or clip (auto: subject for the walk method, clip for --paper)
  std::vector<std::string> families;  ///< folders of other rigs, each scored with a model trained on --data
};

json walk_json(const WalkEvaluation& ev) {
  auto row = [&](const std::string& name) -> json {
    json r = ev.rows.count(name) ? quality_json(ev.rows.at(name)) : json::object();
    if (ev.dtw.count(name)) r.update(scores_json(ev.dtw.at(name)));
    if (ev.scored.count(name)) r["clips_scored"] = ev.scored.at(name);
    return r;
  };
  json j = row("method");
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
  if (ev.train_clips > 0) j["solver"] = solver_name(ev.solver), j["ridge"] = ev.ridge;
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

// A walk model file scored on every clip given (and on each family).
json evaluate_walk_model_file(const TrainArgs& a, const EvaluateArgs& e, const WalkEvaluateOptions& w) {
  const Model model = load_model(e.model);
  if (model.method != Method::walk) throw InputError(e.model, 0, "a --paper model: evaluate it with --paper");
  ClipOptions clip = model.clip;
  clip.body_map = read_map(a.map);
  const WalkEvaluation ev = evaluate_walk_model(model, load(a.data, clip, a.skip_bad), w);
  print_walk("model " + e.model, ev);
  json j = walk_json(ev);
  json fam = json::object();
  for (const std::string& f : e.families) {
    const WalkEvaluation fe = evaluate_walk_model(model, load({f}, clip, a.skip_bad), w);
    print_walk(f, fe);
    fam[f] = walk_json(fe);
  }
  if (!e.families.empty()) j["families"] = fam;
  j["model"] = e.model;
  return j;
}

int cmd_evaluate_walk(const TrainArgs& a, const EvaluateArgs& e, const Globals& g) {
  std::string chosen;
  auto compute = make_compute(g.backend, g.device, &chosen);
  progress(chosen);
  WalkEvaluateOptions w;
  w.split.split = e.split;
  w.split.seed = e.seed;
  w.by_subject = e.by != "clip";
  w.select = a.select();
  w.check();
  if (!e.model.empty()) {
    write_json(g.json_path, evaluate_walk_model_file(a, e, w));
    return 0;
  }
  const TrainOptions walk = a.options();
  TrainArgs pa = a;
  pa.paper = true;
  const TrainOptions paper = pa.options();
  const std::vector<Clip> clips = load(a.data, walk.clip, a.skip_bad);
  const std::vector<Clip> paper_clips = load(sources(clips), paper.clip);  // the same files
  const WalkEvaluation ev = evaluate_walk_split(clips, paper_clips, walk, paper, w, *compute, progress);
  print_walk(std::string("split by ") + (w.by_subject ? "subject" : "clip") + " (seed " + std::to_string(e.seed) + ")", ev);
  json j = walk_json(ev);
  j["split"] = w.by_subject ? "subject" : "clip";
  json fam = json::object();
  for (const std::string& f : e.families) {
    const std::vector<Clip> fc = load({f}, walk.clip, a.skip_bad);
    const WalkEvaluation fe = evaluate_walk_transfer(clips, paper_clips, fc, load(sources(fc), paper.clip),
                                                     walk, paper, w, *compute, progress);
    print_walk(f + " (trained on every --data clip)", fe);
    fam[f] = walk_json(fe);
  }
  if (!e.families.empty()) j["families"] = fam;
  j["backend"] = compute->name();
  write_json(g.json_path, j);
  return 0;
}

// A paper model file scored on every clip given.
json evaluate_paper_model_file(const TrainArgs& a, const EvaluateArgs& e, Compute& compute) {
  const Model model = load_model(e.model);
  ClipOptions clip = model.clip;
  clip.body_map = read_map(a.map);
  const std::vector<Clip> clips = load(a.data, clip, a.skip_bad);
  const Scores s = evaluate_model(model, clips, compute);
  std::printf("model %s on %zu clip(s), T = %d\n", e.model.c_str(), clips.size(), model.frames);
  print_scores("model", s);
  return {{"dtw_translation", s.dtw_translation}, {"dtw_rotation", s.dtw_rotation}, {"joints", s.joints},
          {"by_depth", scores_json(s)["by_depth"]}, {"test_clips", clips.size()}, {"model", e.model}};
}

void print_split(const SplitReport& r, std::uint64_t seed) {
  std::printf("split by clip: %d train, %d test (seed %llu), T = %d; mean DTW per joint\n", r.train_clips,
              r.test_clips, static_cast<unsigned long long>(seed), r.train.frames);
  print_scores("method", r.method);
  print_scores("all points", r.all_points);
  print_scores("nearest joint", r.nearest_joint);
  std::printf("  by depth (method):\n");
  for (const auto& [d, g] : r.method.by_depth)
    std::printf("    depth %2d: translation %8.4f   rotation %9.2f deg   (%d joints)\n", d, g.dtw_translation,
                g.dtw_rotation, g.joints);
}

int cmd_evaluate(const TrainArgs& a, const EvaluateArgs& e, const Globals& g) {
  if (!a.paper) return cmd_evaluate_walk(a, e, g);
  if (!e.families.empty()) throw UsageError("--family is for the walk method (leave out --paper)");
  if (e.by == "subject") throw UsageError("--by subject is for the walk method (reproduce splits by subject for the paper's)");
  std::string chosen;
  auto compute = make_compute(g.backend, g.device, &chosen);
  progress(chosen);
  if (!e.model.empty()) {
    write_json(g.json_path, evaluate_paper_model_file(a, e, *compute));
    return 0;
  }
  const TrainOptions opt = a.options();
  EvaluateOptions eo;
  eo.split = e.split;
  eo.seed = e.seed;
  eo.check();
  const std::vector<Clip> clips = load(a.data, opt.clip, a.skip_bad);
  const SplitReport r = evaluate_split(clips, opt, eo, *compute, progress);
  print_split(r, e.seed);
  json j = scores_json(r.method);
  j["baselines"] = {{"all_points", scores_json(r.all_points)}, {"nearest_joint", scores_json(r.nearest_joint)}};
  j["train_clips"] = r.train_clips;
  j["test_clips"] = r.test_clips;
  j["test_sources"] = r.test_sources;
  j["frames"] = r.train.frames;
  j["backend"] = compute->name();
  write_json(g.json_path, j);
  return 0;
}

}  // namespace

std::vector<Command> add_core_commands(CLI::App& app, Globals& g) {
  struct State {
    std::string info_file, synth_out, model_out;
    bool info_map = false;
    SynthParams synth;
    TrainArgs train_args, eval_args;
    GenerateArgs gen;
    EvaluateArgs eval;
  };
  auto s = std::make_shared<State>();
  std::vector<Command> out;

  auto* info = app.add_subcommand("info", "describe a rig (BVH, glTF or GLB): joints, channels, frames, rate, height, units");
  info->add_option("file", s->info_file, "BVH, glTF or GLB file")->required();
  info->add_option("--json", g.json_path, "write the description as JSON");
  info->add_flag("--map", s->info_map,
                 "print the body map instead of the joint table: each joint's role, side and why (docs/BODYMAP.md)");

  auto* synth = app.add_subcommand("synth", "write procedural walk clips on varied humanoid rigs");
  synth->add_option("--out", s->synth_out, "output folder")->required();
  synth->add_option("--rigs", s->synth.rigs, "number of clips")->check(at_least(1, 1000000));
  synth->add_option("--seed", s->synth.seed, "seed (same seed, same bytes)");
  synth->add_option("--seconds", s->synth.seconds, "length of each walk")->check(above(0, 3600));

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
  gen->add_option("--fps", s->gen.fps, "frame rate of the written walk (walk models; default: the model's)")
      ->check(CLI::IsMember({24, 30, 60, 120}))
      ->default_str("");
  gen->add_option("--preview", s->gen.preview, "also write a preview page of the walk (HTML, opens in any browser)");
  auto* frames = gen->add_option("--frames", s->gen.frames, "frames to write (default: one cycle, or the paper model's T)")
                     ->check(at_least(1, 10000000))
                     ->default_str("");
  gen->add_option("--cycles", s->gen.cycles, "gait cycles to write, the last flowing into the first (walk models; default 1)")
      ->check(at_least(1, 100000))
      ->default_str("")
      ->excludes(frames);
  gen->add_flag("--in-place", s->gen.in_place, "no horizontal root travel (walk models; as --root-motion none)");
  gen->add_option("--root-motion", s->gen.root_motion,
                  "which joint carries the travel (walk models): auto (as the rig's own motion does, else a ground "
                  "root, else the hips; docs/RIGS.md), root, hips or none (in place)")
      ->check(CLI::IsMember({"auto", "root", "hips", "none"}));
  gen->add_option("--plots", s->gen.plots,
                  "with a rig that has its own walk: write a side-view strip and foot heights (PNG) into this folder "
                  "(walk models)");
  gen->add_flag("--no-plant", s->gen.no_plant, "keep the predicted root path and height, feet unplanted (walk models)");
  gen->add_option("--speed", s->gen.pace.speed,
                  "walking speed in m/s for a 1.70 m body, within the training walks' range (walk models; the pose is "
                  "the one learned for that speed)")
      ->check(CLI::PositiveNumber)
      ->default_str("");
  gen->add_option("--cadence", s->gen.pace.cadence,
                  "steps per minute, within the training walks' range (walk models; with --speed: both)")
      ->check(CLI::PositiveNumber)
      ->default_str("");
  gen->add_option("--map", s->gen.map, "a body map (JSON, docs/BODYMAP.md) setting joints' roles by name");
  gen->add_option("--json", g.json_path, "write a summary as JSON (with the body map used)");
  add_backend(gen, g);

  auto* eval = app.add_subcommand("evaluate", "split, train, score held-out clips (and other rig families) against baselines");
  s->eval_args.add(eval, true);
  eval->add_option("--model", s->eval.model, "score this model on every clip given instead of splitting");
  eval->add_option("--split", s->eval.split, "share of clips (or subjects) for training")->check(above(0, 0.999));
  eval->add_option("--seed", s->eval.seed, "seed of the split");
  eval->add_option("--by", s->eval.by, "split by subject or clip (default: subject, or clip with --paper)")
      ->check(CLI::IsMember({"auto", "subject", "clip"}));
  eval->add_option("--family", s->eval.families,
                   "a folder of another skeleton family, scored with a model trained on every --data clip (repeatable)");
  eval->add_option("--json", g.json_path, "write the scores as JSON");
  add_backend(eval, g);

  out.push_back({info, [s, &g] { return cmd_info(s->info_file, g.json_path, s->info_map); }});
  out.push_back({synth, [s] { return cmd_synth(s->synth_out, s->synth); }});
  out.push_back({train, [s, &g] { return cmd_train(s->train_args, s->model_out, g); }});
  out.push_back({gen, [s, &g] { return cmd_generate_rigs(s->gen, g); }});
  out.push_back({eval, [s, &g] { return cmd_evaluate(s->eval_args, s->eval, g); }});
  return out;
}

}  // namespace anyrig::cli
