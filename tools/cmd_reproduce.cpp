// anyrig reproduce: the paper's tables on real clips, beside its numbers, with its figures.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "cli.hpp"
#include "compute/compute.hpp"
#include "evaluation/reproduce.hpp"
#include "report_json.hpp"

namespace anyrig::cli {

namespace {

struct Row {
  std::string label;
  double paper;  // NaN: the paper has no figure
  double ours, ours_sd, rotation, rotation_sd;  // sd NaN: a single number
};

std::string num(double v, int digits = 4) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

void print_table(const std::string& title, const std::string& metric, const std::vector<Row>& rows, bool rotation) {
  double pw = 0, ow = 0;
  for (const Row& r : rows) {
    if (std::isfinite(r.paper)) pw = std::max(pw, r.paper);
    if (std::isfinite(r.ours)) ow = std::max(ow, r.ours);
  }
  std::printf("\n%s\n", title.c_str());
  std::printf("  %-58s %9s %7s %17s %7s", "", "paper", "ratio", metric.c_str(), "ratio");
  if (rotation) std::printf(" %18s", "rotation (deg)");
  std::printf("\n");
  for (const Row& r : rows) {
    std::string ours = num(r.ours);
    if (std::isfinite(r.ours_sd)) ours += " +- " + num(r.ours_sd, 3);
    std::printf("  %-58s %9s %7s %17s %7s", r.label.c_str(), num(r.paper).c_str(),
                std::isfinite(r.paper) && pw > 0 ? num(r.paper / pw, 3).c_str() : "-", ours.c_str(),
                ow > 0 && std::isfinite(r.ours) ? num(r.ours / ow, 3).c_str() : "-");
    if (rotation) {
      std::string rot = num(r.rotation, 2);
      if (std::isfinite(r.rotation_sd)) rot += " +- " + num(r.rotation_sd, 2);
      std::printf(" %18s", rot.c_str());
    }
    std::printf("\n");
  }
}

constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

Row fit_row(const std::string& label, double paper, const Scores& s) {
  return {label, paper, s.dtw_translation, kNone, s.dtw_rotation, kNone};
}
Row cv_row(const std::string& label, double paper, const Summary& s, bool show_sd) {
  return {label, paper, s.mean, show_sd ? s.sd : kNone, s.rotation_mean, show_sd ? s.rotation_sd : kNone};
}

void print_heading(const ReproduceReport& r, double fps) {
  std::printf("anyrig reproduce: %d clips of %d subjects, %d joints, T = %d frames at %.4g fps, k = %d\n", r.clips,
              r.subjects, r.joints, r.frames, fps, r.k);
  std::printf("gradient descent alpha %g, %d iterations; backend %s\n", r.alpha, r.iterations, r.backend.c_str());
  std::printf("errors: mean over joints of the DTW distance D(T,T); translation in normalised units (height 1),\n"
              "rotation in degrees. \"ratio\": each row over its table's worst row.\n"
              "\"with curve\" is reported in both readings: (A) the curve in the clustering only; (B) the curve\n"
              "in the clustering and, unscaled, among the regression inputs.\n");
}

void print_regression(const ReproduceReport& r, const PaperNumbers& P) {
  print_table("1. Linear regression: average DTW error of the fit (every clip, in sample)", "translation",
              {fit_row("Clusters (without curve)", P.regression_clusters_no_curve, r.fit_no_curve),
               fit_row("Clusters (with curve) (A) curve in clustering only", P.regression_clusters_with_curve,
                       r.fit_curve_clustering),
               fit_row("Clusters (with curve) (B) curve in clustering + inputs", P.regression_clusters_with_curve,
                       r.fit_curve_inputs),
               fit_row("All points (k = 1)", P.regression_all_points, r.fit_all_points),
               fit_row("  as new rigs: clusters (without curve)", kNone, r.fit_no_curve_as_new),
               fit_row("  as new rigs: clusters (with curve) (A)", kNone, r.fit_curve_clustering_as_new),
               fit_row("  as new rigs: clusters (with curve) (B)", kNone, r.fit_curve_inputs_as_new)},
              true);
  std::printf("  (\"as new rigs\": the same fits, each joint assigned on its rig features alone, its curve unknown)\n");
}

void print_clustering(const ReproduceReport& r, const PaperNumbers& P) {
  print_table("2. Clustering: range/spread (mean distance inside clusters / between centroids)", "ours",
              {{"All features (" + std::to_string(r.q_all.dims) + " dims)", P.clustering_all_features, r.q_all.ratio,
                kNone, kNone, kNone},
               {"Absolute position (" + std::to_string(r.q_position.dims) + " dims)", P.clustering_position,
                r.q_position.ratio, kNone, kNone, kNone},
               {"All features + animation curve (" + std::to_string(r.q_all_curve.dims) + " dims)",
                P.clustering_all_features_curve, r.q_all_curve.ratio, kNone, kNone, kNone},
               {"Animation curve (" + std::to_string(r.q_curve.dims) + " dims)", P.clustering_curve, r.q_curve.ratio,
                kNone, kNone, kNone}},
              false);
  std::printf("  (clusters non-empty / of one joint: all %d/%d, position %d/%d, all+curve %d/%d, curve %d/%d)\n",
              r.q_all.clusters, r.q_all.singletons, r.q_position.clusters, r.q_position.singletons,
              r.q_all_curve.clusters, r.q_all_curve.singletons, r.q_curve.clusters, r.q_curve.singletons);
  std::printf("  (purity, share of joints whose cluster's commonest joint name / clip is theirs: all %.2f / %.2f, "
              "position %.2f / %.2f, all+curve %.2f / %.2f, curve %.2f / %.2f)\n",
              r.q_all.name_purity, r.q_all.clip_purity, r.q_position.name_purity, r.q_position.clip_purity,
              r.q_all_curve.name_purity, r.q_all_curve.clip_purity, r.q_curve.name_purity, r.q_curve.clip_purity);
  print_table("2b. The same on unstandardised features (not in the paper's text; a reading of it)", "ours",
              {{"All features", P.clustering_all_features, r.q_raw_all.ratio, kNone, kNone, kNone},
               {"Absolute position", P.clustering_position, r.q_raw_position.ratio, kNone, kNone, kNone},
               {"All features + animation curve", P.clustering_all_features_curve, r.q_raw_all_curve.ratio, kNone,
                kNone, kNone},
               {"Animation curve", P.clustering_curve, r.q_raw_curve.ratio, kNone, kNone, kNone}},
              false);
}

void print_cross_validation(const ReproduceReport& r, const PaperNumbers& P) {
  const bool sd = r.seeds > 1;
  const std::string cv = "3. Cross-validation: 80/20 by clip, " + std::to_string(r.seeds) + " seed(s) from " +
                         std::to_string(r.first_seed) + ", mean" + (sd ? " +- sd" : "");
  print_table(cv, "translation",
              {cv_row("All features", P.cv_all_features, r.cv_all, sd),
               cv_row("All features + animation curve (A)", P.cv_all_features_curve, r.cv_all_curve_clustering, sd),
               cv_row("All features + animation curve (B)", P.cv_all_features_curve, r.cv_all_curve_inputs, sd),
               cv_row("Animation curve (A) (regression: bias only)", P.cv_curve, r.cv_curve_clustering, sd),
               cv_row("Animation curve (B) (regression: curve + bias)", P.cv_curve, r.cv_curve_inputs, sd)},
              true);
}

// 4a-4c: baselines on the same splits, leave subjects out, gradient descent against the exact solve.
void print_beyond_the_paper(const ReproduceReport& r) {
  const bool sd = r.seeds > 1;
  print_table("4a. Beyond the paper: baselines on the same splits by clip", "translation",
              {cv_row("Method (all features, clusters, gradient descent)", kNone, r.cv_all, sd),
               cv_row("All points (k = 1)", kNone, r.cv_all_points, sd),
               cv_row("Nearest training joint (standardised rig features)", kNone, r.cv_nearest, sd),
               cv_row("Mean walk of training joints of the same depth", kNone, r.cv_depth_mean, sd)},
              true);
  std::string held;
  for (std::size_t s = 0; s < r.lso_test_subjects.size(); ++s) {
    held += (s ? "; " : "");
    for (std::size_t i = 0; i < r.lso_test_subjects[s].size(); ++i)
      held += (i ? "," : "") + r.lso_test_subjects[s][i];
  }
  print_table("4b. Leave subjects out: 80/20 of the " + std::to_string(r.subjects) +
                  " subjects (held out: " + held + ")",
              "translation",
              {cv_row("Method (all features)", kNone, r.lso_all, sd),
               cv_row("All points (k = 1)", kNone, r.lso_all_points, sd),
               cv_row("Nearest training joint", kNone, r.lso_nearest, sd),
               cv_row("Mean walk of training joints of the same depth", kNone, r.lso_depth_mean, sd)},
              true);
  print_table("4c. Gradient descent against the exact solve, same clusters (all features)", "translation",
              {fit_row("Fit, gradient descent", kNone, r.fit_no_curve),
               fit_row("Fit, exact solve", kNone, r.fit_exact),
               cv_row("Cross-validation, gradient descent", kNone, r.cv_all, sd),
               cv_row("Cross-validation, exact solve", kNone, r.cv_exact, sd),
               fit_row("Fit, reading B, gradient descent", kNone, r.fit_curve_inputs),
               fit_row("Fit, reading B, exact solve", kNone, r.fit_curve_inputs_exact)},
              true);
  std::printf("  cost (mean (x.theta - y)^2 / 2): all features gd %.6g, exact %.6g; reading B gd %.6g, exact %.6g\n",
              r.cost_gd, r.cost_exact, r.cost_curve_inputs_gd, r.cost_curve_inputs_exact);
  std::printf("  reading B: largest curvature %.4g, so alpha must stay below %.4g (alpha %g)%s; wide gd: %s\n",
              r.curvature_curve_inputs, r.alpha_bound_curve_inputs, r.alpha, r.curve_inputs_diverged ? ": DIVERGED" : "",
              r.wide_gd.c_str());
}

void print_notes(const ReproduceReport& r) {
  std::printf("\nThe paper's orderings on these data:\n");
  for (const auto& n : r.notes) std::printf("  %s\n", n.c_str());
}

json summary_json(const Summary& s) {
  json t = json::array(), r = json::array();
  for (double v : s.translation) t.push_back(finite_or_null(v));
  for (double v : s.rotation) r.push_back(finite_or_null(v));
  return {{"mean", finite_or_null(s.mean)},
          {"sd", finite_or_null(s.sd)},
          {"rotation_mean", finite_or_null(s.rotation_mean)},
          {"rotation_sd", finite_or_null(s.rotation_sd)},
          {"per_seed", t},
          {"rotation_per_seed", r},
          {"diverged", s.diverged}};
}

json quality_json(const ClusterQuality& q) {
  return {{"ratio", q.ratio}, {"within", q.within}, {"between", q.between}, {"clusters", q.clusters},
          {"singletons", q.singletons}, {"empty", q.empty}, {"dims", q.dims}, {"kmeans_iterations", q.iterations},
          {"kmeans_converged", q.converged}, {"name_purity", q.name_purity}, {"clip_purity", q.clip_purity}};
}

json scores(const Scores& s) { return scores_json(s, ScoresKeys::reproduce); }

json regression_json(const ReproduceReport& r) {
  json with_curve = scores(r.fit_curve_clustering);
  with_curve["reading"] = "curve in the clustering only (the top-level numbers)";
  with_curve["clustering_only"] = scores(r.fit_curve_clustering);
  with_curve["clustering_and_inputs"] = scores(r.fit_curve_inputs);
  with_curve["clustering_and_inputs"]["diverged"] = r.curve_inputs_diverged;
  with_curve["clustering_and_inputs_exact_solve"] = scores(r.fit_curve_inputs_exact);
  with_curve["clustering_only_assigned_as_new_rig"] = scores(r.fit_curve_clustering_as_new);
  with_curve["clustering_and_inputs_assigned_as_new_rig"] = scores(r.fit_curve_inputs_as_new);
  json no_curve = scores(r.fit_no_curve);
  no_curve["assigned_as_new_rig"] = scores(r.fit_no_curve_as_new);
  return {{"clusters_no_curve", no_curve}, {"clusters_with_curve", with_curve}, {"all_points", scores(r.fit_all_points)}};
}

json clustering_json(const ReproduceReport& r) {
  return {{"all_features", quality_json(r.q_all)},
          {"position", quality_json(r.q_position)},
          {"all_features_curve", quality_json(r.q_all_curve)},
          {"curve", quality_json(r.q_curve)},
          {"unstandardised", {{"all_features", quality_json(r.q_raw_all)},
                              {"position", quality_json(r.q_raw_position)},
                              {"all_features_curve", quality_json(r.q_raw_all_curve)},
                              {"curve", quality_json(r.q_raw_curve)}}}};
}

json cross_validation_json(const ReproduceReport& r) {
  const auto both = [&](const Summary& a, const Summary& b) {
    json x = summary_json(a);
    x["reading"] = "curve in the clustering only (the top-level numbers)";
    x["clustering_only"] = summary_json(a);
    x["clustering_and_inputs"] = summary_json(b);
    return x;
  };
  return {{"all_features", summary_json(r.cv_all)},
          {"all_features_curve", both(r.cv_all_curve_clustering, r.cv_all_curve_inputs)},
          {"curve", both(r.cv_curve_clustering, r.cv_curve_inputs)},
          {"split", r.split},
          {"seeds", r.seeds},
          {"first_seed", r.first_seed}};
}

json leave_subjects_out_json(const ReproduceReport& r) {
  json subjects = json::array();
  for (const auto& s : r.lso_test_subjects) subjects.push_back(s);
  return {{"all_features", summary_json(r.lso_all)},
          {"all_points", summary_json(r.lso_all_points)},
          {"nearest_joint", summary_json(r.lso_nearest)},
          {"depth_mean", summary_json(r.lso_depth_mean)},
          {"held_out_subjects", subjects},
          {"subjects", r.subjects}};
}

json gd_vs_exact_json(const ReproduceReport& r) {
  return {{"fit", {{"gd", scores(r.fit_no_curve)}, {"exact", scores(r.fit_exact)}}},
          {"cost", {{"gd", finite_or_null(r.cost_gd)}, {"exact", finite_or_null(r.cost_exact)}}},
          {"cross_validation", {{"gd", summary_json(r.cv_all)}, {"exact", summary_json(r.cv_exact)}}},
          {"curve_inputs_cost",
           {{"gd", finite_or_null(r.cost_curve_inputs_gd)}, {"exact", finite_or_null(r.cost_curve_inputs_exact)}}},
          {"curve_inputs_max_curvature", r.curvature_curve_inputs},
          {"curve_inputs_alpha_bound",
           r.alpha_bound_curve_inputs > 0 ? json(r.alpha_bound_curve_inputs) : json(nullptr)}};
}

json paper_json(const PaperNumbers& paper) {
  return {{"regression", {{"clusters_no_curve", paper.regression_clusters_no_curve},
                          {"clusters_with_curve", paper.regression_clusters_with_curve},
                          {"all_points", paper.regression_all_points}}},
          {"clustering", {{"all_features", paper.clustering_all_features},
                          {"position", paper.clustering_position},
                          {"all_features_curve", paper.clustering_all_features_curve},
                          {"curve", paper.clustering_curve}}},
          {"cross_validation", {{"all_features", paper.cv_all_features},
                                {"all_features_curve", paper.cv_all_features_curve},
                                {"curve", paper.cv_curve}}}};
}

// {"regression", "clustering", "cross_validation", "leave_subjects_out", "baselines",
// "gd_vs_exact", "units", "paper", "config", "notes"}
json reproduce_json(const ReproduceReport& r) {
  json j;
  j["regression"] = regression_json(r);
  j["clustering"] = clustering_json(r);
  j["cross_validation"] = cross_validation_json(r);
  j["leave_subjects_out"] = leave_subjects_out_json(r);
  j["baselines"] = {{"all_features", summary_json(r.cv_all)},
                    {"all_points", summary_json(r.cv_all_points)},
                    {"nearest_joint", summary_json(r.cv_nearest)},
                    {"depth_mean", summary_json(r.cv_depth_mean)},
                    {"splits", "the cross-validation splits by clip"}};
  j["gd_vs_exact"] = gd_vs_exact_json(r);
  j["units"] =
      "DTW distance D(T,T) (sum of per-frame Euclidean distances along the warping path), mean over joints: "
      "\"translation\", \"mean\", \"sd\" in normalised units (reference-pose height 1.0); \"rotation\", "
      "\"rotation_mean\", \"rotation_sd\" in degrees; clustering ratios are unitless";
  j["paper"] = paper_json(PaperNumbers{});
  j["config"] = {{"clips", r.clips}, {"joints", r.joints}, {"frames", r.frames}, {"k", r.k},
                 {"subjects", r.subjects}, {"alpha", r.alpha}, {"iterations", r.iterations},
                 {"backend", r.backend}, {"wide_gd", r.wide_gd}, {"seconds", json(r.seconds)}};
  j["notes"] = r.notes;
  return j;
}

int cmd_reproduce(const std::vector<std::string>& data, const ReproduceOptions& opt, double fps, bool no_heading,
                  const std::string& plots, const std::string& backend, int device, const std::string& json_path) {
  opt.check();
  ClipOptions co;
  co.fps = fps;
  co.heading = !no_heading;
  co.check();
  std::string chosen;
  auto compute = make_compute(backend, device, &chosen);
  progress(chosen);
  const std::vector<Clip> clips = load(data, co);
  ReproduceOptions o = opt;
  o.figures = !plots.empty();
  const ReproduceReport r = reproduce(clips, o, *compute, progress);
  const PaperNumbers paper;
  print_heading(r, fps);
  print_regression(r, paper);
  print_clustering(r, paper);
  print_cross_validation(r, paper);
  print_beyond_the_paper(r);
  print_notes(r);
  if (!plots.empty()) {
    for (const auto& p : write_reproduce_figures(plots, r.figures)) progress("wrote " + p);
  }
  write_json(json_path, reproduce_json(r));
  return 0;
}

}  // namespace

std::vector<Command> add_reproduce_command(CLI::App& app, Globals& g) {
  struct State {
    std::vector<std::string> data;
    ReproduceOptions opt;
    double fps = 30.0;
    bool no_heading = false;
    std::string plots;
  };
  auto s = std::make_shared<State>();
  auto* rep = app.add_subcommand("reproduce", "the paper's experiments on real clips, beside its numbers");
  rep->add_option("--data", s->data, "BVH files or folders (the paper: CMU walks, ../shared/data/cmu-walk)")
      ->required()
      ->expected(1, -1);
  rep->add_option("--seeds", s->opt.seeds, "80/20 splits to average over");
  rep->add_option("--seed", s->opt.seed, "the first seed");
  rep->add_option("--split", s->opt.split, "share of clips (subjects) for training");
  rep->add_option("--frames", s->opt.frames, "common length T (default: the shortest clip)");
  rep->add_option("--fps", s->fps, "common frame rate (the paper's 30)");
  rep->add_option("--k", s->opt.k, "clusters (default: the largest joint count)");
  rep->add_option("--alpha", s->opt.regression.alpha, "gradient descent learning rate");
  rep->add_option("--iters", s->opt.regression.iterations, "gradient descent iterations");
  rep->add_option("--wide-gd", s->opt.wide_gd,
                  "reading B's wide regressions: closed-form (the same iterations, evaluated exactly) or backend");
  rep->add_flag("--no-heading", s->no_heading, "keep each clip's own walking direction");
  rep->add_option("--plots", s->plots, "folder for the PNG figures (Fig. 1/5, 3, 4)");
  rep->add_option("--json", g.json_path, "write the tables as JSON");
  add_backend(rep, g);
  return {{rep, [s, &g] {
             return cmd_reproduce(s->data, s->opt, s->fps, s->no_heading, s->plots, g.backend, g.device, g.json_path);
           }}};
}

}  // namespace anyrig::cli
