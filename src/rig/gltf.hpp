// glTF 2.0 rigs in and out (docs/GLTF.md). Reading: tinygltf parses the file (JSON or GLB,
// base64 and external buffers); this file turns one skin's joints, and the nodes between them,
// into a Skeleton in the asset's own space (Y-up metres), each node's rest rotation baked into
// its children's offsets and kept beside the skeleton for writing back. Writing: the input
// asset as it was, every byte of its JSON and buffers kept, with one animation added on the
// joint nodes.
#pragma once
#include "core/fileio.hpp"
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rig/kinematics.hpp"
#include "rig/rig.hpp"

namespace anyrig {

/// The parsed document (its JSON and the bytes of its buffers), kept to write it back.
struct GltfAsset;

/// One glTF file as read: the rig as a BVH file would give it, plus what writing back needs.
struct GltfRig {
  /// source, skeleton (joints[0] the root, 6 channels Xposition Yposition Zposition Zrotation
  /// Yrotation Xrotation; every other joint 3, Zrotation Yrotation Xrotation; offsets in the
  /// asset's world space, rest rotations baked in) and the first animation sampled to frames
  /// (0 frames where the file has none).
  BvhFile file;
  std::vector<int> nodes;       ///< the glTF node of each joint
  std::vector<Quat> rest_world;  ///< each joint's rest rotation in world space (identity for a BVH rig)
  std::vector<double> rest_scale;  ///< each joint's world scale at rest (uniform)
  std::string animation;       ///< name of the animation sampled into file.motion ("" if none)
  /// For each joint, of the skinned mesh vertices that joint moves most at rest (the skin's
  /// meshes posed by the skinning formula, in world space), the lowest (least y) and the one
  /// farthest from the joint; NaN where no vertex follows it most, or the character has no
  /// mesh. make_rig reads the soles from the lows and a leaf foot's toe from the tips.
  MeshPoints mesh;
  std::shared_ptr<const GltfAsset> asset;
};

/// Whether `path` ends in .gltf or .glb (any case).
bool is_gltf_path(const std::filesystem::path& path);

/// Reads a .gltf or .glb file. Throws InputError("FILE: problem") for a file tinygltf refuses
/// and for one anyrig cannot use as a rig: no skin, a node with two parents or in a cycle,
/// non-finite numbers, an accessor outside its buffer, a rest scale that is not uniform.
GltfRig read_gltf(const std::filesystem::path& path);

/// The same from the file's bytes; `source` names it in errors, external buffers are looked
/// up in `base_dir`.
GltfRig parse_gltf(std::string_view bytes, const std::string& source, const std::filesystem::path& base_dir);

/// A skeleton-only asset for a BVH rig: one node per joint (translation = OFFSET) under a
/// node named after the file that scales by `metres_per_unit`, and a skin over the joints, so
/// that importers make bones of them. No mesh. (A generated walk stands up +Y whatever the
/// rig's rest pose, so no turn is needed.)
GltfRig gltf_from_skeleton(const Skeleton& skeleton, const std::string& source, double metres_per_unit);

/// Metres per unit of a rig `height` units tall: centimetres, millimetres, inches, CMU units
/// or metres where the height is a person's in those units, else 1.
double metres_per_unit(double height);

/// The joint that carries the travel in a written animation: travel_joint() with
/// RootMotion::automatic (docs/RIGS.md), the joint the BVH path moves.
int root_motion_joint(const Rig& rig);

/// What to add to the asset.
struct GltfAnimationOptions {
  std::string name = "walk";  ///< made unique among the asset's animations ("walk_1", ...)
  int travel_joint = 0;       ///< root_motion_joint(): gets a translation channel
  bool loop = true;           ///< recorded in the animation's extras
};

/// The asset with one animation added: every joint's rotation (and the translation of the
/// travel joint and of every joint with position channels) at each frame of `motion` (a
/// motion of rig.file.skeleton), key f at f * motion.frame_time seconds. Returns GLB bytes
/// (`binary`) or a .gltf JSON with its buffer and images as data URIs.
std::string format_gltf(const GltfRig& rig, const Motion& motion, const GltfAnimationOptions& options, bool binary);

/// Writes format_gltf() to `path` (GLB for .glb, else JSON) through a temporary file and a
/// rename. Throws InputError naming the path when it cannot write or an external image is
/// missing.
void write_gltf(const std::filesystem::path& path, const GltfRig& rig, const Motion& motion,
                const GltfAnimationOptions& options);
/// The same, staged in `outputs` (written when they are committed).
void write_gltf(OutputSet& outputs, const std::filesystem::path& path, const GltfRig& rig, const Motion& motion,
                const GltfAnimationOptions& options);

/// The rig and motion of a .bvh, .gltf or .glb file (by extension), as read_bvh gives them.
BvhFile read_rig_file(const std::filesystem::path& path);

}  // namespace anyrig
