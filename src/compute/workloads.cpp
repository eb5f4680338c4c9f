#include "compute/workloads.hpp"

#include <random>

namespace anyrig {

std::vector<GramProblem> gd_workload(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<GramProblem> ps(31);
  for (auto& p : ps) {
    RowMatrix X(60, 9), Y(60, 720);
    for (int i = 0; i < X.size(); ++i) X.data()[i] = g(rng);
    for (int i = 0; i < Y.size(); ++i) Y.data()[i] = g(rng);
    p.G = X.transpose() * X / 60.0;
    p.B = X.transpose() * Y / 60.0;
  }
  return ps;
}

DtwBatch dtw_workload(int pairs, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  DtwBatch b;
  b.pairs = pairs;
  b.length_a = b.length_b = 120;
  b.channels = 3;
  b.a.resize(static_cast<std::size_t>(pairs) * 120 * 3);
  b.b.resize(b.a.size());
  for (auto& v : b.a) v = u(rng);
  for (auto& v : b.b) v = u(rng);
  return b;
}

void kmeans_workload(int n, std::uint64_t seed, RowMatrix& x, RowMatrix& init) {
  const int d = 8, k = 31;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  x.resize(n, d);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < d; ++c) x(i, c) = g(rng) + 3.0 * (i % 7);
  init.resize(k, d);
  for (int j = 0; j < k; ++j) init.row(j) = x.row(static_cast<int>((static_cast<long long>(j) * 104729) % n));
}

}  // namespace anyrig
