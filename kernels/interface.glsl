// The interface of every kernel with the host: workgroup size, binding indices (set 0) and
// push-constant blocks. host/vulkan_interface.hpp mirrors it in C++ (the structs under the
// same names with their sizes static_asserted; binding FOO_BAR is enumerator kFooBar), and
// tests/test_vulkan.cpp checks the compiled SPIR-V of every kernel against that mirror.
// Push-constant blocks are std430: the members below are all 4-byte scalars, laid out as the
// C++ structs are.
#ifndef ANYRIG_KERNELS_INTERFACE_GLSL
#define ANYRIG_KERNELS_INTERFACE_GLSL

// local_size_x of every kernel (y = z = 1).
const uint WORKGROUP_SIZE = 64u;

// gd.comp: one invocation per R targets of one problem.
const uint GD_M = 0u;  // problems x N x N: M = I - alpha G
const uint GD_B = 1u;  // columns x N: alpha B
const uint GD_PROBLEM = 2u;  // columns / R: the problem of each invocation
const uint GD_THETA = 3u;  // columns x N: the result
struct GdPush {
  uint groups;  // invocations with work (columns / R)
  uint iterations;
};

// gd_wide.comp: one workgroup per column (N > 16).
const uint GD_WIDE_G = 0u;  // problems x N x N
const uint GD_WIDE_B = 1u;  // columns x N
const uint GD_WIDE_PROBLEM = 2u;  // columns: the problem of each column
const uint GD_WIDE_THETA = 3u;  // columns x N: the result
struct GdWidePush {
  uint columns;  // workgroups with work (one dispatch covers a chunk's columns)
  uint iterations;
  float alpha;
};

// dtw.comp: one invocation per pair.
const uint DTW_A = 0u;  // pairs x la frames (vec4s)
const uint DTW_B = 1u;  // pairs x lb frames (vec4s)
const uint DTW_EDGE = 2u;  // pairs x la: D(i, j0) between column blocks
const uint DTW_RESULT = 3u;  // pairs
struct DtwPush {
  uint pairs;
  uint la;
  uint lb;
};

// kmeans_assign.comp: fused assignment and partial sums (centroids in a uniform buffer).
const uint ASSIGN_POINTS = 0u;  // n x D/4 vec4s
const uint ASSIGN_LABELS = 1u;  // n
const uint ASSIGN_CENTROIDS = 2u;  // K x D, a uniform buffer
const uint ASSIGN_PARTIALS = 3u;  // parts x K*(D+1)
const uint ASSIGN_CHANGED = 4u;  // one counter
struct KMeansAssignPush {
  uint n;  // points in this chunk
  uint part_base;  // first partial of this dispatch
};

// kmeans_assign_generic.comp: assignment for any k and d.
const uint GENERIC_POINTS = 0u;
const uint GENERIC_LABELS = 1u;
const uint GENERIC_CENTROIDS = 2u;
const uint GENERIC_CHANGED = 3u;
struct KMeansGenericPush {
  uint n;  // points in this chunk
};

// kmeans_reduce.comp: partial sums for any k and d.
const uint REDUCE_POINTS = 0u;
const uint REDUCE_LABELS = 1u;
const uint REDUCE_PARTIALS = 2u;
struct KMeansReducePush {
  uint n;  // points in this chunk
  uint part_base;  // first partial of this dispatch
  uint chunk_points;  // points a partial
};

// kmeans_update.comp: centroids from the partials.
const uint UPDATE_PARTIALS = 0u;
const uint UPDATE_CENTROIDS = 1u;
struct KMeansUpdatePush {
  uint parts;  // partials to add
};

#endif
