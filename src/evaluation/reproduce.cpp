#include "evaluation/reproduce.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>

#include "evaluation/dtw.hpp"
#include "core/error.hpp"
#include "learning/kmeans.hpp"
#include "learning/regression.hpp"

namespace anyrig {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kWideInputs = 16;  // regressions wider than this use ReproduceOptions::wide_gd

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

enum class Solver { gradient_descent, exact };

// One row of a feature study: what the clustering sees and what the regression takes.
struct Variant {
  bool rig = true;             // rig features (position, offset, depth, children)
  bool position_only = false;  // of the rig features only the position (clustering study)
  bool curve = false;          // the translation curve (3T, standardised) in the clustering
  bool curve_inputs = false;   // reading B: the raw curve also among the regression inputs
  int k = 0;                   // 0: the reproduction's k; 1: all points
  Solver solver = Solver::gradient_descent;
};

// The rows of the studies; the default clusters on the rig features and fits by gradient descent.
const Variant kNoCurve{};
const Variant kPosition{.position_only = true};
const Variant kRigCurve{.curve = true};                              // reading A
const Variant kRigCurveInputs{.curve = true, .curve_inputs = true};  // reading B
const Variant kRigCurveInputsExact{.curve = true, .curve_inputs = true, .solver = Solver::exact};
const Variant kCurve{.rig = false, .curve = true};
const Variant kCurveInputs{.rig = false, .curve = true, .curve_inputs = true};
const Variant kAllPoints{.k = 1};
const Variant kExact{.solver = Solver::exact};

// What every experiment shares: the options, the backend, the progress lines and T.
struct Study {
  const ReproduceOptions& o;
  Compute& compute;
  const Progress& progress;
  int T = 0;  // the common length of every clip's curves

