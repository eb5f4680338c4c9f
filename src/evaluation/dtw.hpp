// Dynamic time warping between predicted and true curves (paper IV-E, SPEC step 12).
// The DP itself runs on the compute backend (Compute::dtw); this file arranges joint curves
// into batches and keeps a plain reference recursion for tests and documentation.
#pragma once
#include "compute/compute.hpp"

namespace anyrig {

/// Plain O(la*lb) DTW of two curves (row-major, `channels` values per frame): Euclidean local
/// cost, D(i,j) = cost(i,j) + min(D(i-1,j), D(i,j-1), D(i-1,j-1)), returns D(la, lb).
double dtw_reference(const double* a, int la, const double* b, int lb, int channels);

/// Channel group of the six-channel targets: 0 = translation (tx,ty,tz), 1 = rotation.
enum class CurveGroup { translation = 0, rotation = 1 };

/// Distances between row r of `predicted` and row r of `truth` (joints x 6T target layout,
/// T = `frames`), over the first `use_frames` frames (0: all T), for one group.
std::vector<double> curve_dtw(const RowMatrix& predicted, const RowMatrix& truth, int frames,
                              CurveGroup group, Compute& compute, int use_frames = 0);

}  // namespace anyrig
