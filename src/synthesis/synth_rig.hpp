// The procedural rig (internal to src/synthesis): its topology, proportions, names, channel
// orders and units drawn into a Design, and the BVH hierarchy made from it.
#pragma once
#include "rig/skeleton.hpp"
#include "synthesis/synth_design.hpp"
#include "synthesis/synth_random.hpp"

namespace anyrig::synth {

/// Draws a rig into d.parts (depth-first order, offsets in rig units) with its units, height,
/// leg length, heel point, rest arm angle and frame rate. The first draws of a clip's generator.
void draw_rig(Rng& rng, Design& d);

/// v rounded to 1e-6, without "-0": how offsets and channel values are written.
double quantise(double v);

/// The rig's hierarchy from its design: quantised offsets, channels, End Sites. The design's
/// offsets become the quantised ones, so the ground contact matches what is written.
Skeleton build_skeleton(Design& d);

}  // namespace anyrig::synth
