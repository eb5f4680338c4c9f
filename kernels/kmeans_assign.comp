#version 450
// k-means, fused assignment + accumulation, for small k*(d+1) (the host picks it when
// k*(d+1) <= 512). Grid-stride over the points of one chunk: each invocation finds the nearest
// centroid of its points (squared Euclidean, ties to the lowest index), rewrites their labels,
// counts changed labels, and accumulates the one-hot cluster sums and counts of its points in
// registers (K*(D+1) floats: unrolled loops, no dynamic indexing, centroids held in registers).
// It then writes them as one partial: partial[part_base + invocation][c*(D+1) + j], j == D
// being the count. No barriers and no shared memory (on lavapipe a barrier turns the shader
// into coroutines, 3-4x slower here). kmeans_update.comp adds the partials in a fixed order:
// deterministic centroids.
#extension GL_EXT_control_flow_attributes : require
layout(local_size_x = 64) in;
layout(constant_id = 0) const int K = 31;
layout(constant_id = 1) const int D = 8;  // a multiple of 4: the host pads with zeros
// 0: labels only (the last assignment of a run, whose sums nobody reads: no partials written).
layout(constant_id = 2) const int ACC = 1;
const int S = K * (D + 1);
const int D4 = D / 4;

layout(std430, set = 0, binding = 0) readonly buffer PBuf { vec4 pts[]; };        // n x D/4
layout(std430, set = 0, binding = 1) buffer LBuf { int labels[]; };               // n
layout(std430, set = 0, binding = 2) readonly buffer CBuf { float cent[]; };      // K x D
layout(std430, set = 0, binding = 3) writeonly buffer SBuf { float partial[]; };  // parts x S
layout(std430, set = 0, binding = 4) buffer FBuf { uint changed; };

layout(push_constant) uniform Push {
  uint n;          // points in this chunk
  uint part_base;  // first partial of this dispatch
} pc;

void main() {
  float cv[K * D];
  [[unroll]] for (int e = 0; e < K * D; ++e) cv[e] = cent[e];
  float acc[S];
  [[unroll]] for (int e = 0; e < S; ++e) acc[e] = 0.0;
  uint my_changed = 0u;

  const uint stride = gl_NumWorkGroups.x * 64u;
  for (uint p = gl_GlobalInvocationID.x; p < pc.n; p += stride) {
    float x[D];
    [[unroll]] for (int q = 0; q < D4; ++q) {
      const vec4 v = pts[p * uint(D4) + uint(q)];
      x[4 * q] = v.x;
      x[4 * q + 1] = v.y;
      x[4 * q + 2] = v.z;
      x[4 * q + 3] = v.w;
    }
    const float INF = uintBitsToFloat(0x7f800000u);
    float best = INF;
    int label = 0;
    [[unroll]] for (int c = 0; c < K; ++c) {
      float s = 0.0;
      [[unroll]] for (int j = 0; j < D; ++j) {
        const float t = x[j] - cv[c * D + j];
        s = fma(t, t, s);
      }
      if (s < best) {  // strict: ties keep the lower index
        best = s;
        label = c;
      }
    }
    if (labels[p] != label) {
      labels[p] = label;
      ++my_changed;
    }
    if (ACC != 0) [[unroll]] for (int c = 0; c < K; ++c) {
      const float m = label == c ? 1.0 : 0.0;
      [[unroll]] for (int j = 0; j < D; ++j) acc[c * (D + 1) + j] = fma(m, x[j], acc[c * (D + 1) + j]);
      acc[c * (D + 1) + D] += m;
    }
  }
  if (my_changed > 0u) atomicAdd(changed, my_changed);
  if (ACC != 0) {
    const uint obase = (pc.part_base + gl_GlobalInvocationID.x) * uint(S);
    [[unroll]] for (int e = 0; e < S; ++e) partial[obase + uint(e)] = acc[e];
  }
}
