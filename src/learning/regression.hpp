// Regression per cluster (paper IV-B): for every cluster, channel and frame, a coefficient
// vector theta over the standardised features and a bias, fitted by batch gradient descent
// on the least-squares cost (Gram form, on the compute backend), and by an exact solve
// (normal equations with an optional ridge term) as the reference.
#pragma once
#include <string>
#include <vector>

#include "compute/compute.hpp"

namespace anyrig {

/// How the coefficients are fitted: batch gradient descent (the paper's) or the exact solve.
enum class Solver { gd, exact };
const char* solver_name(Solver solver);  ///< "gd" or "exact"
Solver parse_solver(const std::string& name);  ///< throws std::invalid_argument naming the choices

struct RegressionOptions {
  Solver solver = Solver::gd;
  double alpha = 0.01;        ///< gradient descent learning rate (paper: 0.01)
  int iterations = 1000;      ///< gradient descent iterations (paper: 1000)
  double ridge = 0.0;         ///< exact solve: lambda added to G's diagonal (bias excluded); 0: minimum-norm
  void check() const;         ///< throws std::invalid_argument
};

/// Least-squares statistics of one cluster: G = X^T X / m, B = X^T Y / m, yy = sum y^2 / m
/// per target, m rows.
struct ClusterGram {
  GramProblem gram;
  Eigen::RowVectorXd yy;
  int rows = 0;
};

/// X: rows x n (features with the bias column last), Y: rows x targets.
std::vector<ClusterGram> cluster_grams(const RowMatrix& X, const RowMatrix& Y,
                                       const std::vector<int>& labels, int k);

/// Mean over every row and target of (x.theta - y)^2 / 2, from the Gram statistics.
double regression_cost(const std::vector<ClusterGram>& grams, const std::vector<RowMatrix>& theta);

/// Gradient descent for every cluster on the backend, with its divergence test: a non-finite or
/// growing cost, or a step beyond 2 / (largest curvature).
struct GradientDescentFit {
  std::vector<RowMatrix> theta;
  std::string divergence;  ///< why it diverged, naming alpha; empty where it did not
  bool diverged() const { return !divergence.empty(); }
};
GradientDescentFit try_gradient_descent(const std::vector<ClusterGram>& grams, const RegressionOptions& options,
                                        Compute& compute);
/// try_gradient_descent's coefficients; throws UsageError with its message where it diverged.
std::vector<RowMatrix> fit_gradient_descent(const std::vector<ClusterGram>& grams,
                                            const RegressionOptions& options, Compute& compute);

/// The exact solve of every cluster (minimum-norm when ridge = 0).
std::vector<RowMatrix> fit_exact(const std::vector<ClusterGram>& grams, double ridge);

/// The non-empty cluster whose centroid is nearest to cluster c's (-1 when all are empty).
int nearest_nonempty_cluster(const std::vector<ClusterGram>& grams, const RowMatrix& centroids, int c);

/// An empty cluster has no data: it takes the coefficients of the nearest non-empty centroid.
void fill_empty_clusters(std::vector<RowMatrix>& theta, const std::vector<ClusterGram>& grams,
                         const RowMatrix& centroids);

}  // namespace anyrig
