#version 450
// k-means centroid update: centroid value (c, j) = sum of the partials' sums / sum of their
// counts, partials added in index order (deterministic); an empty cluster keeps its centroid.
#extension GL_GOOGLE_include_directive : require
#include "interface.glsl"
layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const int K = 31;
layout(constant_id = 1) const int D = 8;
const int S = K * (D + 1);

layout(std430, set = 0, binding = UPDATE_PARTIALS) readonly buffer SBuf { float partial[]; };
layout(std430, set = 0, binding = UPDATE_CENTROIDS) buffer CBuf { float cent[]; };

layout(push_constant) uniform KMeansUpdatePushBlock { KMeansUpdatePush pc; };

void main() {
  const uint e = gl_GlobalInvocationID.x;
  if (e >= uint(K * D)) return;
  const uint c = e / uint(D);
  const uint j = e % uint(D);
  const uint sum_slot = c * uint(D + 1) + j;
  const uint count_slot = c * uint(D + 1) + uint(D);
  float sum = 0.0;
  uint count = 0u;
  for (uint q = 0u; q < pc.parts; ++q) {
    sum += partial[q * uint(S) + sum_slot];
    count += uint(partial[q * uint(S) + count_slot]);
  }
  if (count > 0u) cent[e] = sum / float(count);
}
