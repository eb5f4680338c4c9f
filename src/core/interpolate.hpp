// Linear interpolation of a series sampled at whole indices: the one rule every stage uses to
// read a clip, a cycle or a schedule between its frames.
#pragma once
#include <algorithm>
#include <cmath>

namespace anyrig {

/// The two samples either side of fractional index `s` in a series of `n` samples and the
/// weight of the second: i0 = floor(s) clamped to [0, n-1], i1 = min(i0 + 1, n - 1), t = s - i0.
struct Bracket {
  int i0 = 0, i1 = 0;
  double t = 0;
};
inline Bracket bracket(double s, int n) {
  Bracket b;
  b.i0 = std::clamp(static_cast<int>(std::floor(s)), 0, n - 1);
  b.i1 = std::min(b.i0 + 1, n - 1);
  b.t = s - b.i0;
  return b;
}

/// The same on a loop of `n` samples (sample n is sample 0): i1 = (i0 + 1) mod n.
inline Bracket bracket_periodic(double s, int n) {
  Bracket b = bracket(s, n);
  b.i1 = (b.i0 + 1) % n;
  return b;
}

/// (1 - t) a + t b.
template <class T>
T lerp(const T& a, const T& b, double t) {
  return (1 - t) * a + t * b;
}

}  // namespace anyrig