  void say(const std::string& line) const {
    if (progress) progress(line);
  }
  Scores score(const std::vector<RowMatrix>& curves, const std::vector<Clip>& clips) const {
    return score_curves(curves, clips, T, compute);
  }
};

// The joint table of a set of clips with every feature the experiments use, standardised once.
struct Prepared {
  const std::vector<Clip>* clips = nullptr;
  JointTable table;
  Standardiser rig_std, curve_std;
  RowMatrix zrig;    // rows x 8, standardised rig features
  RowMatrix zcurve;  // rows x 3T, standardised translation curves
  std::vector<std::string> names;
  std::vector<int> first_row;  // first table row of each clip
};

Prepared prepare(const std::vector<Clip>& clips, int T) {
  Prepared p;
  p.clips = &clips;
  FeatureSet all;
  all.curve = true;
  p.table = build_joint_table(clips, all, T);
  p.rig_std = Standardiser::fit(p.table.rig);
  p.zrig = p.rig_std.apply(p.table.rig);
  p.curve_std = Standardiser::fit(p.table.curve);
  p.zcurve = p.curve_std.apply(p.table.curve);
  int r = 0;
  for (const Clip& c : clips) {
    p.names.push_back(c.source);
    p.first_row.push_back(r);
    r += c.rig.skeleton.size();
  }
  return p;
}

RowMatrix hcat(const std::vector<const RowMatrix*>& parts, Eigen::Index rows) {
  Eigen::Index cols = 0;
  for (const RowMatrix* m : parts) cols += m->cols();
  RowMatrix out(rows, cols);
  Eigen::Index c = 0;
  for (const RowMatrix* m : parts) {
    out.middleCols(c, m->cols()) = *m;
    c += m->cols();
  }
  return out;
}

RowMatrix clustering_points(const Prepared& p, const Variant& v, bool raw = false) {
  std::vector<const RowMatrix*> parts;
  RowMatrix pos;
  const RowMatrix& rig = raw ? p.table.rig : p.zrig;
  if (v.position_only) {
    pos = rig.leftCols(3);
    parts.push_back(&pos);
  } else if (v.rig) {
    parts.push_back(&rig);
  }
  if (v.curve) parts.push_back(raw ? &p.table.curve : &p.zcurve);
  if (parts.empty()) throw std::invalid_argument("reproduce: a variant with no clustering feature");
  return hcat(parts, p.table.rows());
}

// Regression inputs: [standardised rig features if rig][raw curve if curve_inputs][1].
int input_count(const Variant& v, int T) { return (v.rig ? 8 : 0) + (v.curve_inputs ? 3 * T : 0) + 1; }

RowMatrix design(const RowMatrix& zrig, const RowMatrix& curve, const Variant& v, int T) {
  const Eigen::Index rows = zrig.rows();
  RowMatrix x(rows, input_count(v, T));
  int c = 0;
  if (v.rig) x.middleCols(c, 8) = zrig, c += 8;
  if (v.curve_inputs) x.middleCols(c, 3 * T) = curve, c += 3 * T;
  x.col(c).setOnes();
  return x;
}

struct Fit {
  Variant v;
  int T = 0, k = 0;
  Clustering cl;
  RowMatrix points;             // clustering points of the training joints
  RowMatrix X;                  // training design matrix
  std::vector<RowMatrix> theta;
  RowMatrix assign;             // k x 8: where a new joint is assigned (standardised rig features)
  std::vector<bool> assignable;
  RowMatrix curve_means;        // k x 3T: raw mean curve of each cluster (reading B's stand-in)
  double cost = kNaN, exact_cost = kNaN, curvature = 0;
  bool diverged = false;
};

// The clustering points of a variant and their k-means clustering.
struct Clustered {
  RowMatrix points;
  Clustering cl;
};

Clustered cluster_variant(const Prepared& p, const Variant& v, const Study& s, bool raw = false) {
  Clustered c;
  c.points = clustering_points(p, v, raw);
  KMeansOptions ko;
  ko.k = v.k ? v.k : s.o.k;
  c.cl = cluster_joints(c.points, p.table.clip, p.names, ko, s.compute);
  return c;
}

// Every cluster's theta and its cost, the exact solve's cost and the largest curvature of any
// cluster. Gradient descent on a regression wider than kWideInputs runs in closed form unless
// --wide-gd backend. A divergence throws, or with `tolerate_divergence` sets `diverged` and
// makes theta NaN.
void solve_fit(Fit& f, const Prepared& p, const std::vector<ClusterGram>& grams, const Study& s,
               bool tolerate_divergence) {
  const ReproduceOptions& o = s.o;
  const std::vector<RowMatrix> exact = fit_exact(grams, 0.0);
  f.exact_cost = regression_cost(grams, exact);
  if (f.v.solver == Solver::exact) {
    f.theta = exact;
  } else if (f.X.cols() <= kWideInputs || o.wide_gd == "backend") {
    try {
      f.theta = fit_gradient_descent(grams, o.regression, s.compute);
    } catch (const UsageError&) {
      if (!tolerate_divergence) throw;
      f.diverged = true;
    }
  } else {
    f.theta = gd_closed_form(grams, o.regression.alpha, o.regression.iterations, &f.curvature);
    if (o.regression.alpha * f.curvature >= 2.0) {
      if (!tolerate_divergence)
        throw UsageError("gradient descent diverges with --alpha " + std::to_string(o.regression.alpha) +
                         ": a cluster has curvature " + std::to_string(f.curvature) + ", so alpha must stay below " +
                         std::to_string(2.0 / f.curvature));
      f.diverged = true;
    }
  }
  if (f.diverged) {
    f.theta.assign(f.k, RowMatrix::Constant(f.X.cols(), p.table.targets.cols(), kNaN));
  } else {
    fill_empty_clusters(f.theta, grams, f.cl.centroids);
    f.cost = regression_cost(grams, f.theta);
  }
  if (f.curvature == 0)
    for (const auto& g : grams)
      if (g.rows > 0) {
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(g.gram.G), Eigen::EigenvaluesOnly);
        f.curvature = std::max(f.curvature, es.eigenvalues().maxCoeff());
      }
}

// Where a new joint goes: the nearest centroid on the rig part when the rig features were
// clustered (the project's predict_curves rule); otherwise (curve alone) the cluster whose
// members' mean standardised rig features are nearest. Each cluster's mean raw curve stands in
// for a new joint's unknown curve (reading B); an empty cluster takes its nearest non-empty one's.
void assign_new_joints(Fit& f, const Prepared& p, const std::vector<ClusterGram>& grams) {
  f.assign = RowMatrix::Zero(f.k, 8);
  f.assignable.assign(f.k, false);
  f.curve_means = RowMatrix::Zero(f.k, 3 * f.T);
  std::vector<int> count(f.k, 0);
  for (int r = 0; r < p.table.rows(); ++r) {
    const int c = f.cl.labels[r];
    f.assign.row(c) += p.zrig.row(r);
    f.curve_means.row(c) += p.table.curve.row(r);
    ++count[c];
  }
  for (int c = 0; c < f.k; ++c)
    if (count[c] > 0) {
      f.assign.row(c) /= count[c];
      f.curve_means.row(c) /= count[c];
      f.assignable[c] = true;
    }
  for (int c = 0; c < f.k; ++c)
    if (count[c] == 0) {
      const int b = nearest_nonempty_cluster(grams, f.cl.centroids, c);
      if (b >= 0) f.curve_means.row(c) = f.curve_means.row(b);
    }
  if (f.v.rig && !f.v.position_only) {
    f.assign = f.cl.centroids.leftCols(8);
    f.assignable.assign(f.k, true);
  }
}

