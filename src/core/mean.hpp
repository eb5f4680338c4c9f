// A mean of values added one at a time, the values that are not finite left out.
#pragma once
#include <cmath>
#include <limits>

namespace anyrig {

struct FiniteMean {
  double sum = 0;
  int n = 0;
  void add(double v) {
    if (std::isfinite(v)) sum += v, ++n;
  }
  /// The mean, or `none` (NaN unless given) when no finite value was added.
  double get(double none = std::numeric_limits<double>::quiet_NaN()) const { return n ? sum / n : none; }
};

}  // namespace anyrig
