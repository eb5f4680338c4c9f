// Hierarchy edits for tests: rigs with extra bones added, parts removed, names prefixed or
// every joint's channels changed, made from a real or procedural BVH file. Each edit keeps the
// motion consistent: every joint that stays keeps its channel values frame by frame, a new
// joint or channel holds its rest value (zero rotation, its OFFSET as position), so the body
// moves exactly as before. Not part of the library.
#pragma once
#include <string>

#include "rig/skeleton.hpp"

namespace anyrig::testing {

/// Adds a chain of `joints` joints under the joint named `parent`, named `name` + "1", "2",
/// ...; each OFFSET is `bone` and the last has an End Site `bone` further. `channels` per
/// new joint: 0 (none), 3 (ZXY rotation) or 6 (XYZ position, ZXY rotation). Appended after
/// the parent's other children (a leaf parent loses its End Site, as BVH writes). Throws std::invalid_argument for an unknown parent or channel
/// count.
void add_chain(BvhFile& file, const std::string& parent, const std::string& name, int joints, const Vec3& bone,
               int channels = 3);

/// Cuts the bone ending at `joint` in two at `t` (0 to 1) of its length: a new joint `name`
/// (3 rotation channels at rest) between its parent and it, in line with the bone (Rigify's
/// .001 bones). The body moves as before. Throws std::invalid_argument for an unknown joint or
/// the root.
void cut_bone(BvhFile& file, const std::string& joint, const std::string& name, double t = 0.5);

/// Removes the joint named `joint` and everything below it (with their channels). The parent
/// that is left without children gets an End Site at the removed joint's OFFSET. Throws
/// std::invalid_argument for an unknown joint or the root.
void remove_subtree(BvhFile& file, const std::string& joint);

/// Puts `prefix` before every joint name ("mixamorig:").
void rename_with_prefix(BvhFile& file, const std::string& prefix);

/// Every joint's channels: 6 (XYZ position then the joint's rotation channels; a position
/// added holds the OFFSET) or 3 (rotation only; the root keeps its position channels).
/// Throws std::invalid_argument for another count.
void set_channels(BvhFile& file, int channels);

}  // namespace anyrig::testing
