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

using json = nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kWideInputs = 16;  // regressions wider than this use ReproduceOptions::wide_gd

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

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


Fit fit_variant(const Prepared& p, const Variant& v, const ReproduceOptions& o, Compute& compute,
                bool tolerate_divergence = false) {
  Fit f;
  f.v = v;
  f.T = p.table.frames;
  f.points = clustering_points(p, v);
  KMeansOptions ko;
  ko.k = v.k ? v.k : o.k;
  f.cl = cluster_joints(f.points, p.table.clip, p.names, ko, compute);
  f.k = static_cast<int>(f.cl.centroids.rows());
  f.X = design(p.zrig, p.table.curve, v, f.T);
  const std::vector<ClusterGram> grams = cluster_grams(f.X, p.table.targets, f.cl.labels, f.k);
  const std::vector<RowMatrix> exact = fit_exact(grams, 0.0);
  f.exact_cost = regression_cost(grams, exact);
  if (v.solver == "exact") {
    f.theta = exact;
  } else if (f.X.cols() <= kWideInputs || o.wide_gd == "backend") {
    try {
      f.theta = fit_gradient_descent(grams, o.regression, compute);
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

  // Where a new joint goes: the nearest centroid on the rig part when the rig features were
  // clustered (the project's predict_curves rule); otherwise (curve alone) the cluster whose
  // members' mean standardised rig features are nearest.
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
  if (v.rig && !v.position_only) {
    f.assign = f.cl.centroids.leftCols(8);
    f.assignable.assign(f.k, true);
  }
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

json scores_json(const Scores& s) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"translation", num(s.dtw_translation)}, {"rotation", num(s.dtw_rotation)}, {"joints", s.joints}};
}

json summary_json(const Summary& s) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json t = json::array(), r = json::array();
  for (double v : s.translation) t.push_back(num(v));
  for (double v : s.rotation) r.push_back(num(v));
  return {{"mean", num(s.mean)}, {"sd", num(s.sd)}, {"rotation_mean", num(s.rotation_mean)},
          {"rotation_sd", num(s.rotation_sd)}, {"per_seed", t}, {"rotation_per_seed", r}, {"diverged", s.diverged}};
}

