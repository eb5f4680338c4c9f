#version 450
// k-means assignment for any k and d (no unrolling, no subgroups): one invocation per point
// of the chunk (grid-stride), nearest centroid by squared Euclidean distance, ties to the
// lowest index; rewrites the label and counts changed labels. kmeans_reduce.comp then
// forms the partial sums.
#extension GL_GOOGLE_include_directive : require
#include "interface.glsl"
layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const int K = 31;
layout(constant_id = 1) const int D = 8;

layout(std430, set = 0, binding = GENERIC_POINTS) readonly buffer PBuf { float pts[]; };
layout(std430, set = 0, binding = GENERIC_LABELS) buffer LBuf { int labels[]; };
layout(std430, set = 0, binding = GENERIC_CENTROIDS) readonly buffer CBuf { float cent[]; };
layout(std430, set = 0, binding = GENERIC_CHANGED) buffer FBuf { uint changed; };

layout(push_constant) uniform KMeansGenericPushBlock { KMeansGenericPush pc; };

void main() {
  const float INF = uintBitsToFloat(0x7f800000u);
  uint my_changed = 0u;
  const uint stride = gl_NumWorkGroups.x * WORKGROUP_SIZE;
  for (uint p = gl_GlobalInvocationID.x; p < pc.n; p += stride) {
    const uint xb = p * uint(D);
    float best = INF;
    int label = 0;
    for (int c = 0; c < K; ++c) {
      float s = 0.0;
      const uint cb = uint(c) * uint(D);
      for (uint j = 0u; j < uint(D); ++j) {
        const float t = pts[xb + j] - cent[cb + j];
        s = fma(t, t, s);
      }
      if (s < best) {
        best = s;
        label = c;
      }
    }
    if (labels[p] != label) {
      labels[p] = label;
      ++my_changed;
    }
  }
  if (my_changed > 0u) atomicAdd(changed, my_changed);
}
