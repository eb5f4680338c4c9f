// The joint table: every joint of every clip as one row of features (paper III-B) and one row
// of target curves (six channels x T frames).
#pragma once
#include <string>
#include <vector>

#include "motion/clip.hpp"
#include "compute/compute.hpp"

namespace anyrig {

/// Which features describe a joint. Paper default: position, offset, depth, children.
struct FeatureSet {
  bool position = true;   ///< reference-pose absolute position (3)
  bool offset = true;     ///< offset from the parent in the reference pose (3)
  bool depth = true;      ///< depth in the hierarchy, root = 0 (1)
  bool children = true;   ///< number of children (1)
  /// The joint's animation curve (translation, 3 x T) for the clustering (the paper's
  /// "with curve" variants). At prediction time a new rig has no curve: its joints are
  /// assigned on the other features alone.
  bool curve = false;

  /// Parses "position,offset,depth,children[,curve]"; throws std::invalid_argument naming
  /// an unknown word or an empty set.
  static FeatureSet parse(const std::string& list);
  std::string to_string() const;
  /// Count of the rig features (everything but the curve).
  int rig_count() const;
};

/// Target layout: row = [tx(T) ty(T) tz(T) rx(T) ry(T) rz(T)].
constexpr int kChannels = 6;
inline int target_index(int channel, int frame, int frames) { return channel * frames + frame; }

struct JointTable {
  int frames = 0;         ///< T
  FeatureSet features;
  RowMatrix rig;          ///< joints x rig_count(): raw (unstandardised) rig features
  RowMatrix curve;        ///< joints x 3T translation curves when features.curve, else empty
  RowMatrix targets;      ///< joints x 6T
  std::vector<int> clip;  ///< clip index of each row
  std::vector<int> joint; ///< joint index within its clip
  std::vector<int> depth; ///< depth of each row's joint

  int rows() const { return static_cast<int>(clip.size()); }
};

/// Raw rig features of every joint of a rig from its reference pose (a joint's children
/// counted among the body's: an extra below it adds none).
RowMatrix rig_features(const Rig& rig, const FeatureSet& set);

/// The joints of a rig that are part of the body (not extras, rig/body.hpp), in order: the
/// rows that training, clustering and regression see. Extras are predicted at their rest
/// relation to their parent (predict_curves).
std::vector<int> body_joints(const Rig& rig);
/// The rows `joints` of `m`, in order.
RowMatrix select_rows(const RowMatrix& m, const std::vector<int>& joints);

/// The target curves of every joint of a clip over its first `frames` frames (joints x 6T).
/// Throws InputError naming the clip when it is shorter.
RowMatrix clip_targets(const Clip& clip, int frames);

/// Every body joint (body_joints) of every clip, cut to the first `frames` frames.
JointTable build_joint_table(const std::vector<Clip>& clips, const FeatureSet& set, int frames);

/// Per-column mean and standard deviation (a column of zero spread gets sd 1).
struct Standardiser {
  Eigen::RowVectorXd mean;
  Eigen::RowVectorXd sd;
  static Standardiser fit(const RowMatrix& x);
  RowMatrix apply(const RowMatrix& x) const;
};

}  // namespace anyrig
