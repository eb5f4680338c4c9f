// Dynamic time warping between predicted and true curves (paper IV-E, SPEC step 12).
// The DP itself runs on the compute backend (Compute::dtw; its plain definition for one pair is
// dtw_reference in compute/dtw_reference.hpp); this file arranges joint curves into batches.
#pragma once
#include "compute/compute.hpp"
#include "compute/dtw_reference.hpp"

namespace anyrig {

/// Channel group of the six-channel targets: 0 = translation (tx,ty,tz), 1 = rotation.
enum class CurveGroup { translation = 0, rotation = 1 };

/// Distances between row r of `predicted` and row r of `truth` (joints x 6T target layout,
/// T = `frames`), over the first `use_frames` frames (0: all T), for one group.
std::vector<double> curve_dtw(const RowMatrix& predicted, const RowMatrix& truth, int frames,
                              CurveGroup group, Compute& compute, int use_frames = 0);

}  // namespace anyrig
