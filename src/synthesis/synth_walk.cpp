// A clip's design from its generator, its name and its frame count (synth_walk.hpp).
#include "synthesis/synth_walk.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "synthesis/synth.hpp"
#include "synthesis/synth_rig.hpp"

namespace anyrig::synth {

void check_draw(int index, double seconds) {
  if (index < 0) throw std::invalid_argument("synth: clip index must be >= 0");
  SynthParams check_only;
  check_only.seconds = seconds;
  check_only.check();
}

Design draw_design(std::uint64_t seed, int index, bool gait) {
  Rng rng(mix(seed, static_cast<std::uint64_t>(index)));
  Design d;
  draw_rig(rng, d);
  if (gait) draw_gait(rng, d);
  return d;
}

std::string clip_name(std::uint64_t seed, int index) {
  char name[64];
  std::snprintf(name, sizeof name, "synth_s%llu_%03d", static_cast<unsigned long long>(seed), index);
  return name;
}

int frame_count(const Design& d, double seconds) {
  return std::max(1, static_cast<int>(std::lround(seconds * d.fps)));
}

}  // namespace anyrig::synth
