#version 450
// Batched gradient descent in Gram form, all iterations in one dispatch.
// One invocation per column (problem p, target t): theta (N values), alpha*G (N*N) and
// alpha*B (N) live in registers for every iteration; nothing is read inside the loop.
//   theta <- theta - (alpha G theta - alpha B), theta starting at zero.
// N is a specialization constant (<= 16), so every inner loop is unrolled.
#extension GL_EXT_control_flow_attributes : require
layout(local_size_x = 64) in;
layout(constant_id = 0) const int N = 9;

layout(std430, set = 0, binding = 0) readonly buffer GBuf { float g[]; };       // problems x N x N
layout(std430, set = 0, binding = 1) readonly buffer BBuf { float b[]; };       // columns x N
layout(std430, set = 0, binding = 2) readonly buffer PBuf { uint problem[]; };  // columns
layout(std430, set = 0, binding = 3) writeonly buffer TBuf { float theta[]; };  // columns x N

layout(push_constant) uniform Push {
  uint columns;
  uint iterations;
  float alpha;
} pc;

void main() {
  const uint c = gl_GlobalInvocationID.x;
  if (c >= pc.columns) return;
  const uint p = problem[c];
  float G[N * N];
  float B[N];
  float t[N];
  [[unroll]] for (int i = 0; i < N * N; ++i) G[i] = pc.alpha * g[p * uint(N * N) + uint(i)];
  [[unroll]] for (int i = 0; i < N; ++i) {
    B[i] = pc.alpha * b[c * uint(N) + uint(i)];
    t[i] = 0.0;
  }
  for (uint it = 0u; it < pc.iterations; ++it) {
    float r[N];
    [[unroll]] for (int i = 0; i < N; ++i) {
      float s = -B[i];
      [[unroll]] for (int j = 0; j < N; ++j) s = fma(G[i * N + j], t[j], s);
      r[i] = s;
    }
    [[unroll]] for (int i = 0; i < N; ++i) t[i] -= r[i];
  }
  [[unroll]] for (int i = 0; i < N; ++i) theta[c * uint(N) + uint(i)] = t[i];
}
