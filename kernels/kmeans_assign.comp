#version 450
// k-means, fused assignment + accumulation, for small k*(d+1) (the host picks it up to
// VulkanOptions::kmeans_fused_max_slots, where the k*d centroids fit a uniform buffer).
// Grid-stride over groups of P consecutive points of one chunk: each invocation finds the
// nearest centroid of each point (squared Euclidean, ties to the lowest index), rewrites the
// labels, counts changed labels, and accumulates the cluster sums and counts of its points
// (K*(D+1) floats, unrolled loops; see ACC below). It then writes them as one *partial*:
// partial[part_base + invocation][c*(D+1) + j], j == D being the count. kmeans_update.comp adds
// the partials in a fixed order: deterministic centroids.
//
// Why it looks like this (lavapipe, docs/VULKAN.md "k-means pass 2"): the centroids come
// from a uniform buffer, copied into registers once (llvmpipe does not make loads inside the
// loop cheap, even at constant offsets); P points a trip share each centroid register and, in
// the one-hot pass, each accumulator's load/blend/store (the K*(D+1) accumulators do not fit
// in registers; more points a trip spill more). No barriers, no shared memory, no subgroups.
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
#include "interface.glsl"
layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const int K = 31;
layout(constant_id = 1) const int D = 8;  // a multiple of 4: the host pads with zeros
// 0: labels only (the last assignment of a run, whose sums nobody reads: no partials written);
// 1: one-hot accumulation (every cluster's accumulators, unrolled: best for small k*(d+1));
// 2: indexed (each point into its own cluster's accumulators: best for large k*(d+1), where
// the accumulators are spilled anyway). The sums are the same either way: fma(1, x, a) = a + x
// and fma(0, x, a) = a.
layout(constant_id = 2) const int ACC = 1;
layout(constant_id = 3) const int P = 2;  // points per loop trip
const int S = K * (D + 1);
const int D4 = D / 4;

layout(std430, set = 0, binding = ASSIGN_POINTS) readonly buffer PBuf { vec4 pts[]; };        // n x D/4
layout(std430, set = 0, binding = ASSIGN_LABELS) buffer LBuf { int labels[]; };               // n
layout(std140, set = 0, binding = ASSIGN_CENTROIDS) uniform CBuf { vec4 cent[K * D4]; };         // K x D
layout(std430, set = 0, binding = ASSIGN_PARTIALS) writeonly buffer SBuf { float partial[]; };  // parts x S
layout(std430, set = 0, binding = ASSIGN_CHANGED) buffer FBuf { uint changed; };

layout(push_constant) uniform KMeansAssignPushBlock { KMeansAssignPush pc; };

void main() {
  vec4 cv[K * D4];  // read once: loads inside the loop cost far more, even at constant offsets
  [[unroll]] for (int e = 0; e < K * D4; ++e) cv[e] = cent[e];
  float acc[S];
  if (ACC != 0) [[unroll]] for (int e = 0; e < S; ++e) acc[e] = 0.0;
  uint my_changed = 0u;
  const float INF = uintBitsToFloat(0x7f800000u);

  const uint stride = gl_NumWorkGroups.x * WORKGROUP_SIZE;
  const uint groups = (pc.n + uint(P) - 1u) / uint(P);
  for (uint g = gl_GlobalInvocationID.x; g < groups; g += stride) {
    float x[P * D];
    [[unroll]] for (int i = 0; i < P; ++i) {
      const uint p = min(g * uint(P) + uint(i), pc.n - 1u);  // in bounds; a duplicate is masked below
      [[unroll]] for (int q = 0; q < D4; ++q) {
        const vec4 v = pts[p * uint(D4) + uint(q)];
        x[i * D + 4 * q] = v.x;
        x[i * D + 4 * q + 1] = v.y;
        x[i * D + 4 * q + 2] = v.z;
        x[i * D + 4 * q + 3] = v.w;
      }
    }
    float best[P];
    int label[P];
    [[unroll]] for (int i = 0; i < P; ++i) {
      best[i] = INF;
      label[i] = 0;
    }
    [[unroll]] for (int c = 0; c < K; ++c) {
      float s[P];
      [[unroll]] for (int i = 0; i < P; ++i) s[i] = 0.0;
      [[unroll]] for (int q = 0; q < D4; ++q) {
        const vec4 cq = cv[c * D4 + q];
        [[unroll]] for (int r = 0; r < 4; ++r) {
          [[unroll]] for (int i = 0; i < P; ++i) {
            const float t = x[i * D + 4 * q + r] - cq[r];
            s[i] = fma(t, t, s[i]);
          }
        }
      }
      [[unroll]] for (int i = 0; i < P; ++i) {
        if (s[i] < best[i]) {  // strict: ties keep the lower index
          best[i] = s[i];
          label[i] = c;
        }
      }
    }
    [[unroll]] for (int i = 0; i < P; ++i) {
      const uint p = g * uint(P) + uint(i);
      if (p < pc.n) {
        if (labels[p] != label[i]) {
          labels[p] = label[i];
          ++my_changed;
        }
      } else {
        label[i] = -1;  // past the end: no cluster gets it
      }
    }
    if (ACC == 2) {
      [[unroll]] for (int i = 0; i < P; ++i) {
        if (label[i] >= 0) {
          const int b = label[i] * (D + 1);
          [[unroll]] for (int j = 0; j < D; ++j) acc[b + j] += x[i * D + j];
          acc[b + D] += 1.0;
        }
      }
    } else if (ACC != 0) [[unroll]] for (int c = 0; c < K; ++c) {
      float m[P];
      [[unroll]] for (int i = 0; i < P; ++i) m[i] = label[i] == c ? 1.0 : 0.0;
      [[unroll]] for (int j = 0; j < D; ++j) {
        float a = acc[c * (D + 1) + j];
        [[unroll]] for (int i = 0; i < P; ++i) a = fma(m[i], x[i * D + j], a);
        acc[c * (D + 1) + j] = a;
      }
      float cnt = acc[c * (D + 1) + D];
      [[unroll]] for (int i = 0; i < P; ++i) cnt += m[i];
      acc[c * (D + 1) + D] = cnt;
    }
  }
  if (my_changed > 0u) atomicAdd(changed, my_changed);
  if (ACC != 0) {
    const uint obase = (pc.part_base + gl_GlobalInvocationID.x) * uint(S);
    [[unroll]] for (int e = 0; e < S; ++e) partial[obase + uint(e)] = acc[e];
  }
}
