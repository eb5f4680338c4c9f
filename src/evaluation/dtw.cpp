#include "evaluation/dtw.hpp"

#include <algorithm>
#include <stdexcept>

#include "learning/features.hpp"

namespace anyrig {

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
