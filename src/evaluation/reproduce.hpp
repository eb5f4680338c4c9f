// The paper's experiments (V-A, V-B, V-C) on real clips, beside its numbers, and what it did
// not measure: leave-subjects-out error, baselines, gradient descent against the exact solve.
// Built from the public stages (joint table, standardiser, k-means, cluster Gram statistics,
// gradient descent, exact solve, DTW scores); docs/REPRODUCTION.md says how each number is
// computed.
#pragma once
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "evaluation/evaluate.hpp"
#include "evaluation/plot.hpp"

namespace anyrig {

struct ReproduceOptions {
  int seeds = 5;                 ///< 80/20 splits to average over (seeds seed, seed+1, ...)
  std::uint64_t seed = 1;        ///< the first seed
  double split = 0.8;            ///< share of clips (or subjects) for training
  int frames = 0;                ///< T; 0: the shortest clip
  int k = 0;                     ///< 0: the largest joint count (the paper's)
  RegressionOptions regression;  ///< alpha and iterations of gradient descent (solver unused)
  /// How gradient descent runs for the wide regressions of the "curve in the inputs" reading
  /// (about 190 inputs): "closed-form" evaluates the same `iterations` steps from theta = 0 in
  /// closed form, V diag((1 - (1 - alpha l)^N) / l) V^T B, which equals the iteration exactly;
  /// "backend" runs the iteration on the compute backend (minutes on a CPU).
  std::string wide_gd = "closed-form";
  bool figures = true;           ///< collect the data of the figures
  void check() const;            ///< throws std::invalid_argument
};

/// Range/spread of a clustering: mean pairwise distance inside clusters (clusters of two or
/// more joints, averaged over clusters) over the mean pairwise distance between centroids
/// (of non-empty clusters), in the clustering's own standardised space.
struct ClusterQuality {
  double within = 0, between = 0, ratio = 0;
  int clusters = 0;    ///< non-empty clusters
  int singletons = 0;  ///< clusters of one joint (no pair: left out of `within`)
  int empty = 0;       ///< clusters that lost every joint (left out of both)
  int dims = 0;        ///< dimensions of the clustering space
  int iterations = 0;
  bool converged = false;
  /// Share of joints whose cluster's most common joint name (clip) is their own: near 1 when
  /// clusters gather one joint across skeletons (name), or the joints of one clip (clip).
  double name_purity = 0, clip_purity = 0;
};
ClusterQuality cluster_quality(const RowMatrix& points, const std::vector<int>& labels, const RowMatrix& centroids);

/// Mean and sample standard deviation over seeds of the translation and rotation errors.
struct Summary {
  std::vector<double> translation, rotation;  ///< one per split
  double mean = 0, sd = 0, rotation_mean = 0, rotation_sd = 0;
  bool diverged = false;
  void add(const Scores& s);
  void finish();
};

/// Gradient descent from theta = 0 for `iterations` steps of theta <- theta - alpha (G theta - B),
/// in closed form per cluster (an empty cluster gets zeros). `max_curvature`, when given,
/// receives the largest eigenvalue of any G.
std::vector<RowMatrix> gd_closed_form(const std::vector<ClusterGram>& grams, double alpha, int iterations,
                                      double* max_curvature = nullptr);

struct ReproduceFigures {
  bool present = false;
  CurveFigure curves;      ///< Fig. 1 / Fig. 5
  ClusterFigure clusters;  ///< Fig. 3
  PoseFigure poses;        ///< Fig. 4
};

struct ReproduceReport {
  int clips = 0, joints = 0, frames = 0, k = 0, subjects = 0, seeds = 0;
  std::uint64_t first_seed = 1;
  double split = 0.8, alpha = 0.01;
  int iterations = 1000;
  std::string backend, wide_gd;

  // 1. Linear regression: error of the fit on every clip (in sample).
  Scores fit_no_curve;          ///< clusters on the rig features
  Scores fit_curve_clustering;  ///< reading A: clusters on rig features + curve; regression on rig features
  Scores fit_curve_inputs;      ///< reading B: the same clusters; regression on rig features + raw curve
  Scores fit_all_points;        ///< k = 1
  Scores fit_exact;             ///< clusters on the rig features, exact solve
  Scores fit_curve_inputs_exact;  ///< reading B with the exact solve
  /// The same three fits scored with each training joint assigned as a new rig would be: the
  /// nearest cluster on the rig features alone, reading B's curve input its cluster's mean.
  Scores fit_no_curve_as_new, fit_curve_clustering_as_new, fit_curve_inputs_as_new;
  /// Mean (x.theta - y)^2 / 2 over every training target value.
  double cost_gd = 0, cost_exact = 0, cost_curve_inputs_gd = 0, cost_curve_inputs_exact = 0;
  double curvature_curve_inputs = 0;  ///< the largest eigenvalue of any cluster's G in reading B
  /// 2 / curvature_curve_inputs: gradient descent on reading B diverges from this alpha on; 0
  /// when no cluster has curvature.
  double alpha_bound_curve_inputs = 0;
  bool curve_inputs_diverged = false;

  // 2. Clustering quality on every clip.
  ClusterQuality q_all, q_position, q_all_curve, q_curve;
  /// The same four clusterings on unstandardised features (heights, integers, raw curves).
  ClusterQuality q_raw_all, q_raw_position, q_raw_all_curve, q_raw_curve;

  // 3. Cross-validation, 80/20 by clip, over seeds.
  Summary cv_all, cv_all_curve_clustering, cv_all_curve_inputs, cv_curve_clustering, cv_curve_inputs;

  // 4. Beyond the paper: baselines on the same splits, the exact solve, leave subjects out.
  Summary cv_all_points, cv_nearest, cv_depth_mean, cv_exact;
  Summary lso_all, lso_all_points, lso_nearest, lso_depth_mean;
  std::vector<std::vector<std::string>> lso_test_subjects;  ///< per seed

  std::vector<std::string> notes;  ///< things worth saying beside the tables
  std::map<std::string, double> seconds;
  ReproduceFigures figures;
};

/// Runs every experiment on `clips` (at least five, from at least two subjects).
ReproduceReport reproduce(const std::vector<Clip>& clips, const ReproduceOptions& options, Compute& compute,
                          const Progress& progress = {});

/// The paper's figures, by the keys of the JSON report.
struct PaperNumbers {
  double regression_clusters_no_curve = 9.8082, regression_clusters_with_curve = 48.2566,
         regression_all_points = 92.1183;
  double clustering_all_features = 0.1612, clustering_position = 0.2739, clustering_all_features_curve = 0.8913,
         clustering_curve = 2.1061;
  double cv_all_features = 11.3739, cv_all_features_curve = 51.5409, cv_curve = 78.9163;
};

/// Writes fig1_curves_true_vs_generated.png, fig3_clusters.png and fig4_poses.png into `dir`
/// (created when missing); returns their paths.
std::vector<std::string> write_reproduce_figures(const std::string& dir, const ReproduceFigures& f);

}  // namespace anyrig
