// The procedural set's randomness (internal to src/synthesis): splitmix64 to seed, xoshiro256**
// to draw, and the conversions to uniforms, "normals" and choices written out here, so that the
// same seed gives the same numbers with every standard library (no std::*_distribution).
#pragma once
#include <algorithm>
#include <cstdint>
#include <initializer_list>

namespace anyrig::synth {

inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// The generator seed of clip `index` of the set drawn from `seed`.
inline std::uint64_t mix(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t a = seed;
  std::uint64_t h = splitmix64(a);
  std::uint64_t b = h ^ (index * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull);
  return splitmix64(b);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    std::uint64_t sm = seed;
    for (auto& w : s_) w = splitmix64(sm);
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Approximately standard normal: the sum of four uniforms, rescaled (bounded by +-3.46).
  double normal() {
    double s = uniform() + uniform() + uniform() + uniform();
    return (s - 2.0) * 1.7320508075688772;
  }
  /// mean + sd * normal, clamped to [lo, hi].
  double normal(double mean, double sd, double lo, double hi) {
    return std::clamp(mean + sd * normal(), lo, hi);
  }
  bool chance(double p) { return uniform() < p; }
  /// Index drawn with the given (unnormalised) weights.
  int pick(std::initializer_list<double> weights) {
    double total = 0;
    for (double w : weights) total += w;
    double u = uniform() * total;
    int i = 0;
    for (double w : weights) {
      if (u < w) return i;
      u -= w;
      ++i;
    }
    return i - 1;
  }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(uniform() * (hi - lo + 1));
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace anyrig::synth
