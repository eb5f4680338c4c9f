#version 450
// Batched DTW: one invocation per pair. The DP runs in column blocks of W columns: a block's
// W frames of curve b (W*C floats) and its W DP cells stay in registers, and the inner loop
// over the block is unrolled. Rows go RB at a time as a skewed wavefront: cell (i+k, j) is
// computed right after (i+k-1, j), so the RB rows' dependency chains (add + min per cell)
// overlap instead of running one after another; per group of rows the kernel reads RB frames
// of a and, between blocks, RB edge values D(i+k, j0) (written back for the next block).
// Any lengths; W is chosen by the host (lb <= W: a single block and no edge traffic at all).
//   cost(i,j) = |a_i - b_j|, D(i,j) = cost + min(D(i-1,j), D(i,j-1), D(i-1,j-1)),
//   D(0,0) = 0, D(i,0) = D(0,j) = inf; result D(la, lb).
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
#include "interface.glsl"
layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const int C4 = 1;  // frame stride in vec4s (channels padded with zeros)
layout(constant_id = 1) const int W = 64;  // block width
layout(constant_id = 2) const int C = 3;   // channels (<= 4 * C4)
layout(constant_id = 3) const int RB = 4;  // rows a wavefront

layout(std430, set = 0, binding = DTW_A) readonly buffer ABuf { vec4 a[]; };  // pairs x la x C4
layout(std430, set = 0, binding = DTW_B) readonly buffer BBuf { vec4 b[]; };  // pairs x lb x C4
layout(std430, set = 0, binding = DTW_EDGE) buffer EBuf { float edge[]; };        // pairs x la
layout(std430, set = 0, binding = DTW_RESULT) writeonly buffer RBuf { float result[]; };

layout(push_constant) uniform DtwPushBlock { DtwPush pc; };

// RK rows i .. i+RK-1 (0-based rows of a) over the current block.
#define DTW_ROWS(RK)                                                                     \
  {                                                                                      \
    float av[RK * C];                                                                    \
    [[unroll]] for (int k = 0; k < RK; ++k) {                                            \
      [[unroll]] for (int q4 = 0; q4 < C4; ++q4) {                                       \
        const vec4 f = a[abase + (i + uint(k)) * uint(C4) + uint(q4)];                   \
        [[unroll]] for (int e = 0; e < 4; ++e)                                           \
          if (q4 * 4 + e < C) av[k * C + q4 * 4 + e] = f[e];                             \
      }                                                                                  \
    }                                                                                    \
    float left[RK];                                                                      \
    float dg[RK];                                                                        \
    [[unroll]] for (int k = 0; k < RK; ++k)                                              \
      left[k] = first ? INF : edge[ebase + i + uint(k)];                                 \
    dg[0] = diag0;                                                                       \
    [[unroll]] for (int k = 1; k < RK; ++k) dg[k] = left[k - 1];                         \
    diag0 = left[RK - 1];                                                                \
    [[unroll]] for (int jj = 0; jj < W; ++jj) {                                          \
      float up = r[jj];                                                                  \
      [[unroll]] for (int k = 0; k < RK; ++k) {                                          \
        float s = 0.0;                                                                   \
        [[unroll]] for (int q = 0; q < C; ++q) {                                         \
          const float t = av[k * C + q] - bv[jj * C + q];                                \
          s = fma(t, t, s);                                                              \
        }                                                                                \
        const float v = sqrt(s) + min(min(up, dg[k]), left[k]);                          \
        dg[k] = up;                                                                      \
        left[k] = v;                                                                     \
        up = v;                                                                          \
      }                                                                                  \
      r[jj] = up;                                                                        \
    }                                                                                    \
    if (!last)                                                                           \
      [[unroll]] for (int k = 0; k < RK; ++k) edge[ebase + i + uint(k)] = left[k];       \
  }

void main() {
  const uint p = gl_GlobalInvocationID.x;
  if (p >= pc.pairs) return;
  const float INF = uintBitsToFloat(0x7f800000u);
  const uint abase = p * pc.la * uint(C4);
  const uint bbase = p * pc.lb * uint(C4);
  const uint ebase = p * pc.la;
  float res = INF;
  for (uint j0 = 0u; j0 < pc.lb; j0 += uint(W)) {
    const bool first = j0 == 0u;
    const bool last = j0 + uint(W) >= pc.lb;
    float bv[W * C];
    float r[W];
    [[unroll]] for (int jj = 0; jj < W; ++jj) {
      const uint j = j0 + uint(jj);
      [[unroll]] for (int q4 = 0; q4 < C4; ++q4) {
        const vec4 f = j < pc.lb ? b[bbase + j * uint(C4) + uint(q4)] : vec4(0.0);
        [[unroll]] for (int e = 0; e < 4; ++e)
          if (q4 * 4 + e < C) bv[jj * C + q4 * 4 + e] = f[e];
      }
      r[jj] = INF;  // D(0, j)
    }
    float diag0 = first ? 0.0 : INF;  // D(i, j0) for the row above the next group
    uint i = 0u;
    for (; i + uint(RB) <= pc.la; i += uint(RB)) DTW_ROWS(RB)
    for (; i < pc.la; ++i) DTW_ROWS(1)
    if (last) {
      const uint jl = pc.lb - 1u - j0;
      [[unroll]] for (int jj = 0; jj < W; ++jj)
        if (uint(jj) == jl) res = r[jj];
    }
  }
  result[p] = res;
}
