#version 450
// Batched DTW: one invocation per pair. The DP runs in column blocks of W columns: a block's
// W values of curve b (W*C floats) and its W DP cells of the current row stay in registers,
// and the inner loop over the block is unrolled, so the hot loop reads only a(i) (C floats)
// and, between blocks, one edge value D(i, j0) per row. Any lengths; W <= 128 is chosen by
// the host (lb <= W: a single block and no edge traffic at all).
//   cost(i,j) = |a_i - b_j|, D(i,j) = cost + min(D(i-1,j), D(i,j-1), D(i-1,j-1)),
//   D(0,0) = 0, D(i,0) = D(0,j) = inf; result D(la, lb).
#extension GL_EXT_control_flow_attributes : require
layout(local_size_x = 64) in;
layout(constant_id = 0) const int C4 = 1;  // channels / 4, rounded up (the host pads with zeros)
layout(constant_id = 1) const int W = 64;  // block width

layout(std430, set = 0, binding = 0) readonly buffer ABuf { vec4 a[]; };  // pairs x la x C4
layout(std430, set = 0, binding = 1) readonly buffer BBuf { vec4 b[]; };  // pairs x lb x C4
layout(std430, set = 0, binding = 2) buffer EBuf { float edge[]; };        // pairs x la
layout(std430, set = 0, binding = 3) writeonly buffer RBuf { float result[]; };

layout(push_constant) uniform Push {
  uint pairs;
  uint la;
  uint lb;
} pc;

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
    vec4 bv[W * C4];
    float r[W];
    [[unroll]] for (int jj = 0; jj < W; ++jj) {
      const uint j = j0 + uint(jj);
      [[unroll]] for (int q = 0; q < C4; ++q)
        bv[jj * C4 + q] = j < pc.lb ? b[bbase + j * uint(C4) + uint(q)] : vec4(0.0);
      r[jj] = INF;  // D(0, j)
    }
    float diag = first ? 0.0 : INF;  // D(0, j0)
    for (uint i = 0u; i < pc.la; ++i) {
      vec4 av[C4];
      [[unroll]] for (int q = 0; q < C4; ++q) av[q] = a[abase + i * uint(C4) + uint(q)];
      float left = first ? INF : edge[ebase + i];  // D(i+1, j0)
      const float next_diag = left;
      [[unroll]] for (int jj = 0; jj < W; ++jj) {
        float s = 0.0;
        [[unroll]] for (int q = 0; q < C4; ++q) {
          const vec4 d = av[q] - bv[jj * C4 + q];
          s += dot(d, d);
        }
        const float up = r[jj];
        const float v = sqrt(s) + min(min(up, left), diag);
        diag = up;
        left = v;
        r[jj] = v;
      }
      if (!last) edge[ebase + i] = r[W - 1];
      diag = next_diag;
    }
    if (last) {
      const uint jl = pc.lb - 1u - j0;
      [[unroll]] for (int jj = 0; jj < W; ++jj)
        if (uint(jj) == jl) res = r[jj];
    }
  }
  result[p] = res;
}
