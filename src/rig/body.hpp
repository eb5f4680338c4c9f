// The body of a rig: which joints are the hub (pelvis), the legs, the spine, the arms and the
// head, found from the hierarchy's topology and bone lengths (mirror-image limbs), with the
// joint names helping to tell left from right; and the body map, every joint's role in it
// (docs/BODYMAP.md). rig/rig.hpp builds it once per rig.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "rig/skeleton.hpp"

namespace anyrig {

/// A joint's part of the body. Extras (tails, props, wings, helpers, twist and face bones) are
/// not part of it: they count in no feature, target, height or scale, and keep their rest
/// relation to their parent in a generated walk.
enum class BodyRole : std::uint8_t {
  root,    ///< above the hub: a ground or root helper, a scene node
  hub,     ///< the pelvis: where the legs and the spine meet (and a pelvis joint below it)
  leg,     ///< hip to toe
  spine,   ///< from the hub up to the chest
  head,    ///< neck and head
  arm,     ///< clavicle to hand
  finger,  ///< under the hand
  /// A cut in one limb bone (Rigify's DEF-upper_arm.L.001, MakeHuman's upperarm02, Daz's
  /// ShldrTwist after ShldrBend): posed along the bone it continues, from the body joint above
  /// it to the one below, and not predicted itself (no feature, no target, no height).
  segment,
  extra,   ///< not part of the body
};
constexpr int kBodyRoles = 9;  ///< BodyRole's values, root to extra
const char* role_name(BodyRole role);
/// "root", "hub", ..., "extra"; throws std::invalid_argument naming the word otherwise.
BodyRole parse_role(const std::string& word);

/// One joint's entry in the body map.
struct JointRole {
  BodyRole role = BodyRole::extra;
  int side = 0;          ///< +1 left, -1 right, 0 centre or unknown
  std::string reason;    ///< why the role was chosen, for `anyrig info --map`
  /// Whether the joint's End Site counts as a point of the body (its height and the bone it
  /// ends); false for extras and for an End Site beyond a joint that itself marks the end.
  bool end_site_counts = true;
  /// Whether the joint marks the end of its parent's bone, as an End Site does: a body joint with
  /// no children whose name ends in End or Nub (Mixamo's LeftToe_End and HeadTop_End, 3ds Max's
  /// Bip01 L Toe0Nub). A generated walk aims no bone of its parent at it (the parent keeps its
  /// carried relation, as a joint with only an End Site does: CMU's LeftToeBase, Head); it
  /// stands at its rest offset. Its own End Site, where it has one, does not count.
  bool marks_end = false;
  /// Whether the joint's position counts in the body's height: a body joint's does, an
  /// extra's does not, except a face bone under a head that has nothing else to show its
  /// extent (no End Site, no body joint below it: Reallusion's head, whose top is its face).
  bool height_counts = true;
  /// An IK helper named after a body joint (Unreal's ik_foot_l after foot_l, ik_hand_gun after
  /// hand_r): that joint, whose world rotation (and position, where the helper has position
  /// channels) it copies in a generated walk, as an engine's IK reads it; -1 for none.
  int follows = -1;
};

/// Roles given by hand (`--map FILE.json`), by joint name; they win over the ones found.
struct RoleOverrides {
  std::string source;                     ///< the file they came from, for error messages
  std::map<std::string, BodyRole> roles;  ///< joint name -> role
};

/// The structure of a humanoid rig found from its topology: the hub (the first joint from the
/// root with three or more children), its legs and its spine branch; and the role of every
/// joint (the body map).
struct RigLayout {
  int hub = 0;
  int spine = -1;              ///< first joint of the spine branch (the largest subtree)
  std::vector<int> legs;       ///< first joint of each leg branch (two, when found)
  std::vector<int> leg_tips;   ///< deepest joint of each leg branch, or the joint carrying its toes
  std::vector<int> arms;       ///< first joint of each arm branch (two, when found)
  std::vector<int> arm_tips;   ///< deepest joint of each arm branch, or the joint carrying its fingers
  int head = -1;               ///< deepest joint of the spine branch outside the arms
  std::vector<JointRole> roles;  ///< one per joint (empty on a layout built by hand: all body)

