#include "evaluation/dtw.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "learning/features.hpp"

namespace anyrig {

double dtw_reference(const double* a, int la, const double* b, int lb, int channels) {
  if (la <= 0 || lb <= 0) return 0.0;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> prev(lb + 1, inf), cur(lb + 1, inf);
  prev[0] = 0.0;
  for (int i = 1; i <= la; ++i) {
    cur[0] = inf;
    for (int j = 1; j <= lb; ++j) {
      double s = 0;
      for (int c = 0; c < channels; ++c) {
        const double d = a[(i - 1) * channels + c] - b[(j - 1) * channels + c];
        s += d * d;
      }
      cur[j] = std::sqrt(s) + std::min({prev[j], cur[j - 1], prev[j - 1]});
    }
    std::swap(prev, cur);
  }
  return prev[lb];
}

std::vector<double> curve_dtw(const RowMatrix& predicted, const RowMatrix& truth, int T,
                              CurveGroup group, Compute& compute, int use_frames) {
  if (predicted.rows() != truth.rows() || predicted.cols() != truth.cols())
    throw std::invalid_argument("curve_dtw: predicted and true curves differ in shape");
  const int L = use_frames > 0 ? std::min(use_frames, T) : T;
  const int first = group == CurveGroup::translation ? 0 : 3;
  DtwBatch batch;
  batch.pairs = static_cast<int>(predicted.rows());
  batch.length_a = batch.length_b = L;
  batch.channels = 3;
  batch.a.resize(static_cast<std::size_t>(batch.pairs) * L * 3);
  batch.b.resize(batch.a.size());
  for (int p = 0; p < batch.pairs; ++p)
    for (int t = 0; t < L; ++t)
      for (int c = 0; c < 3; ++c) {
        const std::size_t o = (static_cast<std::size_t>(p) * L + t) * 3 + c;
        batch.a[o] = predicted(p, target_index(first + c, t, T));
        batch.b[o] = truth(p, target_index(first + c, t, T));
      }
  return compute.dtw(batch);
}

}  // namespace anyrig
