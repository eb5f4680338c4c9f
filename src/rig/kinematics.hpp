// Rotations and forward kinematics. Euler angles are in degrees; an order is a list of axes
// (0=X, 1=Y, 2=Z) applied as BVH does: for CHANNELS Zrotation Xrotation Yrotation the local
// rotation is Rz(a0) * Rx(a1) * Ry(a2), and a joint's local transform is
// T(translation) * R, with world = parent_world * local.
#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "rig/skeleton.hpp"

namespace anyrig {

using Quat = Eigen::Quaterniond;

/// Rotation about one axis (0=X, 1=Y, 2=Z) by `degrees`.
Mat3 axis_rotation(int axis, double degrees);

/// Product of axis rotations in the given order; `axes` may have 1 to 3 entries.
Mat3 euler_to_matrix(const double* degrees, const std::vector<int>& axes);

/// Angles (degrees) whose product in `axes` order reproduces R. For three distinct axes this
/// is the exact Tait-Bryan decomposition (middle angle in [-90, 90]); for fewer axes it is
/// the least-squares projection obtained by decomposing in the full order and dropping the
/// missing axes. `hint`, when given, picks among the +-360 equivalents the one nearest to it,
/// so curves stay continuous.
void matrix_to_euler(const Mat3& R, const std::vector<int>& axes, double* degrees_out,
                     const double* hint = nullptr);

/// The canonical rotation order of model targets: Z, Y, X (CMU's order).
const std::vector<int>& canonical_order();

/// Local rotation of joint `j` at a motion frame (nullptr: rest pose, identity).
Mat3 local_rotation(const Joint& joint, const double* frame);
/// Writes R into the joint's rotation channels of one motion frame, in the joint's declared
/// order; with `hint_frame` (may be `frame` itself), each angle is the +-360 equivalent nearest
/// to the same channel there. Position channels are left as they are. Throws
/// std::invalid_argument for a joint with more than three rotation channels or a repeated axis
/// (the reader refuses such files).
void set_local_rotation(const Joint& joint, const Mat3& R, double* frame, const double* hint_frame = nullptr);
/// Local translation: the OFFSET, with any position channel replacing its component.
Vec3 local_translation(const Joint& joint, const double* frame);

/// World rotations and positions of every joint in one pose.
struct Pose {
  std::vector<Mat3> rotation;     ///< world rotation of each joint
  std::vector<Vec3> position;     ///< world position of each joint
  std::vector<Vec3> end_site;     ///< world position of each joint's End Site (its position if none)
  std::vector<Mat3> local;        ///< each joint's rotation relative to its parent (its channels)
};

/// Forward kinematics of one frame (nullptr: the rest pose, every rotation zero).
void forward_kinematics(const Skeleton& skeleton, const double* frame, Pose& out);
Pose forward_kinematics(const Skeleton& skeleton, const double* frame);

/// The smallest rotation taking unit vector a to unit vector b.
Mat3 rotation_between(const Vec3& a, const Vec3& b);

/// Spherical interpolation between two rotation matrices, t in [0,1].
Mat3 slerp(const Mat3& a, const Mat3& b, double t);

/// The rotation R maximising trace(R^T M): for M = sum w b a^T the best fit taking each a to its
/// b (Kabsch, an SVD), a reflection turned into a rotation.
Mat3 nearest_rotation(const Mat3& M);

}  // namespace anyrig