  /// Whether joint j is part of the body (not an extra, not a segment): it has features and
  /// targets, and counts in the height.
  bool body(int j) const {
    return roles.empty() || (roles[j].role != BodyRole::extra && roles[j].role != BodyRole::segment);
  }
  /// Whether joint j is posed to the body's targets (a body joint or a segment; an extra keeps
  /// its rest relation to its parent).
  bool posed(int j) const { return roles.empty() || roles[j].role != BodyRole::extra; }
  /// Whether joint j is a segment (BodyRole::segment); false for -1 (above the root).
  bool segment(int j) const { return j >= 0 && !roles.empty() && roles[j].role == BodyRole::segment; }
  /// The nearest joint above j that is no segment (its parent on a rig without segments; -1
  /// above the root): the joint a body joint's bone starts from.
  int body_parent(const Skeleton& skeleton, int j) const;
  /// Segments above joint j (0 on a rig without them).
  int segments_above(const Skeleton& skeleton, int j) const;
  /// Whether joint j's End Site counts as a point of the body (JointRole::end_site_counts).
  bool end_site_counts(int j) const { return roles.empty() || roles[j].end_site_counts; }
  /// Whether joint j marks the end of its parent's bone (JointRole::marks_end).
  bool marks_end(int j) const { return !roles.empty() && roles[j].marks_end; }
  /// Whether joint j's position counts in the body's height (JointRole::height_counts).
  bool height_counts(int j) const { return roles.empty() || roles[j].height_counts; }
  /// What the body lacks for a walk ("no pair of legs: ..."), or "" when it has legs, a hub
  /// and a spine.
  std::string missing() const;
};
/// Legs: the pair of sibling branches (chains of three joints or more) nearest to mirror
/// images (subtree size, chain length, bone lengths), at the shallowest joint that has one;
/// the hub is where they and the spine (the largest other branch) meet, walking up past a
/// pelvis joint that carries only the legs. Arms: the same search inside the spine branch.
/// Left first where the joint names tell ("Left", "L_", "_L", "LHip"), else sibling order.
/// Rigs with no mirror pair fall back to the first joint with three or more children.
/// Joints whose names say they are no body part (tail, wing, prop, twist, IK helper, face,
/// docs/BODYMAP.md) and subtrees without channels take no part in the search. Then every joint
/// gets its role (RigLayout::roles). `overrides` (joint name to role) win over what is found;
/// where they give a body role the search did not, the layout is rebuilt from the roles.
/// Throws std::invalid_argument for an override naming a joint the rig does not have.
RigLayout find_layout(const Skeleton& skeleton, const RoleOverrides* overrides = nullptr);

/// Body map overrides from a JSON file (docs/BODYMAP.md): {"roles": {"JointName": "extra",
/// ...}}. Throws InputError naming the file for a file that cannot be read or parsed, or an
/// unknown role.
RoleOverrides read_role_overrides(const std::string& path);

/// Children of joint j that are part of the body, looking through segments (an upper arm cut
/// in two has the forearm as its one body child).
int body_children(const Skeleton& skeleton, const RigLayout& layout, int j);

/// Side of a joint from its name: +1 left, -1 right, 0 unknown. Tokens split at non-letters
/// and lower-to-upper case changes ("LeftUpLeg", "l_thigh", "CC_Base_L_Thigh", "UpperLeg_L"),
/// or a leading capital L or R before another capital ("LHipJoint").
int name_side(const std::string& name);

/// Joints in the subtree of each joint, itself included.
std::vector<int> subtree_sizes(const Skeleton& skeleton);

/// Up and forward of the body in a pose (world positions of the joints and of their End Sites,
/// a joint's own position where it has none): up from the hub up the spine to the chest (the
/// first joint where the spine branches), forward from the legs, square to up and to the line
/// between the feet. False where the layout or the pose cannot tell.
bool body_axes(const Skeleton& skeleton, const RigLayout& layout, const std::vector<Vec3>& joints,
               const std::vector<Vec3>& end_sites, Vec3& up, Vec3& forward);

}  // namespace anyrig
