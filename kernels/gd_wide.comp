#version 450
// Batched gradient descent for wide problems (N > 16 coefficients): one workgroup per column,
// theta in shared memory, each invocation owning the rows lid, lid+64, ... of G theta - B.
// All iterations in one dispatch. Same update as gd.comp.
layout(local_size_x = 64) in;
layout(constant_id = 0) const int N = 64;             // coefficients (shared array size)
layout(constant_id = 1) const int ROWS = 1;           // ceil(N / 64)

layout(std430, set = 0, binding = 0) readonly buffer GBuf { float g[]; };
layout(std430, set = 0, binding = 1) readonly buffer BBuf { float b[]; };
layout(std430, set = 0, binding = 2) readonly buffer PBuf { uint problem[]; };
layout(std430, set = 0, binding = 3) writeonly buffer TBuf { float theta[]; };

layout(push_constant) uniform Push {
  uint columns;
  uint iterations;
  float alpha;
  uint first_column;  // this dispatch's first column (workgroup count limits)
} pc;

shared float t[N];

void main() {
  const uint c = pc.first_column + gl_WorkGroupID.x;
  const uint lid = gl_LocalInvocationID.x;
  if (c >= pc.columns) return;  // uniform over the workgroup
  const uint p = problem[c];
  const uint gbase = p * uint(N) * uint(N);
  float bl[ROWS];
  for (int q = 0; q < ROWS; ++q) {
    const uint i = lid + 64u * uint(q);
    bl[q] = i < uint(N) ? pc.alpha * b[c * uint(N) + i] : 0.0;
    if (i < uint(N)) t[i] = 0.0;
  }
  barrier();
  for (uint it = 0u; it < pc.iterations; ++it) {
    float r[ROWS];
    for (int q = 0; q < ROWS; ++q) {
      const uint i = lid + 64u * uint(q);
      float s = -bl[q];
      if (i < uint(N)) {
        const uint row = gbase + i * uint(N);
        for (uint j = 0u; j < uint(N); ++j) s = fma(pc.alpha * g[row + j], t[j], s);
      }
      r[q] = s;
    }
    barrier();
    for (int q = 0; q < ROWS; ++q) {
      const uint i = lid + 64u * uint(q);
      if (i < uint(N)) t[i] -= r[q];
    }
    barrier();
  }
  for (int q = 0; q < ROWS; ++q) {
    const uint i = lid + 64u * uint(q);
    if (i < uint(N)) theta[c * uint(N) + i] = t[i];
  }
}