Fit fit_variant(const Prepared& p, const Variant& v, const Study& s, bool tolerate_divergence = false) {
  Fit f;
  f.v = v;
  f.T = p.table.frames;
  Clustered c = cluster_variant(p, v, s);
  f.points = std::move(c.points);
  f.cl = std::move(c.cl);
  f.k = static_cast<int>(f.cl.centroids.rows());
  f.X = design(p.zrig, p.table.curve, v, f.T);
  const std::vector<ClusterGram> grams = cluster_grams(f.X, p.table.targets, f.cl.labels, f.k);
  solve_fit(f, p, grams, s, tolerate_divergence);
  assign_new_joints(f, p, grams);
  return f;
}

// The fit on its own training joints: each joint with its own cluster and (reading B) curve.
std::vector<RowMatrix> predict_in_sample(const Fit& f, const Prepared& p) {
  std::vector<RowMatrix> out;
  for (std::size_t ci = 0; ci < p.clips->size(); ++ci) {
    const int n = (*p.clips)[ci].rig.skeleton.size();
    RowMatrix y(n, kChannels * f.T);
    for (int j = 0; j < n; ++j) {
      const int r = p.first_row[ci] + j;
      y.row(j) = f.X.row(r) * f.theta[f.cl.labels[r]];
    }
    out.push_back(std::move(y));
  }
  return out;
}

// New rigs: nearest cluster on the rig features alone; reading B fills the unknown curve with
// its cluster's mean curve.
std::vector<RowMatrix> predict_held_out(const Fit& f, const Prepared& train, const std::vector<Clip>& clips) {
  std::vector<RowMatrix> out;
  FeatureSet rig;
  for (const Clip& c : clips) {
    const RowMatrix z = train.rig_std.apply(rig_features(c.rig, rig));
    RowMatrix y(z.rows(), kChannels * f.T);
    for (Eigen::Index j = 0; j < z.rows(); ++j) {
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (int q = 0; q < f.k; ++q) {
        if (!f.assignable[q]) continue;
        const double d = (f.assign.row(q) - z.row(j)).squaredNorm();
        if (d < best_d) best_d = d, best = q;
      }
      const RowMatrix zj = z.row(j);
      const RowMatrix cj = f.curve_means.row(best);
      const RowMatrix x = design(zj, cj, f.v, f.T);
      y.row(j) = x * f.theta[best];
    }
    out.push_back(std::move(y));
  }
  return out;
}

std::vector<RowMatrix> nearest_joint(const Prepared& train, const std::vector<Clip>& clips) {
  Model m;
  m.rig_std = train.rig_std;
  m.features = FeatureSet{};
  return nearest_joint_curves(m, train.table, clips);
}

