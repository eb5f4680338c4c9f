#version 450
// Batched gradient descent in Gram form, all iterations in one dispatch.
// One invocation per R consecutive targets of one problem (the host pads every problem's
// targets to a multiple of R): M = I - alpha G (N*N, shared by the R targets), alpha B and
// theta (R*N each) live in registers for every iteration; nothing is read inside the loop.
//   theta <- M theta + alpha B   (= theta - alpha (G theta - B)), theta starting at zero.
// M and alpha B are formed by the host in double. N and R are specialization constants, so
// every inner loop unrolls; R independent columns give the FMA pipes R*N independent chains
// (on llvmpipe one invocation is one SIMD lane and there is no other parallelism to hide
// the chain latency of one step behind).
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
#include "interface.glsl"
layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const int N = 9;
layout(constant_id = 1) const int R = 2;

layout(std430, set = 0, binding = GD_M) readonly buffer GBuf { float m[]; };       // problems x N x N
layout(std430, set = 0, binding = GD_B) readonly buffer BBuf { float b[]; };       // columns x N (alpha B)
layout(std430, set = 0, binding = GD_PROBLEM) readonly buffer PBuf { uint problem[]; };  // columns / R
layout(std430, set = 0, binding = GD_THETA) writeonly buffer TBuf { float theta[]; };  // columns x N

layout(push_constant) uniform GdPushBlock { GdPush pc; };

void main() {
  const uint v = gl_GlobalInvocationID.x;
  if (v >= pc.groups) return;
  const uint p = problem[v];
  float M[N * N];
  float B[R * N];
  float t[R * N];
  [[unroll]] for (int i = 0; i < N * N; ++i) M[i] = m[p * uint(N * N) + uint(i)];
  [[unroll]] for (int i = 0; i < R * N; ++i) {
    B[i] = b[v * uint(R * N) + uint(i)];
    t[i] = 0.0;
  }
  for (uint it = 0u; it < pc.iterations; ++it) {
    float s[R * N];
    [[unroll]] for (int i = 0; i < N; ++i)
      [[unroll]] for (int r = 0; r < R; ++r) s[r * N + i] = B[r * N + i];
    [[unroll]] for (int j = 0; j < N; ++j)
      [[unroll]] for (int i = 0; i < N; ++i)
        [[unroll]] for (int r = 0; r < R; ++r) s[r * N + i] = fma(M[i * N + j], t[r * N + j], s[r * N + i]);
    [[unroll]] for (int i = 0; i < R * N; ++i) t[i] = s[i];
  }
  [[unroll]] for (int i = 0; i < R * N; ++i) theta[v * uint(R * N) + uint(i)] = t[i];
}
