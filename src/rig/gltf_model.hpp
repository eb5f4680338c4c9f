// tinygltf, as the rig stage compiles it (images neither decoded nor read: anyrig copies them
// through as bytes), and the reader's pieces shared between its files. Internal to rig/gltf_*.
#pragma once
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "rig/gltf.hpp"

namespace anyrig {

/// A node's own transform at rest: its matrix, or T * R * S. Throws InputError naming
/// `source` for a non-finite or non-affine one.
Eigen::Matrix4d gltf_rest_local(const tinygltf::Model& m, int node, const std::string& source);

/// The values of accessor `index` as doubles (normalised integers mapped to [-1, 1] or [0, 1]),
/// `components` per element. Throws InputError naming `source` and `what` for an index, type or
/// range outside the file, a sparse accessor, or a non-finite value. With `integers`, bytes and
/// shorts that are not normalised are read as they are (JOINTS_0, a quantized POSITION).
std::vector<double> gltf_accessor(const tinygltf::Model& m, int index, int components, const std::string& source,
                                  const std::string& what, bool integers = false);

/// Animation `animation` sampled at a constant rate into the channels of rig.file.skeleton
/// (rig.nodes, rig.rest_world set): the rate from its keys (docs/GLTF.md), each joint's
/// rotation relative to its parent in the rest-baked skeleton, the root's world position.
/// `parent` is every node's parent.
Motion gltf_sample_animation(const tinygltf::Model& m, int animation, const std::vector<int>& parent,
                             const GltfRig& rig, const std::string& source);

}  // namespace anyrig
