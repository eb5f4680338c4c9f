#include "learning/kmeans.hpp"

#include <limits>
#include <stdexcept>

namespace anyrig {

void KMeansOptions::check() const {
  if (k < 0) throw std::invalid_argument("--k must be positive (0 or absent: the largest joint count)");
  if (max_iterations < 1) throw std::invalid_argument("k-means needs at least one iteration");
}

Clustering cluster_joints(const RowMatrix& points, const std::vector<int>& clip_of_row,
                          const std::vector<std::string>& clip_names, const KMeansOptions& options,
                          Compute& compute) {
  options.check();
  if (points.rows() == 0) throw std::invalid_argument("no joints to cluster");
  // The skeleton with the most joints; ties go to the first path in sorted order.
  std::vector<int> count(clip_names.size(), 0);
  for (int c : clip_of_row) ++count[c];
  int best = -1;
  for (std::size_t c = 0; c < clip_names.size(); ++c)
    if (best < 0 || count[c] > count[best] || (count[c] == count[best] && clip_names[c] < clip_names[best]))
      best = static_cast<int>(c);
  std::vector<int> rows_of_best;
  for (std::size_t r = 0; r < clip_of_row.size(); ++r)
    if (clip_of_row[r] == best) rows_of_best.push_back(static_cast<int>(r));
  const int largest = static_cast<int>(rows_of_best.size());
  const int k = options.k == 0 ? largest : options.k;
  if (k > largest)
    throw std::invalid_argument("--k " + std::to_string(k) + " exceeds the largest training skeleton's " +
                                std::to_string(largest) + " joints, whose joints seed the centroids");
  RowMatrix init(k, points.cols());
  for (int i = 0; i < k; ++i) {  // k < largest: joints spread evenly through the skeleton
    const int pick = static_cast<int>((static_cast<long long>(i) * largest) / k);
    init.row(i) = points.row(rows_of_best[pick]);
  }
  KMeansResult r = compute.kmeans(points, init, options.max_iterations);
  Clustering out;
  out.centroids = std::move(r.centroids);
  out.labels = std::move(r.labels);
  out.iterations = r.iterations;
  out.converged = r.converged;
  out.init_clip = best;
  out.sizes.assign(k, 0);
  for (int l : out.labels) ++out.sizes[l];
  return out;
}

int nearest_centroid(const RowMatrix& centroids, const double* point, int dims, const std::vector<char>* allowed) {
  const int d = dims < 0 ? static_cast<int>(centroids.cols()) : dims;
  int best = allowed ? -1 : 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (Eigen::Index c = 0; c < centroids.rows(); ++c) {
    if (allowed && !(*allowed)[c]) continue;
    double s = 0;
    for (int i = 0; i < d; ++i) {
      const double v = centroids(c, i) - point[i];
      s += v * v;
    }
    if (s < best_d) best_d = s, best = static_cast<int>(c);
  }
  return best;
}

}  // namespace anyrig
