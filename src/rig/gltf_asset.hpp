// What a read glTF file keeps for writing it back (rig/gltf.hpp): its JSON as it was and the
// bytes of its buffers, shared by the reader and the writer only.
#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rig/gltf.hpp"

namespace anyrig {

struct GltfAsset {
  nlohmann::ordered_json doc;        ///< the document's JSON, untouched (its keys in their order)
  std::vector<std::string> buffers;  ///< each buffer's bytes (GLB chunk, data URI or file)
  std::filesystem::path base_dir;    ///< where the file's relative URIs (images) are
  /// World rest transform of the root joint's parent node (identity at a scene root), the
  /// space the root joint's translation is written in.
  Eigen::Matrix4d root_parent = Eigen::Matrix4d::Identity();
};

}  // namespace anyrig