// The mean walk of all training joints of the same depth (the nearest depth when none).
std::vector<RowMatrix> depth_mean(const Prepared& train, const std::vector<Clip>& clips) {
  std::map<int, std::pair<Eigen::RowVectorXd, int>> by_depth;
  for (int r = 0; r < train.table.rows(); ++r) {
    auto& e = by_depth[train.table.depth[r]];
    if (e.second == 0) e.first = Eigen::RowVectorXd::Zero(train.table.targets.cols());
    e.first += train.table.targets.row(r);
    ++e.second;
  }
  std::vector<RowMatrix> out;
  for (const Clip& c : clips) {
    RowMatrix y(c.rig.skeleton.size(), train.table.targets.cols());
    for (int j = 0; j < c.rig.skeleton.size(); ++j) {
      const int d = c.rig.skeleton.depth(j);
      int best = by_depth.begin()->first;
      for (const auto& [dd, e] : by_depth)
        if (std::abs(dd - d) < std::abs(best - d)) best = dd;
      const auto& e = by_depth.at(best);
      y.row(j) = e.first / e.second;
    }
    out.push_back(std::move(y));
  }
  return out;
}
void add_purity(ClusterQuality& q, const Prepared& p, const std::vector<int>& labels) {
  std::map<int, std::map<std::string, int>> names;
  std::map<int, std::map<int, int>> clips;
  for (int r = 0; r < p.table.rows(); ++r) {
    const Clip& c = (*p.clips)[p.table.clip[r]];
    ++names[labels[r]][c.rig.skeleton.joints[p.table.joint[r]].name];
    ++clips[labels[r]][p.table.clip[r]];
  }
  int nm = 0, cm = 0;
  for (const auto& [c, m] : names) {
    int best = 0;
    for (const auto& [n, k] : m) best = std::max(best, k);
    nm += best;
  }
  for (const auto& [c, m] : clips) {
    int best = 0;
    for (const auto& [n, k] : m) best = std::max(best, k);
    cm += best;
  }
  q.name_purity = static_cast<double>(nm) / std::max(1, p.table.rows());
  q.clip_purity = static_cast<double>(cm) / std::max(1, p.table.rows());
}

Scores diverged_scores(int joints) {
  Scores s;
  s.dtw_translation = s.dtw_rotation = kNaN;
  s.joints = joints;
  return s;
}

}  // namespace
void ReproduceOptions::check() const {
  if (seeds < 1) throw std::invalid_argument("--seeds must be at least 1");
  if (!(split > 0 && split < 1)) throw std::invalid_argument("--split must lie strictly between 0 and 1");
  if (frames < 0) throw std::invalid_argument("--frames must be positive");
  if (k < 0) throw std::invalid_argument("--k must be positive");
  if (wide_gd != "closed-form" && wide_gd != "backend")
    throw std::invalid_argument("--wide-gd must be closed-form or backend, not '" + wide_gd + "'");
  regression.check();
}

void Summary::add(const Scores& s) {
  translation.push_back(s.dtw_translation);
  rotation.push_back(s.dtw_rotation);
  if (!std::isfinite(s.dtw_translation)) diverged = true;
}

void Summary::finish() {
  auto ms = [](const std::vector<double>& v, double& mean, double& sd) {
    mean = sd = 0;
    if (v.empty()) return;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    if (v.size() > 1) {
      for (double x : v) sd += (x - mean) * (x - mean);
      sd = std::sqrt(sd / static_cast<double>(v.size() - 1));
    }
  };
  ms(translation, mean, sd);
  ms(rotation, rotation_mean, rotation_sd);
}

ClusterQuality cluster_quality(const RowMatrix& points, const std::vector<int>& labels, const RowMatrix& centroids) {
  ClusterQuality q;
  q.dims = static_cast<int>(points.cols());
  const int k = static_cast<int>(centroids.rows());
  std::vector<std::vector<int>> members(k);
  for (std::size_t r = 0; r < labels.size(); ++r) members[labels[r]].push_back(static_cast<int>(r));
  double within_sum = 0;
  int within_n = 0;
  std::vector<int> live;
  for (int c = 0; c < k; ++c) {
    const auto& m = members[c];
    if (m.empty()) {
      ++q.empty;
      continue;
    }
    live.push_back(c);
    if (m.size() == 1) {
      ++q.singletons;
      continue;
    }
    double s = 0;
    long long pairs = 0;
    for (std::size_t a = 0; a < m.size(); ++a)
      for (std::size_t b = a + 1; b < m.size(); ++b, ++pairs) s += (points.row(m[a]) - points.row(m[b])).norm();
    within_sum += s / static_cast<double>(pairs);
    ++within_n;
  }
  q.clusters = static_cast<int>(live.size());
  double between = 0;
  long long pairs = 0;
  for (std::size_t a = 0; a < live.size(); ++a)
    for (std::size_t b = a + 1; b < live.size(); ++b, ++pairs)
      between += (centroids.row(live[a]) - centroids.row(live[b])).norm();
  q.within = within_n ? within_sum / within_n : 0.0;
  q.between = pairs ? between / static_cast<double>(pairs) : 0.0;
  q.ratio = q.between > 0 ? q.within / q.between : kNaN;
  return q;
}

