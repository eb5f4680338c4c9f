#include "rig/rig.hpp"

#include <stdexcept>
#include <utility>

#include "core/error.hpp"

namespace anyrig {

Rig make_rig(Skeleton skeleton, const Motion* motion, const std::string& source, ReferenceMode mode,
             const RoleOverrides* overrides, const MeshPoints* mesh) {
  Rig rig;
  rig.skeleton = std::move(skeleton);
  rig.skeleton.index_topology();
  try {
    rig.layout = find_layout(rig.skeleton, overrides);
  } catch (const std::invalid_argument& e) {
    throw InputError(source, 0, e.what());
  }
  if (mesh) end_sites_from_mesh(rig.skeleton, rig.layout, *mesh);
  rig.reference = reference_pose(rig.skeleton, rig.layout, motion, source, mode);
  rig.sole = find_sole(rig, motion, mesh);
  return rig;
}

}  // namespace anyrig