json quality_json(const ClusterQuality& q) {
  return {{"ratio", q.ratio}, {"within", q.within}, {"between", q.between}, {"clusters", q.clusters},
          {"singletons", q.singletons}, {"empty", q.empty}, {"dims", q.dims}, {"kmeans_iterations", q.iterations},
          {"kmeans_converged", q.converged}, {"name_purity", q.name_purity}, {"clip_purity", q.clip_purity}};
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

ReproduceReport reproduce(const std::vector<Clip>& clips, const ReproduceOptions& o, Compute& compute,
                          const Progress& progress) {
  o.check();
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  if (clips.size() < 5) throw InputError("reproduce: needs at least five clips, got " + std::to_string(clips.size()));
  std::vector<std::string> subjects;
  for (const Clip& c : clips) subjects.push_back(c.subject);
  std::sort(subjects.begin(), subjects.end());
  subjects.erase(std::unique(subjects.begin(), subjects.end()), subjects.end());
  if (subjects.size() < 2) throw InputError("reproduce: needs clips of at least two subjects");

  ReproduceReport r;
  r.clips = static_cast<int>(clips.size());
  r.subjects = static_cast<int>(subjects.size());
  r.seeds = o.seeds;
  r.first_seed = o.seed;
  r.split = o.split;
  r.alpha = o.regression.alpha;
  r.iterations = o.regression.iterations;
  r.backend = compute.name();
  r.wide_gd = o.wide_gd;
  int T = o.frames;
  if (T == 0) {
    T = clips[0].frames;
    for (const Clip& c : clips) T = std::min(T, c.frames);
  }
  r.frames = T;

  Variant none;  // clusters on the rig features, gradient descent
  Variant position;
  position.position_only = true;
  Variant rig_curve;  // reading A
  rig_curve.curve = true;
  Variant rig_curve_in = rig_curve;  // reading B
  rig_curve_in.curve_inputs = true;
  Variant curve;
  curve.rig = false;
  curve.curve = true;
  Variant curve_in = curve;
  curve_in.curve_inputs = true;
  Variant all_points;
  all_points.k = 1;
  Variant exact;
  exact.solver = "exact";
  Variant rig_curve_in_exact = rig_curve_in;
  rig_curve_in_exact.solver = "exact";

  // ---- 1 and 2: every clip, in sample
  auto t0 = std::chrono::steady_clock::now();
  const Prepared all = prepare(clips, T);
  r.joints = all.table.rows();
  say("joint table: " + std::to_string(r.joints) + " joints of " + std::to_string(r.clips) + " clips, T = " +
      std::to_string(T) + " frames");
  const Fit f_none = fit_variant(all, none, o, compute);
  r.k = f_none.k;
  say("fit on every clip: clusters on the rig features (k = " + std::to_string(r.k) + ")");
  r.fit_no_curve = score_curves(predict_in_sample(f_none, all), clips, T, compute);
  r.cost_gd = f_none.cost;
  r.cost_exact = f_none.exact_cost;
  r.q_all = cluster_quality(f_none.points, f_none.cl.labels, f_none.cl.centroids);
  r.q_all.iterations = f_none.cl.iterations, r.q_all.converged = f_none.cl.converged;
  add_purity(r.q_all, all, f_none.cl.labels);

  say("fit on every clip: clusters on rig features + curve (both readings)");
  const Fit f_rc = fit_variant(all, rig_curve, o, compute);
  r.fit_curve_clustering = score_curves(predict_in_sample(f_rc, all), clips, T, compute);
  r.q_all_curve = cluster_quality(f_rc.points, f_rc.cl.labels, f_rc.cl.centroids);
  r.q_all_curve.iterations = f_rc.cl.iterations, r.q_all_curve.converged = f_rc.cl.converged;
  add_purity(r.q_all_curve, all, f_rc.cl.labels);
  const Fit f_rci = fit_variant(all, rig_curve_in, o, compute, true);
  r.curve_inputs_diverged = f_rci.diverged;
  r.fit_curve_inputs = f_rci.diverged ? diverged_scores(r.joints)
                                      : score_curves(predict_in_sample(f_rci, all), clips, T, compute);
  r.cost_curve_inputs_gd = f_rci.cost;
  r.cost_curve_inputs_exact = f_rci.exact_cost;
  r.curvature_curve_inputs = f_rci.curvature;
  const Fit f_rcie = fit_variant(all, rig_curve_in_exact, o, compute);
  r.fit_curve_inputs_exact = score_curves(predict_in_sample(f_rcie, all), clips, T, compute);

  say("fit on every clip: all points, exact solve");
  const Fit f_all = fit_variant(all, all_points, o, compute);
  r.fit_all_points = score_curves(predict_in_sample(f_all, all), clips, T, compute);
  const Fit f_ex = fit_variant(all, exact, o, compute);
  r.fit_exact = score_curves(predict_in_sample(f_ex, all), clips, T, compute);

  say("clustering: absolute position only; curve only");
  {
    const Fit fp = fit_variant(all, position, o, compute);
    r.q_position = cluster_quality(fp.points, fp.cl.labels, fp.cl.centroids);
    r.q_position.iterations = fp.cl.iterations, r.q_position.converged = fp.cl.converged;
    add_purity(r.q_position, all, fp.cl.labels);
    const Fit fc = fit_variant(all, curve, o, compute);
    r.q_curve = cluster_quality(fc.points, fc.cl.labels, fc.cl.centroids);
    r.q_curve.iterations = fc.cl.iterations, r.q_curve.converged = fc.cl.converged;
    add_purity(r.q_curve, all, fc.cl.labels);
  }
  say("clustering: the same four feature sets unstandardised");
  {
    KMeansOptions ko;
    ko.k = o.k;
    ClusterQuality* out[4] = {&r.q_raw_all, &r.q_raw_position, &r.q_raw_all_curve, &r.q_raw_curve};
    const Variant* vs[4] = {&none, &position, &rig_curve, &curve};
    for (int i = 0; i < 4; ++i) {
      const RowMatrix pts = clustering_points(all, *vs[i], true);
      const Clustering cl = cluster_joints(pts, all.table.clip, all.names, ko, compute);
      *out[i] = cluster_quality(pts, cl.labels, cl.centroids);
      out[i]->iterations = cl.iterations, out[i]->converged = cl.converged;
      add_purity(*out[i], all, cl.labels);
    }
  }
  // the same fits, each training joint assigned as a new rig would be (rig features only)
  r.fit_no_curve_as_new = score_curves(predict_held_out(f_none, all, clips), clips, T, compute);
  r.fit_curve_clustering_as_new = score_curves(predict_held_out(f_rc, all, clips), clips, T, compute);
  r.fit_curve_inputs_as_new = f_rci.diverged ? diverged_scores(r.joints)
                                             : score_curves(predict_held_out(f_rci, all, clips), clips, T, compute);
  r.seconds["in_sample"] = seconds_since(t0);

  if (o.figures) {
    r.figures.present = true;
    ClusterFigure& cf = r.figures.clusters;
    cf.k = r.k;
    for (const Clip& c : clips)
      for (const Vec3& p : c.rig.reference.joints) cf.points.push_back(p);
    cf.labels = f_none.cl.labels;
    cf.title = "Fig. 3: k-means clusters of the joints of every training skeleton (reference pose)";
    cf.subtitle = std::to_string(r.clips) + " CMU walks, " + std::to_string(r.joints) + " joints, k = " +
                  std::to_string(r.k) + "; features: position, offset, depth, children (standardised)";
  }

  // ---- 3 and 4: 80/20 splits by clip, then by subject
  t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < o.seeds; ++s) {
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(s);
    EvaluateOptions e;
    e.split = o.split;
    e.seed = seed;
    std::vector<int> tr, te;
    split_clips(r.clips, e, tr, te);
    std::vector<Clip> train, test;
    for (int i : tr) train.push_back(clips[i]);
    for (int i : te) test.push_back(clips[i]);
    say("cross-validation seed " + std::to_string(seed) + ": " + std::to_string(train.size()) + " clips to train, " +
        std::to_string(test.size()) + " held out");
    const Prepared p = prepare(train, T);
    auto held = [&](const Variant& v, Summary& sum, bool tolerate = false) {
      const Fit f = fit_variant(p, v, o, compute, tolerate);
      int joints = 0;
      for (const Clip& c : test) joints += c.rig.skeleton.size();
      sum.add(f.diverged ? diverged_scores(joints) : score_curves(predict_held_out(f, p, test), test, T, compute));
      return f;
    };
    const Fit fm = held(none, r.cv_all);
    held(rig_curve, r.cv_all_curve_clustering);
    held(rig_curve_in, r.cv_all_curve_inputs, true);
    held(curve, r.cv_curve_clustering);
    held(curve_in, r.cv_curve_inputs, true);
    held(all_points, r.cv_all_points);
    held(exact, r.cv_exact);
    r.cv_nearest.add(score_curves(nearest_joint(p, test), test, T, compute));
    r.cv_depth_mean.add(score_curves(depth_mean(p, test), test, T, compute));

    if (s == 0 && o.figures) {
      const Clip& c = test.front();
      const RowMatrix pred = predict_held_out(fm, p, {c}).front();
      const RowMatrix truth = clip_targets(c, T);
      const Scores sc = score_curves({pred}, {c}, T, compute);
      std::ostringstream sub;
      sub.setf(std::ios::fixed);
      sub.precision(3);
      sub << "held out (seed " << seed << ", trained on " << train.size() << " clips); " << c.rig.skeleton.size()
          << " joints, " << T << " frames at 30 fps; mean DTW translation " << sc.dtw_translation
          << " (height 1), rotation ";
      sub.precision(1);
      sub << sc.dtw_rotation << " deg";
      const std::string name = std::filesystem::path(c.source).filename().string();
      CurveFigure& cf = r.figures.curves;
      cf.title = "Fig. 1 / Fig. 5: animation curves of " + name + ", true (left) and generated (right)";
      cf.subtitle = sub.str();
      for (const Joint& j : c.rig.skeleton.joints) cf.joint_names.push_back(j.name);
      cf.frames = T;
      cf.fps = c.fps;
      cf.truth = truth;
      cf.predicted = pred;
      PoseFigure& pf = r.figures.poses;
      pf.title = "Fig. 4: true (top) and generated (bottom) skeleton of " + name + ", side view";
      pf.subtitle = sub.str();
      for (const Joint& j : c.rig.skeleton.joints) pf.parents.push_back(j.parent);
      pf.frames = T;
      pf.truth = truth;
      pf.predicted = pred;
      for (int q = 0; q < 6; ++q) pf.show.push_back(static_cast<int>(std::lround(q * (T - 1) / 5.0)));
    }

    // leave subjects out: 80/20 of the subjects
    std::vector<int> str, ste;
    split_clips(r.subjects, e, str, ste);
    std::set<std::string> held_subjects;
    for (int i : ste) held_subjects.insert(subjects[i]);
    std::vector<Clip> ltrain, ltest;
    for (const Clip& c : clips) (held_subjects.count(c.subject) ? ltest : ltrain).push_back(c);
    r.lso_test_subjects.emplace_back(held_subjects.begin(), held_subjects.end());
    std::string names;
    for (const auto& n : held_subjects) names += (names.empty() ? "" : ", ") + n;
    say("leave subjects out, seed " + std::to_string(seed) + ": subjects " + names + " held out (" +
        std::to_string(ltest.size()) + " clips)");
    const Prepared lp = prepare(ltrain, T);
    {
      const Fit f = fit_variant(lp, none, o, compute);
      r.lso_all.add(score_curves(predict_held_out(f, lp, ltest), ltest, T, compute));
      const Fit fa = fit_variant(lp, all_points, o, compute);
      r.lso_all_points.add(score_curves(predict_held_out(fa, lp, ltest), ltest, T, compute));
      r.lso_nearest.add(score_curves(nearest_joint(lp, ltest), ltest, T, compute));
      r.lso_depth_mean.add(score_curves(depth_mean(lp, ltest), ltest, T, compute));
    }
  }
  for (Summary* s : {&r.cv_all, &r.cv_all_curve_clustering, &r.cv_all_curve_inputs, &r.cv_curve_clustering,
                     &r.cv_curve_inputs, &r.cv_all_points, &r.cv_nearest, &r.cv_depth_mean, &r.cv_exact, &r.lso_all,
                     &r.lso_all_points, &r.lso_nearest, &r.lso_depth_mean})
    s->finish();
  r.seconds["splits"] = seconds_since(t0);

  // ---- what the numbers say about the paper's orderings
  auto note = [&](bool holds, const std::string& claim) {
    r.notes.push_back(std::string(holds ? "holds: " : "does NOT hold: ") + claim);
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
  return r;
}

json reproduce_json(const ReproduceReport& r) {
  const PaperNumbers paper;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j;
  json with_curve = scores_json(r.fit_curve_clustering);
  with_curve["reading"] = "curve in the clustering only (the top-level numbers)";
  with_curve["clustering_only"] = scores_json(r.fit_curve_clustering);
  with_curve["clustering_and_inputs"] = scores_json(r.fit_curve_inputs);
  with_curve["clustering_and_inputs"]["diverged"] = r.curve_inputs_diverged;
  with_curve["clustering_and_inputs_exact_solve"] = scores_json(r.fit_curve_inputs_exact);
  with_curve["clustering_only_assigned_as_new_rig"] = scores_json(r.fit_curve_clustering_as_new);
  with_curve["clustering_and_inputs_assigned_as_new_rig"] = scores_json(r.fit_curve_inputs_as_new);
  json no_curve = scores_json(r.fit_no_curve);
  no_curve["assigned_as_new_rig"] = scores_json(r.fit_no_curve_as_new);
  j["regression"] = {{"clusters_no_curve", no_curve},
                     {"clusters_with_curve", with_curve},
                     {"all_points", scores_json(r.fit_all_points)}};
  j["clustering"] = {{"all_features", quality_json(r.q_all)},
                     {"position", quality_json(r.q_position)},
                     {"all_features_curve", quality_json(r.q_all_curve)},
                     {"curve", quality_json(r.q_curve)},
                     {"unstandardised", {{"all_features", quality_json(r.q_raw_all)},
                                         {"position", quality_json(r.q_raw_position)},
                                         {"all_features_curve", quality_json(r.q_raw_all_curve)},
                                         {"curve", quality_json(r.q_raw_curve)}}}};
  auto both = [&](const Summary& a, const Summary& b) {
    json x = summary_json(a);
    x["reading"] = "curve in the clustering only (the top-level numbers)";
    x["clustering_only"] = summary_json(a);
    x["clustering_and_inputs"] = summary_json(b);
    return x;
  };
  j["cross_validation"] = {{"all_features", summary_json(r.cv_all)},
                           {"all_features_curve", both(r.cv_all_curve_clustering, r.cv_all_curve_inputs)},
                           {"curve", both(r.cv_curve_clustering, r.cv_curve_inputs)},
                           {"split", r.split},
                           {"seeds", r.seeds},
                           {"first_seed", r.first_seed}};
  json subj = json::array();
  for (const auto& s : r.lso_test_subjects) subj.push_back(s);
  j["leave_subjects_out"] = {{"all_features", summary_json(r.lso_all)},
                             {"all_points", summary_json(r.lso_all_points)},
                             {"nearest_joint", summary_json(r.lso_nearest)},
                             {"depth_mean", summary_json(r.lso_depth_mean)},
                             {"held_out_subjects", subj},
                             {"subjects", r.subjects}};
  j["baselines"] = {{"all_features", summary_json(r.cv_all)},
                    {"all_points", summary_json(r.cv_all_points)},
                    {"nearest_joint", summary_json(r.cv_nearest)},
                    {"depth_mean", summary_json(r.cv_depth_mean)},
                    {"splits", "the cross-validation splits by clip"}};
  j["gd_vs_exact"] = {{"fit", {{"gd", scores_json(r.fit_no_curve)}, {"exact", scores_json(r.fit_exact)}}},
                      {"cost", {{"gd", num(r.cost_gd)}, {"exact", num(r.cost_exact)}}},
                      {"cross_validation", {{"gd", summary_json(r.cv_all)}, {"exact", summary_json(r.cv_exact)}}},
                      {"curve_inputs_cost", {{"gd", num(r.cost_curve_inputs_gd)}, {"exact", num(r.cost_curve_inputs_exact)}}},
                      {"curve_inputs_max_curvature", r.curvature_curve_inputs},
                      {"curve_inputs_alpha_bound", r.curvature_curve_inputs > 0 ? json(2.0 / r.curvature_curve_inputs) : json(nullptr)}};
  j["units"] =
      "DTW distance D(T,T) (sum of per-frame Euclidean distances along the warping path), mean over joints: "
      "\"translation\", \"mean\", \"sd\" in normalised units (reference-pose height 1.0); \"rotation\", "
      "\"rotation_mean\", \"rotation_sd\" in degrees; clustering ratios are unitless";
  j["paper"] = {{"regression", {{"clusters_no_curve", paper.regression_clusters_no_curve},
                                {"clusters_with_curve", paper.regression_clusters_with_curve},
                                {"all_points", paper.regression_all_points}}},
                {"clustering", {{"all_features", paper.clustering_all_features},
                                {"position", paper.clustering_position},
                                {"all_features_curve", paper.clustering_all_features_curve},
                                {"curve", paper.clustering_curve}}},
                {"cross_validation", {{"all_features", paper.cv_all_features},
                                      {"all_features_curve", paper.cv_all_features_curve},
                                      {"curve", paper.cv_curve}}}};
  json sec = r.seconds;
  j["config"] = {{"clips", r.clips}, {"joints", r.joints}, {"frames", r.frames}, {"k", r.k},
                 {"subjects", r.subjects}, {"alpha", r.alpha}, {"iterations", r.iterations},
                 {"backend", r.backend}, {"wide_gd", r.wide_gd}, {"seconds", sec}};
  j["notes"] = r.notes;
  return j;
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