std::vector<RowMatrix> gd_closed_form(const std::vector<ClusterGram>& grams, double alpha, int iterations,
                                      double* max_curvature) {
  std::vector<RowMatrix> out;
  double worst = 0;
  for (const auto& g : grams) {
    const Eigen::Index n = g.gram.G.rows();
    if (g.rows == 0) {
      out.push_back(RowMatrix::Zero(n, g.gram.B.cols()));
      continue;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(g.gram.G)};
    const Eigen::VectorXd& l = es.eigenvalues();
    worst = std::max(worst, l.maxCoeff());
    Eigen::VectorXd f(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double al = alpha * l(i);
      // sum_{s<N} alpha (1 - alpha l)^s, written to stay exact for tiny l
      f(i) = std::abs(al) < 1e-9 ? alpha * iterations * (1.0 - 0.5 * (iterations - 1) * al)
                                 : -std::expm1(iterations * std::log1p(-al)) / l(i);
      if (al >= 1.0) f(i) = (1.0 - std::pow(1.0 - al, iterations)) / l(i);  // log1p undefined past 1
    }
    const Eigen::MatrixXd& V = es.eigenvectors();
    const Eigen::MatrixXd theta = V * f.asDiagonal() * (V.transpose() * Eigen::MatrixXd(g.gram.B));
    out.push_back(theta);
  }
  if (max_curvature) *max_curvature = worst;
  return out;
}

