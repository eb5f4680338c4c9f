// Percentiles of a series: the robust peak-to-peak ranges the gait measures use (a foot's lift,
// an arm's swing), so that a stray frame or two does not set them.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace anyrig {

/// Linear-interpolation percentile (p in [0, 1]) of sorted, non-empty values.
inline double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) throw std::invalid_argument("percentile: no values");
  const double s = p * static_cast<double>(sorted.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(s));
  const std::size_t k = std::min(i + 1, sorted.size() - 1);
  return sorted[i] + (s - static_cast<double>(i)) * (sorted[k] - sorted[i]);
}

/// The 98th minus the 2nd percentile of a non-empty series.
inline double range_98_2(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return percentile(v, 0.98) - percentile(v, 0.02);
}

}  // namespace anyrig
