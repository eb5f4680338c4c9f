// The rig: joints in depth-first order (parents before children), their offsets, channels and
// End Sites, as a BVH HIERARCHY declares them. A Motion holds the channel values per frame.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace anyrig {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

enum class ChannelType : std::uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

inline bool is_rotation(ChannelType c) { return c >= ChannelType::Xrotation; }
inline bool is_position(ChannelType c) { return c <= ChannelType::Zposition; }
/// 0, 1 or 2 for the axis X, Y or Z of a channel.
inline int channel_axis(ChannelType c) { return static_cast<int>(c) % 3; }
/// "Xposition", ..., "Zrotation" as BVH spells them.
const char* channel_name(ChannelType c);

struct Joint {
  std::string name;
  int parent = -1;                    ///< index into Skeleton::joints; -1 for the root
  Vec3 offset = Vec3::Zero();         ///< OFFSET, in the file's units
  std::vector<ChannelType> channels;  ///< in the order the file declares them
  int first_channel = 0;              ///< index of channels[0] within one motion frame
  std::vector<int> children;
  bool has_end_site = false;
  Vec3 end_site = Vec3::Zero();       ///< End Site OFFSET, when has_end_site
  std::string end_site_name;          ///< the word after "End Site", if the file names one

  bool has_position_channels() const;
  int rotation_channel_count() const;
  /// Axes (0=X, 1=Y, 2=Z) of the rotation channels in declared order, e.g. {2,1,0} for ZYX.
  std::vector<int> rotation_axes() const;
  /// Declared rotation order as letters, e.g. "ZYX"; "" when the joint has no rotation channel.
  std::string rotation_order() const;
};

struct Skeleton {
  std::vector<Joint> joints;  ///< depth-first; joints[0] is the root

  int size() const { return static_cast<int>(joints.size()); }
  int channel_count() const;
  int depth(int j) const;  ///< root = 0
  /// Whether joint j is `top` or lies below it (false for j = -1).
  bool in_subtree(int top, int j) const;
  /// One past the last joint of j's subtree: joints are stored depth-first, so the subtree of
  /// j is the index range [j, subtree_end(j)).
  int subtree_end(int j) const;
  /// Slash-separated names from the root, e.g. "Hips/LeftUpLeg/LeftLeg".
  std::string path(int j) const;
  int find(const std::string& name) const;  ///< -1 when absent

  /// Records every joint's depth and subtree end, in one pass, so that depth(), in_subtree()
  /// and subtree_end() answer in constant time instead of walking the parent chain (which
  /// makes a loop over the joints of a deep rig quadratic). parse_bvh() and make_rig() call
  /// it; whoever changes `joints` afterwards calls it again (or the answers are stale). A
  /// skeleton that is not stored depth-first (a parent after its child, a subtree split) is
  /// not indexed, and the queries walk the parents as they do on a skeleton never indexed.
  void index_topology();
  bool topology_indexed() const { return !depth_.empty() && depth_.size() == joints.size(); }

 private:
  std::vector<int> depth_;  ///< per joint, when indexed
  std::vector<int> end_;    ///< per joint, when indexed: one past its subtree's last joint
};

/// Channel values of every frame, row-major: frames x channels.
struct Motion {
  int frames = 0;
  int channels = 0;
  double frame_time = 1.0 / 30.0;  ///< seconds per frame
  std::vector<double> values;

  double fps() const { return frame_time > 0 ? 1.0 / frame_time : 0.0; }
  const double* frame(int f) const { return values.data() + static_cast<std::size_t>(f) * channels; }
  double* frame(int f) { return values.data() + static_cast<std::size_t>(f) * channels; }
};

/// One BVH file as read: where it came from, the rig and its motion (zero frames allowed).
struct BvhFile {
  std::string source;  ///< path or name used in error messages
  Skeleton skeleton;
  Motion motion;
};

}  // namespace anyrig