namespace {

// T: `frames` when given, else the shortest clip's length.
int common_frames(const std::vector<Clip>& clips, int frames) {
  if (frames > 0) return frames;
  int T = clips[0].frames;
  for (const Clip& c : clips) T = std::min(T, c.frames);
  return T;
}

// A report with what is run on what filled in; the experiments fill the rest.
ReproduceReport configured_report(const std::vector<Clip>& clips, int subjects, const Study& s) {
  ReproduceReport r;
  r.clips = static_cast<int>(clips.size());
  r.subjects = subjects;
  r.seeds = s.o.seeds;
  r.first_seed = s.o.seed;
  r.split = s.o.split;
  r.alpha = s.o.regression.alpha;
  r.iterations = s.o.regression.iterations;
  r.backend = s.compute.name();
  r.wide_gd = s.o.wide_gd;
  r.frames = s.T;
  return r;
}

// A clustering's range/spread with k-means' iteration count and the purities.
ClusterQuality measured_quality(const Prepared& p, const RowMatrix& points, const Clustering& cl) {
  ClusterQuality q = cluster_quality(points, cl.labels, cl.centroids);
  q.iterations = cl.iterations, q.converged = cl.converged;
  add_purity(q, p, cl.labels);
  return q;
}

// The fits of experiment 1 whose clusterings experiment 2 and Fig. 3 show.
struct InSampleFits {
  Fit no_curve, rig_curve;
};

// 1. Linear regression on every clip, in sample: clusters without the curve, with it in both
// readings (B also by the exact solve), all points, the exact solve; then the first three fits
// with each joint assigned as a new rig would be. Also the costs and curvature of table 4c.
InSampleFits regression_in_sample(const Prepared& all, const Study& s, ReproduceReport& r) {
  const std::vector<Clip>& clips = *all.clips;
  const auto in_sample = [&](const Fit& f) {
    return f.diverged ? diverged_scores(r.joints) : s.score(predict_in_sample(f, all), clips);
  };
  const auto as_new = [&](const Fit& f) {
    return f.diverged ? diverged_scores(r.joints) : s.score(predict_held_out(f, all, clips), clips);
  };
  InSampleFits fits;
  fits.no_curve = fit_variant(all, kNoCurve, s);
  r.k = fits.no_curve.k;
  s.say("fit on every clip: clusters on the rig features (k = " + std::to_string(r.k) + ")");
  r.fit_no_curve = in_sample(fits.no_curve);
  r.cost_gd = fits.no_curve.cost;
  r.cost_exact = fits.no_curve.exact_cost;

  s.say("fit on every clip: clusters on rig features + curve (both readings)");
  fits.rig_curve = fit_variant(all, kRigCurve, s);
  r.fit_curve_clustering = in_sample(fits.rig_curve);
  const Fit inputs = fit_variant(all, kRigCurveInputs, s, true);
  r.curve_inputs_diverged = inputs.diverged;
  r.fit_curve_inputs = in_sample(inputs);
  r.cost_curve_inputs_gd = inputs.cost;
  r.cost_curve_inputs_exact = inputs.exact_cost;
  r.curvature_curve_inputs = inputs.curvature;
  r.alpha_bound_curve_inputs = inputs.curvature > 0 ? 2.0 / inputs.curvature : 0.0;
  r.fit_curve_inputs_exact = in_sample(fit_variant(all, kRigCurveInputsExact, s));

  s.say("fit on every clip: all points, exact solve");
  r.fit_all_points = in_sample(fit_variant(all, kAllPoints, s));
  r.fit_exact = in_sample(fit_variant(all, kExact, s));

  r.fit_no_curve_as_new = as_new(fits.no_curve);
  r.fit_curve_clustering_as_new = as_new(fits.rig_curve);
  r.fit_curve_inputs_as_new = as_new(inputs);
  return fits;
}

// 2. Range/spread on every clip: the two clusterings of experiment 1, position only, the curve
// only, and the same four feature sets unstandardised.
void clustering_quality(const Prepared& all, const InSampleFits& fits, const Study& s, ReproduceReport& r) {
  const auto quality = [&](const Variant& v, bool raw) {
    const Clustered c = cluster_variant(all, v, s, raw);
    return measured_quality(all, c.points, c.cl);
  };
  r.q_all = measured_quality(all, fits.no_curve.points, fits.no_curve.cl);
  r.q_all_curve = measured_quality(all, fits.rig_curve.points, fits.rig_curve.cl);
  s.say("clustering: absolute position only; curve only");
  r.q_position = quality(kPosition, false);
  r.q_curve = quality(kCurve, false);
  s.say("clustering: the same four feature sets unstandardised");
  r.q_raw_all = quality(kNoCurve, true);
  r.q_raw_position = quality(kPosition, true);
  r.q_raw_all_curve = quality(kRigCurve, true);
  r.q_raw_curve = quality(kCurve, true);
}

// Fig. 3: every joint of every clip in its reference pose, coloured by its cluster.
ClusterFigure cluster_figure(const std::vector<Clip>& clips, const std::vector<int>& labels,
                             const ReproduceReport& r) {
  ClusterFigure cf;
  cf.k = r.k;
  for (const Clip& c : clips)
    for (const Vec3& p : c.rig.reference.joints) cf.points.push_back(p);
  cf.labels = labels;
  cf.title = "Fig. 3: k-means clusters of the joints of every training skeleton (reference pose)";
  cf.subtitle = std::to_string(r.clips) + " CMU walks, " + std::to_string(r.joints) + " joints, k = " +
                std::to_string(r.k) + "; features: position, offset, depth, children (standardised)";
  return cf;
}

// Figs. 1/5 and 4: one held-out clip's curves and poses, true beside those that `fit` predicts.
void held_out_figures(const Clip& c, const Fit& fit, const Prepared& train, std::uint64_t seed, const Study& s,
                      ReproduceFigures& figures) {
  const int T = s.T;
  const RowMatrix pred = predict_held_out(fit, train, {c}).front();
  const RowMatrix truth = clip_targets(c, T);
  const Scores sc = s.score({pred}, {c});
  std::ostringstream sub;
  sub.setf(std::ios::fixed);
  sub.precision(3);
  sub << "held out (seed " << seed << ", trained on " << train.clips->size() << " clips); " << c.rig.skeleton.size()
      << " joints, " << T << " frames at 30 fps; mean DTW translation " << sc.dtw_translation
      << " (height 1), rotation ";
  sub.precision(1);
  sub << sc.dtw_rotation << " deg";
  const std::string name = std::filesystem::path(c.source).filename().string();
  CurveFigure& cf = figures.curves;
  cf.title = "Fig. 1 / Fig. 5: animation curves of " + name + ", true (left) and generated (right)";
  cf.subtitle = sub.str();
  for (const Joint& j : c.rig.skeleton.joints) cf.joint_names.push_back(j.name);
  cf.frames = T;
  cf.fps = c.fps;
  cf.truth = truth;
  cf.predicted = pred;
  PoseFigure& pf = figures.poses;
  pf.title = "Fig. 4: true (top) and generated (bottom) skeleton of " + name + ", side view";
  pf.subtitle = sub.str();
  for (const Joint& j : c.rig.skeleton.joints) pf.parents.push_back(j.parent);
  pf.frames = T;
  pf.truth = truth;
  pf.predicted = pred;
  for (int q = 0; q < 6; ++q) pf.show.push_back(static_cast<int>(std::lround(q * (T - 1) / 5.0)));
}

// The 80/20 split of `count` clips or subjects that seed `seed` draws.
void split_of(int count, const ReproduceOptions& o, std::uint64_t seed, std::vector<int>& train,
              std::vector<int>& test) {
  EvaluateOptions e;
  e.split = o.split;
  e.seed = seed;
  split_clips(count, e, train, test);
}

// 3 and 4a. One 80/20 split by clip: the feature study held out, and on the same split the
// baselines and the exact solve; the first split also gives Figs. 1/5 and 4.
void cross_validation_split(const std::vector<Clip>& clips, std::uint64_t seed, bool figures, const Study& s,
                            ReproduceReport& r) {
  std::vector<int> tr, te;
  split_of(r.clips, s.o, seed, tr, te);
  std::vector<Clip> train, test;
  for (int i : tr) train.push_back(clips[i]);
  for (int i : te) test.push_back(clips[i]);
  s.say("cross-validation seed " + std::to_string(seed) + ": " + std::to_string(train.size()) + " clips to train, " +
        std::to_string(test.size()) + " held out");
  const Prepared p = prepare(train, s.T);
  int joints = 0;
  for (const Clip& c : test) joints += c.rig.skeleton.size();
  const auto held = [&](const Variant& v, Summary& sum, bool tolerate = false) {
    Fit f = fit_variant(p, v, s, tolerate);
    sum.add(f.diverged ? diverged_scores(joints) : s.score(predict_held_out(f, p, test), test));
    return f;
  };
  const Fit method = held(kNoCurve, r.cv_all);
  held(kRigCurve, r.cv_all_curve_clustering);
  held(kRigCurveInputs, r.cv_all_curve_inputs, true);
  held(kCurve, r.cv_curve_clustering);
  held(kCurveInputs, r.cv_curve_inputs, true);
  held(kAllPoints, r.cv_all_points);
  held(kExact, r.cv_exact);
  r.cv_nearest.add(s.score(nearest_joint(p, test), test));
  r.cv_depth_mean.add(s.score(depth_mean(p, test), test));
  if (figures) held_out_figures(test.front(), method, p, seed, s, r.figures);
}

// 4b. One 80/20 split of the subjects: every clip of a held-out subject is held out.
void leave_subjects_out_split(const std::vector<Clip>& clips, const std::vector<std::string>& subjects,
                              std::uint64_t seed, const Study& s, ReproduceReport& r) {
  std::vector<int> tr, te;
  split_of(r.subjects, s.o, seed, tr, te);
  std::set<std::string> held;
  for (int i : te) held.insert(subjects[i]);
  std::vector<Clip> train, test;
  for (const Clip& c : clips) (held.count(c.subject) ? test : train).push_back(c);
  r.lso_test_subjects.emplace_back(held.begin(), held.end());
  std::string names;
  for (const auto& n : held) names += (names.empty() ? "" : ", ") + n;
  s.say("leave subjects out, seed " + std::to_string(seed) + ": subjects " + names + " held out (" +
        std::to_string(test.size()) + " clips)");
  const Prepared p = prepare(train, s.T);
  r.lso_all.add(s.score(predict_held_out(fit_variant(p, kNoCurve, s), p, test), test));
  r.lso_all_points.add(s.score(predict_held_out(fit_variant(p, kAllPoints, s), p, test), test));
  r.lso_nearest.add(s.score(nearest_joint(p, test), test));
  r.lso_depth_mean.add(s.score(depth_mean(p, test), test));
}

void finish_summaries(ReproduceReport& r) {
  for (Summary* s : {&r.cv_all, &r.cv_all_curve_clustering, &r.cv_all_curve_inputs, &r.cv_curve_clustering,
                     &r.cv_curve_inputs, &r.cv_all_points, &r.cv_nearest, &r.cv_depth_mean, &r.cv_exact, &r.lso_all,
                     &r.lso_all_points, &r.lso_nearest, &r.lso_depth_mean})
    s->finish();
}

// Whether each of the paper's orderings holds on these data.
std::vector<std::string> ordering_notes(const ReproduceReport& r) {
  std::vector<std::string> notes;
  auto note = [&](bool holds, const std::string& claim) {
    notes.push_back(std::string(holds ? "holds: " : "does NOT hold: ") + claim);
  };
  note(r.fit_no_curve.dtw_translation < r.fit_all_points.dtw_translation,
       "regression fit, clusters without the curve beat all points");
  note(r.fit_no_curve.dtw_translation < r.fit_curve_clustering.dtw_translation,
       "regression fit, without the curve beats with it (curve in the clustering only)");
  note(r.fit_no_curve.dtw_translation < r.fit_curve_inputs.dtw_translation,
       "regression fit, without the curve beats with it (curve in the clustering and the inputs)");
  note(r.fit_curve_clustering.dtw_translation < r.fit_all_points.dtw_translation,
       "regression fit, with the curve (clustering only) beats all points");
  note(r.fit_curve_inputs.dtw_translation < r.fit_all_points.dtw_translation,
       "regression fit, with the curve (clustering and inputs) beats all points");
  note(r.q_all.ratio < r.q_position.ratio, "range/spread, all features below position only");
  note(r.q_position.ratio < r.q_all_curve.ratio, "range/spread, position only below all features + curve");
  note(r.q_all_curve.ratio < r.q_curve.ratio, "range/spread, all features + curve below curve only");
  note(r.cv_all.mean < r.cv_all_curve_clustering.mean,
       "cross-validation, all features beat all features + curve (clustering only)");
  note(r.cv_all.mean < r.cv_all_curve_inputs.mean,
       "cross-validation, all features beat all features + curve (clustering and inputs)");
  note(r.cv_all_curve_clustering.mean < r.cv_curve_clustering.mean,
       "cross-validation, all features + curve beat curve only (clustering only)");
  note(r.cv_all_curve_inputs.mean < r.cv_curve_inputs.mean,
       "cross-validation, all features + curve beat curve only (clustering and inputs)");
  note(r.cv_all.mean < r.cv_curve_clustering.mean, "cross-validation, all features beat curve only (clustering only)");
  note(r.cv_all.mean < r.cv_curve_inputs.mean, "cross-validation, all features beat curve only (clustering and inputs)");
  return notes;
}

}  // namespace

