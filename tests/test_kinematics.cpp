// Forward kinematics and Euler conversions against hand computations.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "rig/kinematics.hpp"

using namespace anyrig;

namespace {

// Elementary rotations written out by hand (independent of axis_rotation).
Mat3 Rx(double d) {
  const double r = d * std::numbers::pi / 180, c = std::cos(r), s = std::sin(r);
  Mat3 m;
  m << 1, 0, 0, 0, c, -s, 0, s, c;
  return m;
}
Mat3 Ry(double d) {
  const double r = d * std::numbers::pi / 180, c = std::cos(r), s = std::sin(r);
  Mat3 m;
  m << c, 0, s, 0, 1, 0, -s, 0, c;
  return m;
}
Mat3 Rz(double d) {
  const double r = d * std::numbers::pi / 180, c = std::cos(r), s = std::sin(r);
  Mat3 m;
  m << c, -s, 0, s, c, 0, 0, 0, 1;
  return m;
}
Mat3 R(int axis, double d) { return axis == 0 ? Rx(d) : axis == 1 ? Ry(d) : Rz(d); }

ChannelType rot_channel(int axis) { return static_cast<ChannelType>(3 + axis); }

const std::vector<std::vector<int>> kOrders = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};

// A three-joint chain: root (6 channels, given order), a child at offset (0, 2, 0) with 3
// rotation channels, a grandchild at (1, 0, 0) with an End Site at (0, 0, 0.5).
Skeleton chain(const std::vector<int>& order) {
  Skeleton s;
  Joint root;
  root.name = "root";
  root.channels = {ChannelType::Xposition, ChannelType::Yposition, ChannelType::Zposition};
  for (int a : order) root.channels.push_back(rot_channel(a));
  root.children = {1};
  Joint mid;
  mid.name = "mid";
  mid.parent = 0;
  mid.offset = Vec3(0, 2, 0);
  for (int a : order) mid.channels.push_back(rot_channel(a));
  mid.first_channel = 6;
  mid.children = {2};
  Joint tip;
  tip.name = "tip";
  tip.parent = 1;
  tip.offset = Vec3(1, 0, 0);
  for (int a : order) tip.channels.push_back(rot_channel(a));
  tip.first_channel = 9;
  tip.has_end_site = true;
  tip.end_site = Vec3(0, 0, 0.5);
  s.joints = {root, mid, tip};
  return s;
}

void expect_near(const Vec3& a, const Vec3& b, double tol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}

}  // namespace

TEST(Kinematics, AxisRotationsMatchHandWrittenMatrices) {
  for (double d : {-170.0, -30.0, 0.0, 45.0, 90.0, 123.0})
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(axis_rotation(a, d).isApprox(R(a, d), 1e-12)) << a << " " << d;
  // a quarter turn about Z takes +X to +Y (right-handed)
  expect_near(axis_rotation(2, 90) * Vec3::UnitX(), Vec3::UnitY(), 1e-12);
}

TEST(Kinematics, ForwardKinematicsOfAChainForEveryEulerOrder) {
  for (const auto& order : kOrders) {
    const Skeleton s = chain(order);
    const double frame[12] = {0.5, 1.0, -2.0, 30, -20, 10, 45, 15, -60, -25, 70, 5};
    const Pose p = forward_kinematics(s, frame);
    // by hand: R_local = R(order[0], a0) R(order[1], a1) R(order[2], a2)
    auto local = [&](const double* a) { return Mat3(R(order[0], a[0]) * R(order[1], a[1]) * R(order[2], a[2])); };
    const Mat3 r0 = local(frame + 3), r1 = r0 * local(frame + 6), r2 = r1 * local(frame + 9);
    const Vec3 p0(0.5, 1.0, -2.0);
    const Vec3 p1 = p0 + r0 * Vec3(0, 2, 0);
    const Vec3 p2 = p1 + r1 * Vec3(1, 0, 0);
    const Vec3 e2 = p2 + r2 * Vec3(0, 0, 0.5);
    expect_near(p.position[0], p0, 1e-12);
    expect_near(p.position[1], p1, 1e-12);
    expect_near(p.position[2], p2, 1e-12);
    expect_near(p.end_site[2], e2, 1e-12);
    EXPECT_TRUE(p.rotation[2].isApprox(r2, 1e-12));
  }
}

TEST(Kinematics, RestPoseIsTheOffsetsSummed) {
  const Skeleton s = chain({2, 1, 0});
  const Pose p = forward_kinematics(s, nullptr);
  expect_near(p.position[2], Vec3(1, 2, 0), 1e-15);
  expect_near(p.end_site[2], Vec3(1, 2, 0.5), 1e-15);
}

