// BVH reading and writing. One header, one source; a hand-written scanner (no regex, no
// iostream per token) that keeps line numbers for errors. See docs/BVH.md for what it accepts.
#pragma once
#include <filesystem>
#include <string>
#include <string_view>

#include "core/fileio.hpp"
#include "rig/skeleton.hpp"

namespace anyrig {

/// Reads a BVH file. Throws InputError("FILE:LINE: problem") on anything it cannot accept.
BvhFile read_bvh(const std::filesystem::path& path);

/// Parses BVH text; `source` names it in error messages.
BvhFile parse_bvh(std::string_view text, const std::string& source);

/// BVH text for a rig and motion, with enough digits that reading it back gives the same
/// values to 1e-9 relative. Channel orders, names and offsets are written as given.
std::string format_bvh(const Skeleton& skeleton, const Motion& motion);

/// Writes format_bvh() to `path` through a temporary file and a rename, so a failure never
/// leaves half a file. Throws InputError naming the path when it cannot write.
void write_bvh(const std::filesystem::path& path, const Skeleton& skeleton, const Motion& motion);
/// The same, staged in `outputs` (one of its paths) to be committed with the others.
void write_bvh(OutputSet& outputs, const std::filesystem::path& path, const Skeleton& skeleton, const Motion& motion);

}  // namespace anyrig
