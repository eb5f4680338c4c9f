#include "rig/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/SVD>

namespace anyrig {

namespace {
constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

// +1 when (i, j, k) is a cyclic (even) permutation of (0, 1, 2), -1 otherwise.
int parity(int i, int j) { return ((j - i + 3) % 3 == 1) ? 1 : -1; }

double nearest_equivalent(double angle, double hint) {
  return angle + 360.0 * std::round((hint - angle) / 360.0);
}

// Exact decomposition R = Ri(a) Rj(b) Rk(c) for distinct axes i, j, k (degrees).
void tait_bryan(const Mat3& R, int i, int j, int k, double* out) {
  const double s = parity(i, j);
  const double sb = std::clamp(s * R(i, k), -1.0, 1.0);
  const double b = std::asin(sb);
  double a, c;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = std::atan2(-s * R(j, k), R(k, k));
    c = std::atan2(-s * R(i, j), R(i, i));
  } else {  // gimbal lock: only a +- c is determined; put it all in a
    c = 0.0;
    a = std::atan2(s * R(k, j), R(j, j));
  }
  out[0] = a / kRadiansPerDegree;
  out[1] = b / kRadiansPerDegree;
  out[2] = c / kRadiansPerDegree;
}
}  // namespace

Mat3 axis_rotation(int axis, double degrees) {
  const double r = degrees * kRadiansPerDegree, c = std::cos(r), s = std::sin(r);
  Mat3 m = Mat3::Identity();
  const int p = (axis + 1) % 3, q = (axis + 2) % 3;
  m(p, p) = c;
  m(p, q) = -s;
  m(q, p) = s;
  m(q, q) = c;
  return m;
}

Mat3 euler_to_matrix(const double* degrees, const std::vector<int>& axes) {
  Mat3 m = Mat3::Identity();
  for (std::size_t n = 0; n < axes.size(); ++n) m = m * axis_rotation(axes[n], degrees[n]);
  return m;
}

void matrix_to_euler(const Mat3& R, const std::vector<int>& axes, double* degrees_out,
                     const double* hint) {
  const int count = static_cast<int>(axes.size());
  if (count == 0) return;
  // The full order: the declared axes, then the missing ones in X, Y, Z order. The reader
  // refuses a repeated axis; a skeleton built in code must not have one either.
  if (count > 3) throw std::invalid_argument("matrix_to_euler: more than three rotation axes");
  int full[3];
  bool used[3] = {false, false, false};
  int n = 0;
  for (int d = 0; d < count; ++d) {
    const int a = axes[d];
    if (a < 0 || a > 2 || used[a]) throw std::invalid_argument("matrix_to_euler: a repeated or unknown axis");
    used[a] = true;
    full[n++] = a;
  }
  for (int a = 0; a < 3; ++a)
    if (!used[a]) full[n++] = a;
  double angles[3];
  tait_bryan(R, full[0], full[1], full[2], angles);
  for (int d = 0; d < count; ++d) {
    double v = angles[d];
    if (hint) v = nearest_equivalent(v, hint[d]);
    degrees_out[d] = v;
  }
}

const std::vector<int>& canonical_order() {
  static const std::vector<int> order{2, 1, 0};
  return order;
}

Mat3 local_rotation(const Joint& joint, const double* frame) {
  Mat3 m = Mat3::Identity();
  if (!frame) return m;
  const int n = static_cast<int>(joint.channels.size());
  bool first = true;
  for (int c = 0; c < n; ++c) {
    const ChannelType t = joint.channels[c];
    if (!is_rotation(t)) continue;
    const Mat3 r = axis_rotation(channel_axis(t), frame[joint.first_channel + c]);
    if (first) m = r;  // the identity times r, without the multiplication
    else m = m * r;
    first = false;
  }
  return m;
}

void set_local_rotation(const Joint& joint, const Mat3& R, double* frame, const double* hint_frame) {
  int slot[3], axes_n = 0;
  std::vector<int> axes;
  axes.reserve(3);
  for (std::size_t c = 0; c < joint.channels.size(); ++c) {
    if (!is_rotation(joint.channels[c])) continue;
    if (axes_n == 3) throw std::invalid_argument("joint '" + joint.name + "' has more than three rotation channels");
    slot[axes_n++] = joint.first_channel + static_cast<int>(c);
    axes.push_back(channel_axis(joint.channels[c]));
  }
  if (axes_n == 0) return;
  double hint[3], angles[3];
  if (hint_frame)
    for (int k = 0; k < axes_n; ++k) hint[k] = hint_frame[slot[k]];
  matrix_to_euler(R, axes, angles, hint_frame ? hint : nullptr);
  for (int k = 0; k < axes_n; ++k) frame[slot[k]] = angles[k];
}

Vec3 local_translation(const Joint& joint, const double* frame) {
  Vec3 t = joint.offset;
  if (!frame) return t;
  const int n = static_cast<int>(joint.channels.size());
  for (int c = 0; c < n; ++c) {
    const ChannelType ch = joint.channels[c];
    if (is_position(ch)) t[channel_axis(ch)] = frame[joint.first_channel + c];
  }
  return t;
}

void forward_kinematics(const Skeleton& skeleton, const double* frame, Pose& out) {
  const int n = skeleton.size();
  out.rotation.resize(n);
  out.position.resize(n);
  out.end_site.resize(n);
  out.local.resize(n);
  for (int j = 0; j < n; ++j) {  // depth-first order: a parent comes before its children
    const Joint& joint = skeleton.joints[j];
    const Mat3& local = out.local[j] = local_rotation(joint, frame);
    const Vec3 t = local_translation(joint, frame);
    if (joint.parent < 0) {
      out.rotation[j] = local;
      out.position[j] = t;
    } else {
      out.rotation[j] = out.rotation[joint.parent] * local;
      out.position[j] = out.position[joint.parent] + out.rotation[joint.parent] * t;
    }
    out.end_site[j] = joint.has_end_site ? Vec3(out.position[j] + out.rotation[j] * joint.end_site)
                                         : out.position[j];
  }
}

Pose forward_kinematics(const Skeleton& skeleton, const double* frame) {
  Pose p;
  forward_kinematics(skeleton, frame, p);
  return p;
}

Mat3 rotation_between(const Vec3& a, const Vec3& b) { return Quat::FromTwoVectors(a, b).toRotationMatrix(); }

Mat3 slerp(const Mat3& a, const Mat3& b, double t) {
  const Quat qa(a), qb(b);
  return qa.slerp(t, qb).toRotationMatrix();
}

Mat3 nearest_rotation(const Mat3& M) {
  const Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() > 0 ? 1.0 : -1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace anyrig