TEST(Kinematics, PositionChannelsReplaceTheOffset) {
  Joint j;
  j.offset = Vec3(1, 2, 3);
  j.channels = {ChannelType::Zrotation, ChannelType::Yposition};
  const double frame[2] = {10, 7};
  expect_near(local_translation(j, frame), Vec3(1, 7, 3), 0);
  expect_near(local_translation(j, nullptr), Vec3(1, 2, 3), 0);
}

TEST(Kinematics, EulerRoundTripInEveryOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-179, 179), mid(-89, 89);
  for (const auto& order : kOrders)
    for (int trial = 0; trial < 200; ++trial) {
      const double in[3] = {u(rng), mid(rng), u(rng)};
      const Mat3 m = euler_to_matrix(in, order);
      double out[3];
      matrix_to_euler(m, order, out);
      EXPECT_TRUE(euler_to_matrix(out, order).isApprox(m, 1e-10));
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(out[i], in[i], 1e-8);
    }
}

TEST(Kinematics, GimbalLockStillReproducesTheMatrix) {
  for (const auto& order : kOrders) {
    const double in[3] = {30, 90, 20};
    const Mat3 m = euler_to_matrix(in, order);
    double out[3];
    matrix_to_euler(m, order, out);
    EXPECT_TRUE(euler_to_matrix(out, order).isApprox(m, 1e-9));
  }
}

TEST(Kinematics, HintKeepsCurvesContinuous) {
  const std::vector<int> order{2, 1, 0};
  const double in[3] = {190, 10, -185};  // beyond +-180
  const Mat3 m = euler_to_matrix(in, order);
  double out[3];
  const double hint[3] = {185, 12, -180};
  matrix_to_euler(m, order, out, hint);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out[i], in[i], 1e-8);
}

TEST(Kinematics, FewerThanThreeAxesProjectExactRotations) {
  const double in[1] = {35};
  const Mat3 m = euler_to_matrix(in, {1});
  double out[1];
  matrix_to_euler(m, {1}, out);
  EXPECT_NEAR(out[0], 35, 1e-10);
}

TEST(Kinematics, SlerpHalfwayIsHalfTheAngle) {
  const Mat3 m = slerp(Mat3::Identity(), Rz(80), 0.5);
  EXPECT_TRUE(m.isApprox(Rz(40), 1e-12));
}

TEST(Kinematics, SetLocalRotationWritesOnlyTheJointsRotationSlots) {
  Joint j;
  j.channels = {ChannelType::Xposition, ChannelType::Yrotation, ChannelType::Zposition, ChannelType::Xrotation,
                ChannelType::Zrotation};
  j.first_channel = 2;
  const double e[3] = {30.0, -20.0, 45.0};  // Y, X, Z as declared
  const Mat3 R = euler_to_matrix(e, {1, 0, 2});
  std::vector<double> frame(9, 7.0);
  set_local_rotation(j, R, frame.data());
  EXPECT_EQ(frame[0], 7.0);
  EXPECT_EQ(frame[1], 7.0);
  EXPECT_EQ(frame[2], 7.0);  // Xposition untouched
  EXPECT_EQ(frame[4], 7.0);  // Zposition untouched
  EXPECT_EQ(frame[7], 7.0);
  EXPECT_NEAR(frame[3], 30.0, 1e-9);
  EXPECT_NEAR(frame[5], -20.0, 1e-9);
  EXPECT_NEAR(frame[6], 45.0, 1e-9);
  // the hint picks the +-360 equivalent
  std::vector<double> hint(9, 0.0);
  hint[3] = 700.0;
  set_local_rotation(j, R, frame.data(), hint.data());
  EXPECT_NEAR(frame[3], 750.0, 1e-9);
}

TEST(Kinematics, MoreThanThreeRotationAxesThrowInsteadOfWritingPastTheAngles) {
  Joint j;
  j.name = "Arm";
  for (int i = 0; i < 600; ++i) j.channels.push_back(i % 2 ? ChannelType::Xrotation : ChannelType::Zrotation);
  std::vector<double> frame(600, 0.0);
  EXPECT_THROW(set_local_rotation(j, Mat3::Identity(), frame.data(), frame.data()), std::invalid_argument);
  double out[4];
  EXPECT_THROW(matrix_to_euler(Mat3::Identity(), {2, 0, 1, 2}, out), std::invalid_argument);
  EXPECT_THROW(matrix_to_euler(Mat3::Identity(), {2, 2}, out), std::invalid_argument);
}
