// The plain DTW of one pair of curves: the definition that Compute::dtw implements, run by the
// CPU reference backend pair by pair and used by the tests as the oracle of the other backends.
#pragma once

namespace anyrig {

/// DTW of curve a (la frames) and curve b (lb frames), `channels` values a frame, row-major:
/// local cost = Euclidean distance of the two frames (squares summed in channel order, then
/// the square root), D(0,0) = 0, D(i,0) = D(0,j) = inf, D(i,j) = cost(i,j) +
/// min(min(D(i-1,j), D(i-1,j-1)), D(i,j-1)); returns D(la, lb). Double precision, no fused
/// multiply-add: the same bits on every instruction set. Throws std::invalid_argument when
/// la, lb or channels is below 1.
double dtw_reference(const double* a, int la, const double* b, int lb, int channels);

}  // namespace anyrig
