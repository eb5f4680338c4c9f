// Where a rig's floor is: how far above it the feet's lowest joints stand (the soles under
// them). A joint sits inside the foot, so a walk that puts its lowest foot joint on y = 0 sinks
// the character's soles through the floor by that much: a game character's toe joints stand 4
// to 7 cm above its ground root in its own walks (Bandai Namco's, Reallusion's), a skinned
// character's foot joints above the soles of its mesh. make_rig() finds it once
// (docs/PIPELINE.md §13, "the floor"); a generated walk stands that far up.
#pragma once
#include <string>
#include <vector>

#include "rig/body.hpp"
#include "rig/kinematics.hpp"

namespace anyrig {

struct Rig;

/// What a skinned mesh tells of a rig (GltfRig::mesh): for each joint, of the rest vertices it
/// moves most (in the skeleton's rest space), the lowest and the one farthest from the joint;
/// NaN where no vertex follows it most, or the character has no mesh.
struct MeshPoints {
  std::vector<Vec3> lows, tips;
};

/// How far above the floor a rig's lowest foot joints stand, and what told.
struct Sole {
  double depth = 0.0;  ///< rig units, 0 to a tenth of the body's height
  /// "mesh" (the skinned mesh's soles below the foot joints at rest), "ground root" (the rig's
  /// own motion, its feet over a root helper that stands on the ground), or "" (nothing tells:
  /// the lowest foot joint goes on the floor).
  std::string from;
};

/// The ends of the body where the file has none (a glTF file has no bone tails: a character
/// whose foot and head bones are leaves, as Blender exports one, had no point of the foot in
/// front of its ankle and nothing above its head joint): each leg tip and the head of `layout`
/// that is a leaf with no End Site gets one at the vertex of `mesh` it moves most that is
/// farthest from it at rest (the shoe's tip, the top of the head), as a BVH file's End Site
/// stands at a bone's tail. Joints with an End Site or children, and joints no vertex follows,
/// are left alone.
void end_sites_from_mesh(Skeleton& skeleton, const RigLayout& layout, const MeshPoints& mesh);

/// The sole of `rig` (its layout and reference pose made): from `mesh` where given
/// (GltfRig::mesh: MeshPoints::lows, the lowest rest vertex each joint moves most) and the rest
/// pose stands upright: the rest pose's lowest foot point (each leg's foot_points(): ball, toe
/// tip, ankle) over the lowest vertex of the feet (vertices moved most by the ankle or a joint
/// below it); else from `motion` (the rig's own, which may be null or empty)
/// where the rig has a root helper on the ground (Reference::root): over the frames, the 5th
/// percentile of the lowest foot point's height above the helper, the body stood up as
/// find_root_helper() does. A depth below 0 is 0; one above a tenth of the body's height is not
/// trusted (0, from "").
Sole find_sole(const Rig& rig, const Motion* motion, const MeshPoints* mesh);

}  // namespace anyrig
