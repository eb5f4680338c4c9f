#version 450
// k-means partial sums for any k and d: invocation (slot, chunk) adds, over the `chunk_points`
// points of its chunk, the coordinate j (or 1 for the count slot j == D) of the points
// labelled c, slot = c*(D+1) + j. Writes partial[part_base + chunk][slot].
#extension GL_GOOGLE_include_directive : require
#include "interface.glsl"
layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const int K = 31;
layout(constant_id = 1) const int D = 8;
const int S = K * (D + 1);

layout(std430, set = 0, binding = REDUCE_POINTS) readonly buffer PBuf { float pts[]; };
layout(std430, set = 0, binding = REDUCE_LABELS) readonly buffer LBuf { int labels[]; };
layout(std430, set = 0, binding = REDUCE_PARTIALS) writeonly buffer SBuf { float partial[]; };

layout(push_constant) uniform KMeansReducePushBlock { KMeansReducePush pc; };

void main() {
  const uint slot = gl_GlobalInvocationID.x;
  if (slot >= uint(S)) return;
  const uint chunk = gl_WorkGroupID.y;
  const int c = int(slot / uint(D + 1));
  const uint j = slot % uint(D + 1);
  const uint lo = chunk * pc.chunk_points;
  const uint hi = min(pc.n, lo + pc.chunk_points);
  float s = 0.0;
  for (uint p = lo; p < hi; ++p) {
    if (labels[p] == c) s += j < uint(D) ? pts[p * uint(D) + j] : 1.0;
  }
  partial[(pc.part_base + chunk) * uint(S) + slot] = s;
}
