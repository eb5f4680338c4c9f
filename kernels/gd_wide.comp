#version 450
// Batched gradient descent for wide problems (N > 16 coefficients): one workgroup per column,
// theta in shared memory, each invocation owning the rows lid, lid + WORKGROUP_SIZE, ... of
// G theta - B.
// All iterations in one dispatch. Same update as gd.comp.
#extension GL_GOOGLE_include_directive : require
#include "interface.glsl"
layout(local_size_x = WORKGROUP_SIZE) in;
layout(constant_id = 0) const int N = 64;             // coefficients (shared array size)
layout(constant_id = 1) const int ROWS = 1;           // ceil(N / WORKGROUP_SIZE)

layout(std430, set = 0, binding = GD_WIDE_G) readonly buffer GBuf { float g[]; };
layout(std430, set = 0, binding = GD_WIDE_B) readonly buffer BBuf { float b[]; };
layout(std430, set = 0, binding = GD_WIDE_PROBLEM) readonly buffer PBuf { uint problem[]; };
layout(std430, set = 0, binding = GD_WIDE_THETA) writeonly buffer TBuf { float theta[]; };

layout(push_constant) uniform GdWidePushBlock { GdWidePush pc; };

shared float t[N];

void main() {
  const uint c = gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  if (c >= pc.columns) return;  // uniform over the workgroup
  const uint p = problem[c];
  const uint gbase = p * uint(N) * uint(N);
  float bl[ROWS];
  for (int q = 0; q < ROWS; ++q) {
    const uint i = lid + WORKGROUP_SIZE * uint(q);
    bl[q] = i < uint(N) ? pc.alpha * b[c * uint(N) + i] : 0.0;
    if (i < uint(N)) t[i] = 0.0;
  }
  barrier();
  for (uint it = 0u; it < pc.iterations; ++it) {
    float r[ROWS];
    for (int q = 0; q < ROWS; ++q) {
      const uint i = lid + WORKGROUP_SIZE * uint(q);
      float s = -bl[q];
      if (i < uint(N)) {
        const uint row = gbase + i * uint(N);
        for (uint j = 0u; j < uint(N); ++j) s = fma(pc.alpha * g[row + j], t[j], s);
      }
      r[q] = s;
    }
    barrier();
    for (int q = 0; q < ROWS; ++q) {
      const uint i = lid + WORKGROUP_SIZE * uint(q);
      if (i < uint(N)) t[i] -= r[q];
    }
    barrier();
  }
  for (int q = 0; q < ROWS; ++q) {
    const uint i = lid + WORKGROUP_SIZE * uint(q);
    if (i < uint(N)) theta[c * uint(N) + i] = t[i];
  }
}
