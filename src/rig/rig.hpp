// The rig model: a skeleton with the layout of its body (which joints are the hub, legs, spine,
// arms and head) and its upright reference pose, built once by make_rig() and passed on to
// every later stage. This is the one place where a joint's role is decided; nothing after it
// looks the layout up again.
#pragma once
#include <string>

#include "rig/body.hpp"
#include "rig/floor.hpp"
#include "rig/reference.hpp"
#include "rig/skeleton.hpp"

namespace anyrig {

struct Rig {
  Skeleton skeleton;
  RigLayout layout;     ///< the body's parts and every joint's role in it (find_layout)
  Reference reference;  ///< the upright reference pose and the map to normalised units
  Sole sole;            ///< how far above the floor its lowest foot joints stand (find_sole)

  int size() const { return skeleton.size(); }
};

/// The rig of `skeleton`: its layout, then its reference pose in `mode` (the first frame of
/// `motion`, which may be null or empty, helps where the rest pose does not stand). Throws
/// InputError naming `source` for a rig reference_pose() refuses, or for `overrides` (the body
/// map given by hand, by joint name) naming a joint the rig does not have. Its sole from
/// `mesh` (a glTF character's, GltfRig::mesh) or its own motion (find_sole); a leg ending in a
/// leaf joint with no End Site, and such a head, get one at the mesh's tip (end_sites_from_mesh).
Rig make_rig(Skeleton skeleton, const Motion* motion, const std::string& source,
             ReferenceMode mode = ReferenceMode::paper, const RoleOverrides* overrides = nullptr,
             const MeshPoints* mesh = nullptr);

}  // namespace anyrig
