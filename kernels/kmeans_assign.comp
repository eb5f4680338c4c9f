#version 450
// k-means, fused assignment + accumulation, for small k*(d+1) (the host picks it when
// k*(d+1) <= 512 and the device has subgroup arithmetic). Grid-stride over the points of one
// chunk: each invocation finds the nearest centroid (squared Euclidean, ties to the lowest
// index), rewrites its label, counts changed labels, and accumulates the one-hot cluster sums
// and counts of its points in registers (K*(D+1) floats: unrolled, no dynamic indexing). At
// the end the workgroup adds them (subgroupAdd, then one subgroup at a time into shared
// memory) and writes one partial: partial[part_base + workgroup][c*(D+1) + j], j == D being the
// count. kmeans_update.comp adds the partials in a fixed order: deterministic centroids.
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
layout(local_size_x = 64) in;
layout(constant_id = 0) const int K = 31;
layout(constant_id = 1) const int D = 8;
const int S = K * (D + 1);

layout(std430, set = 0, binding = 0) readonly buffer PBuf { float pts[]; };       // n x D
layout(std430, set = 0, binding = 1) buffer LBuf { int labels[]; };               // n
layout(std430, set = 0, binding = 2) readonly buffer CBuf { float cent[]; };      // K x D
layout(std430, set = 0, binding = 3) writeonly buffer SBuf { float partial[]; };  // parts x S
layout(std430, set = 0, binding = 4) buffer FBuf { uint changed; };

layout(push_constant) uniform Push {
  uint n;          // points in this chunk
  uint part_base;  // first partial of this dispatch
} pc;

shared float red[S];

void main() {
  const uint lid = gl_LocalInvocationID.x;
  for (uint s = lid; s < uint(S); s += 64u) red[s] = 0.0;

  float cv[K * D];
  [[unroll]] for (int e = 0; e < K * D; ++e) cv[e] = cent[e];
  float acc[S];
  [[unroll]] for (int e = 0; e < S; ++e) acc[e] = 0.0;
  uint my_changed = 0u;

  const uint stride = gl_NumWorkGroups.x * 64u;
  for (uint p = gl_GlobalInvocationID.x; p < pc.n; p += stride) {
    float x[D];
    [[unroll]] for (int j = 0; j < D; ++j) x[j] = pts[p * uint(D) + uint(j)];
    const float INF = uintBitsToFloat(0x7f800000u);
    float best = INF;
    int label = 0;
    [[unroll]] for (int c = 0; c < K; ++c) {
      float s = 0.0;
      [[unroll]] for (int j = 0; j < D; ++j) {
        const float t = x[j] - cv[c * D + j];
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
    [[unroll]] for (int c = 0; c < K; ++c) {
      const float m = label == c ? 1.0 : 0.0;
      [[unroll]] for (int j = 0; j < D; ++j) acc[c * (D + 1) + j] = fma(m, x[j], acc[c * (D + 1) + j]);
      acc[c * (D + 1) + D] += m;
    }
  }

  const uint sg_changed = subgroupAdd(my_changed);
  if (subgroupElect() && sg_changed > 0u) atomicAdd(changed, sg_changed);
  [[unroll]] for (int e = 0; e < S; ++e) acc[e] = subgroupAdd(acc[e]);
  barrier();  // red[] zeroed
  for (uint q = 0u; q < gl_NumSubgroups; ++q) {
    if (gl_SubgroupID == q && subgroupElect()) {
      [[unroll]] for (int e = 0; e < S; ++e) red[e] += acc[e];
    }
    barrier();
  }
  const uint obase = (pc.part_base + gl_WorkGroupID.x) * uint(S);
  for (uint s = lid; s < uint(S); s += 64u) partial[obase + s] = red[s];
}
