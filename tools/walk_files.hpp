// The files of generate: a rig read from BVH or glTF, the walk written by the output's
// extension (.bvh, .glb, .gltf), and one walk per rig of a folder. The formats themselves are
// rig/bvh.hpp and rig/gltf.hpp; this is the command line's choice between them.
#pragma once
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/fileio.hpp"
#include "rig/gltf.hpp"

namespace anyrig::cli {

/// A rig as generate reads it: the skeleton and its own motion, and for a glTF rig the asset
/// the walk is written back into.
struct RigInput {
  BvhFile file;
  std::shared_ptr<const GltfRig> gltf;  ///< null for a BVH rig
};

/// Reads a .bvh, .gltf or .glb rig (by extension).
RigInput read_rig_input(const std::string& path);

/// make_rig of the input's skeleton and own motion, a glTF character's soles from its mesh.
Rig make_rig(const RigInput& input, ReferenceMode mode, const RoleOverrides* overrides = nullptr);

/// Whether a walk written to `path` is glTF (.glb, .gltf): its animation ends on a closing key,
/// the first pose again, so that players loop it seamlessly.
bool writes_gltf(const std::string& path);

/// Writes `motion` (of input.file.skeleton) to `path`: BVH for .bvh; glTF for .glb or .gltf,
/// the input asset with the walk added for a glTF rig, a skeleton in metres for a BVH rig
/// (`rig` is make_rig's of the input, for the travel joint and the units).
/// The file is staged in `outputs` (written when they are committed, with the others).
void write_walk(OutputSet& outputs, const std::string& path, const RigInput& input, const Rig& rig, const Motion& motion);

/// One walk per rig file (.bvh, .gltf, .glb) of `rig_dir`, written to `out_dir` as STEM_walk
/// with the rig's own extension through `one(rig, output)`. A rig that fails is reported on
/// stderr in one line and the rest are written. Returns 0 when every rig was written, else 1,
/// and `summary` lists each rig with its output or its error.
int generate_folder(const std::string& rig_dir, const std::string& out_dir,
                    const std::function<int(const std::string& rig, const std::string& out)>& one,
                    nlohmann::json& summary);

}  // namespace anyrig::cli
