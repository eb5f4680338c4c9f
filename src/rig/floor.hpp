// Where a rig's floor is: how far above it the feet's lowest joints stand (the soles under
// them). A joint sits inside the foot, so a walk that puts its lowest foot joint on y = 0 sinks
// the character's soles through the floor by that much: a game character's toe joints stand 4
// to 7 cm above its ground root in its own walks (Bandai Namco's, Reallusion's), a skinned
// character's foot joints above the soles of its mesh. make_rig() finds it once
// (docs/PIPELINE.md §13, "the floor"); a generated walk stands that far up.
#pragma once
#include <string>
#include <vector>

#include "rig/kinematics.hpp"

namespace anyrig {

struct Rig;

/// How far above the floor a rig's lowest foot joints stand, and what told.
struct Sole {
  double depth = 0.0;  ///< rig units, 0 to a tenth of the body's height
  /// "mesh" (the skinned mesh's soles below the foot joints at rest), "ground root" (the rig's
  /// own motion, its feet over a root helper that stands on the ground), or "" (nothing tells:
  /// the lowest foot joint goes on the floor).
  std::string from;
};

/// The sole of `rig` (its layout and reference pose made): from `mesh_lows` where given
/// (GltfRig::mesh_lows, one per joint: the lowest rest vertex each joint moves most, NaN for
/// none) and the rest pose stands upright: the rest pose's lowest foot point (each leg's tip,
/// its End Site or its parent) over the lowest vertex of the feet (vertices moved most by the
/// ankle or a joint below it); else from `motion` (the rig's own, which may be null or empty)
/// where the rig has a root helper on the ground (Reference::root): over the frames, the 5th
/// percentile of the lowest foot point's height above the helper, the body stood up as
/// find_root_helper() does. A depth below 0 is 0; one above a tenth of the body's height is not
/// trusted (0, from "").
Sole find_sole(const Rig& rig, const Motion* motion, const std::vector<Vec3>* mesh_lows);

}  // namespace anyrig
