// The preview page: one self-contained HTML file that plays a walk (BVH or glTF) on loop on a
// ground grid, with orbit controls, a timeline, the frame rate and the skinned mesh where there
// is one; three.js and its loaders (Debian's libjs-three) are inlined, nothing is fetched.
#pragma once
#include <string>

namespace anyrig::cli {

/// Writes the page to `html` (atomically) for `walk` (.bvh, .glb or a self-contained .gltf)
/// and, where `compare` is not empty, a second walk beside it. Throws InputError naming the
/// file for a walk that does not read or a missing three.js.
void write_preview(const std::string& html, const std::string& walk, const std::string& compare);

}  // namespace anyrig::cli