ReproduceReport reproduce(const std::vector<Clip>& clips, const ReproduceOptions& o, Compute& compute,
                          const Progress& progress) {
  o.check();
  if (clips.size() < 5) throw InputError("reproduce: needs at least five clips, got " + std::to_string(clips.size()));
  const std::vector<std::string> subjects = subjects_of(clips);
  if (subjects.size() < 2) throw InputError("reproduce: needs clips of at least two subjects");
  const Study s{o, compute, progress, common_frames(clips, o.frames)};
  ReproduceReport r = configured_report(clips, static_cast<int>(subjects.size()), s);

  // 1 and 2: every clip, in sample
  auto t0 = std::chrono::steady_clock::now();
  const Prepared all = prepare(clips, s.T);
  r.joints = all.table.rows();
  s.say("joint table: " + std::to_string(r.joints) + " joints of " + std::to_string(r.clips) + " clips, T = " +
        std::to_string(s.T) + " frames");
  const InSampleFits fits = regression_in_sample(all, s, r);
  clustering_quality(all, fits, s, r);
  r.seconds["in_sample"] = seconds_since(t0);
  if (o.figures) {
    r.figures.present = true;
    r.figures.clusters = cluster_figure(clips, fits.no_curve.cl.labels, r);
  }

  // 3 and 4: 80/20 splits by clip, then by subject
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < o.seeds; ++i) {
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(i);
    cross_validation_split(clips, seed, o.figures && i == 0, s, r);
    leave_subjects_out_split(clips, subjects, seed, s, r);
  }
  finish_summaries(r);
  r.seconds["splits"] = seconds_since(t0);
  r.notes = ordering_notes(r);
  return r;
}

std::vector<std::string> write_reproduce_figures(const std::string& dir, const ReproduceFigures& f) {
  std::vector<std::string> out;
  if (!f.present) return out;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir, 0, "cannot create the folder: " + ec.message());
  const auto path = [&](const char* name) { return (std::filesystem::path(dir) / name).string(); };
  out.push_back(path("fig1_curves_true_vs_generated.png"));
  write_curve_figure(out.back(), f.curves);
  out.push_back(path("fig3_clusters.png"));
  write_cluster_figure(out.back(), f.clusters);
  out.push_back(path("fig4_poses.png"));
  write_pose_figure(out.back(), f.poses);
  return out;
}

}  // namespace anyrig
