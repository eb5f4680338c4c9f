#include "rig/rig.hpp"

#include <utility>

namespace anyrig {

Rig make_rig(Skeleton skeleton, const Motion* motion, const std::string& source, ReferenceMode mode) {
  Rig rig;
  rig.skeleton = std::move(skeleton);
  rig.skeleton.index_topology();
  rig.layout = find_layout(rig.skeleton);
  rig.reference = reference_pose(rig.skeleton, rig.layout, motion, source, mode);
  return rig;
}

}  // namespace anyrig
