#include "learning/regression.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"

namespace anyrig {

const char* solver_name(Solver solver) { return solver == Solver::gd ? "gd" : "exact"; }

Solver parse_solver(const std::string& name) {
  if (name == "gd") return Solver::gd;
  if (name == "exact") return Solver::exact;
  throw std::invalid_argument("unknown solver '" + name + "' (gd or exact)");
}

void RegressionOptions::check() const {
  if (!(alpha > 0) || !std::isfinite(alpha)) throw std::invalid_argument("--alpha must be positive");
  if (iterations < 1) throw std::invalid_argument("--iters must be at least 1");
  if (!(ridge >= 0) || !std::isfinite(ridge)) throw std::invalid_argument("--ridge must be zero or positive");
}

std::vector<ClusterGram> cluster_grams(const RowMatrix& X, const RowMatrix& Y,
                                       const std::vector<int>& labels, int k) {
  const Eigen::Index n = X.cols(), t = Y.cols();
  std::vector<ClusterGram> out(k);
  for (auto& g : out) {
    g.gram.G = RowMatrix::Zero(n, n);
    g.gram.B = RowMatrix::Zero(n, t);
    g.yy = Eigen::RowVectorXd::Zero(t);
  }
  for (Eigen::Index r = 0; r < X.rows(); ++r) {
    ClusterGram& g = out[labels[r]];
    g.gram.G.noalias() += X.row(r).transpose() * X.row(r);
    g.gram.B.noalias() += X.row(r).transpose() * Y.row(r);
    g.yy += Y.row(r).array().square().matrix();
    ++g.rows;
  }
  for (auto& g : out)
    if (g.rows > 0) {
      g.gram.G /= g.rows;
      g.gram.B /= g.rows;
      g.yy /= g.rows;
    }
  return out;
}

double regression_cost(const std::vector<ClusterGram>& grams, const std::vector<RowMatrix>& theta) {
  double total = 0;
  long long values = 0;
  for (std::size_t c = 0; c < grams.size(); ++c) {
    const ClusterGram& g = grams[c];
    if (g.rows == 0) continue;
    const RowMatrix& th = theta[c];
    // per target: theta^T G theta - 2 theta^T b + yy
    const double quad = (th.array() * (g.gram.G * th).array()).sum();
    const double lin = (th.array() * g.gram.B.array()).sum();
    total += 0.5 * g.rows * (quad - 2 * lin + g.yy.sum());
    values += static_cast<long long>(g.rows) * g.gram.B.cols();
  }
  return values ? total / values : 0.0;
}

GradientDescentFit try_gradient_descent(const std::vector<ClusterGram>& grams, const RegressionOptions& options,
                                        Compute& compute) {
  options.check();
  std::vector<GramProblem> problems;
  problems.reserve(grams.size());
  double worst_curvature = 0;
  int worst_cluster = -1;
  for (std::size_t c = 0; c < grams.size(); ++c) {
    problems.push_back(grams[c].gram);
    if (grams[c].rows == 0) continue;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Eigen::MatrixXd(grams[c].gram.G), Eigen::EigenvaluesOnly);
    const double lmax = eig.eigenvalues().maxCoeff();
    if (lmax > worst_curvature) worst_curvature = lmax, worst_cluster = static_cast<int>(c);
  }
  GdParams params;
  params.alpha = options.alpha;
  params.iterations = options.iterations;
  GradientDescentFit fit;
  fit.theta = compute.gradient_descent(problems, params);
  const std::vector<RowMatrix>& theta = fit.theta;
  // Divergence: a non-finite or growing cost (the cost at theta = 0 is where it starts), or a
  // step beyond the stable range, which grows the cost along the stiffest direction.
  std::vector<RowMatrix> zero;
  for (const auto& g : grams) zero.push_back(RowMatrix::Zero(g.gram.B.rows(), g.gram.B.cols()));
  const double start = regression_cost(grams, zero);
  const double end = regression_cost(grams, theta);
  const double bound = worst_curvature > 0 ? 2.0 / worst_curvature : std::numeric_limits<double>::infinity();
  if (!std::isfinite(end) || end > start || options.alpha >= bound) {
    std::ostringstream msg;
    msg << "gradient descent diverges with --alpha " << options.alpha << ": the cost went from " << start
        << " to " << end << " in " << options.iterations << " iterations";
    if (worst_cluster >= 0)
      msg << "; cluster " << worst_cluster << " has curvature " << worst_curvature
          << ", so alpha must stay below " << bound;
    msg << " (try a smaller --alpha, or --solver exact); no model was written";
    fit.divergence = msg.str();
  }
  return fit;
}

std::vector<RowMatrix> fit_gradient_descent(const std::vector<ClusterGram>& grams,
                                            const RegressionOptions& options, Compute& compute) {
  GradientDescentFit fit = try_gradient_descent(grams, options, compute);
  if (fit.diverged()) throw UsageError(fit.divergence);
  return std::move(fit.theta);
}

std::vector<RowMatrix> fit_exact(const std::vector<ClusterGram>& grams, double ridge) {
  std::vector<RowMatrix> out;
  out.reserve(grams.size());
  for (const auto& g : grams) {
    const Eigen::Index n = g.gram.G.rows();
    if (g.rows == 0) {
      out.push_back(RowMatrix::Zero(n, g.gram.B.cols()));
      continue;
    }
    Eigen::MatrixXd G = g.gram.G;
    if (ridge > 0) {
      for (Eigen::Index i = 0; i + 1 < n; ++i) G(i, i) += ridge;  // the bias (last) is not shrunk
      out.push_back(G.ldlt().solve(Eigen::MatrixXd(g.gram.B)));
    } else {
      out.push_back(G.completeOrthogonalDecomposition().solve(Eigen::MatrixXd(g.gram.B)));
    }
  }
  return out;
}

int nearest_nonempty_cluster(const std::vector<ClusterGram>& grams, const RowMatrix& centroids, int c) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t o = 0; o < grams.size(); ++o) {
    if (grams[o].rows == 0) continue;
    const double d = (centroids.row(c) - centroids.row(o)).squaredNorm();
    if (d < best_d) best_d = d, best = static_cast<int>(o);
  }
  return best;
}

void fill_empty_clusters(std::vector<RowMatrix>& theta, const std::vector<ClusterGram>& grams,
                         const RowMatrix& centroids) {
  for (std::size_t c = 0; c < grams.size(); ++c) {
    if (grams[c].rows > 0) continue;
    const int best = nearest_nonempty_cluster(grams, centroids, static_cast<int>(c));
    if (best >= 0) theta[c] = theta[best];
  }
}

}  // namespace anyrig
