// anyrig reproduce: the paper's tables on real clips, beside its numbers, with its figures.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cli.hpp"
#include "compute/compute.hpp"
#include "evaluation/reproduce.hpp"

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
  const PaperNumbers P;
  const bool sd = r.seeds > 1;

  std::printf("anyrig reproduce: %d clips of %d subjects, %d joints, T = %d frames at %.4g fps, k = %d\n", r.clips,
              r.subjects, r.joints, r.frames, fps, r.k);
  std::printf("gradient descent alpha %g, %d iterations; backend %s\n", r.alpha, r.iterations, r.backend.c_str());
  std::printf("errors: mean over joints of the DTW distance D(T,T); translation in normalised units (height 1),\n"
              "rotation in degrees. \"ratio\": each row over its table's worst row.\n"
              "\"with curve\" is reported in both readings: (A) the curve in the clustering only; (B) the curve\n"
              "in the clustering and, unscaled, among the regression inputs.\n");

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
  const std::string cv = "3. Cross-validation: 80/20 by clip, " + std::to_string(r.seeds) + " seed(s) from " +
                         std::to_string(r.first_seed) + ", mean" + (sd ? " +- sd" : "");
  print_table(cv, "translation",
              {cv_row("All features", P.cv_all_features, r.cv_all, sd),
               cv_row("All features + animation curve (A)", P.cv_all_features_curve, r.cv_all_curve_clustering, sd),
               cv_row("All features + animation curve (B)", P.cv_all_features_curve, r.cv_all_curve_inputs, sd),
               cv_row("Animation curve (A) (regression: bias only)", P.cv_curve, r.cv_curve_clustering, sd),
               cv_row("Animation curve (B) (regression: curve + bias)", P.cv_curve, r.cv_curve_inputs, sd)},
              true);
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
              r.curvature_curve_inputs, r.curvature_curve_inputs > 0 ? 2.0 / r.curvature_curve_inputs : 0.0, r.alpha,
              r.curve_inputs_diverged ? ": DIVERGED" : "", r.wide_gd.c_str());
  std::printf("\nThe paper's orderings on these data:\n");
  for (const auto& n : r.notes) std::printf("  %s\n", n.c_str());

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
