// The procedural walk generator: determinism, variety of rigs, and a plausible walk.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <set>
#include <stdexcept>

#include <unistd.h>

#include "rig/bvh.hpp"
#include "rig/kinematics.hpp"
#include "synthesis/synth.hpp"

using namespace anyrig;

namespace {

constexpr double kPi = 3.14159265358979323846;

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

/// All joint and End Site positions of a pose.
std::vector<Vec3> points(const Pose& pose, const Skeleton& sk) {
  std::vector<Vec3> pts;
  for (int j = 0; j < sk.size(); ++j) {
    pts.push_back(pose.position[j]);
    if (sk.joints[j].has_end_site) pts.push_back(pose.end_site[j]);
  }
  return pts;
}

struct RestInfo {
  double ymin = 0, ymax = 0;
  int top = 0;    // joint with the highest rest position (with its End Site)
  int lfoot = 0;  // lowest joint on the +X side
  int rfoot = 0;  // lowest joint on the -X side
};

RestInfo rest_info(const Skeleton& sk) {
  const Pose rest = forward_kinematics(sk, nullptr);
  RestInfo r;
  r.ymin = 1e300;
  r.ymax = -1e300;
  double best_top = -1e300, best_l = 1e300, best_r = 1e300;
  for (int j = 0; j < sk.size(); ++j) {
    const Vec3 p = rest.position[j];
    const double top = sk.joints[j].has_end_site ? std::max(p.y(), rest.end_site[j].y()) : p.y();
    r.ymin = std::min({r.ymin, p.y(), sk.joints[j].has_end_site ? rest.end_site[j].y() : p.y()});
    r.ymax = std::max(r.ymax, top);
    if (top > best_top) best_top = top, r.top = j;
    if (p.x() > 0 && p.y() < best_l) best_l = p.y(), r.lfoot = j;
    if (p.x() < 0 && p.y() < best_r) best_r = p.y(), r.rfoot = j;
  }
  return r;
}

bool names_left(const std::string& n) {
  return n.find("Left") != std::string::npos || n.rfind("l_", 0) == 0 || n.rfind("LHip", 0) == 0 ||
         (n.size() > 2 && n.compare(n.size() - 2, 2, "_l") == 0);
}

}  // namespace

TEST(Synth, CheckRejectsBadParams) {
  SynthParams p;
  EXPECT_NO_THROW(p.check());
  p.rigs = 0;
  EXPECT_THROW(p.check(), std::invalid_argument);
  p.rigs = -3;
  EXPECT_THROW(p.check(), std::invalid_argument);
  p = SynthParams{};
  p.seconds = 0;
  EXPECT_THROW(p.check(), std::invalid_argument);
  p.seconds = -1;
  EXPECT_THROW(p.check(), std::invalid_argument);
  p.seconds = std::nan("");
  EXPECT_THROW(p.check(), std::invalid_argument);
  EXPECT_THROW(synth_clips(p), std::invalid_argument);
  EXPECT_THROW(synth_clip(1, 0, 0.0), std::invalid_argument);
  EXPECT_THROW(synth_clip(1, -1, 1.0), std::invalid_argument);
}

TEST(Synth, SameSeedSameBytesDifferentSeedDifferent) {
  for (int i : {0, 7}) {
    const SynthClip a = synth_clip(42, i, 1.0);
    const SynthClip b = synth_clip(42, i, 1.0);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(format_bvh(a.bvh.skeleton, a.bvh.motion), format_bvh(b.bvh.skeleton, b.bvh.motion));
    const SynthClip c = synth_clip(43, i, 1.0);
    EXPECT_NE(format_bvh(a.bvh.skeleton, a.bvh.motion), format_bvh(c.bvh.skeleton, c.bvh.motion));
  }
  const SynthClip x = synth_clip(42, 0, 1.0), y = synth_clip(42, 1, 1.0);
  EXPECT_NE(format_bvh(x.bvh.skeleton, x.bvh.motion), format_bvh(y.bvh.skeleton, y.bvh.motion));
}

TEST(Synth, NamesFollowSeedAndIndex) {
  EXPECT_EQ(synth_clip(1, 3, 0.5).name, "synth_s1_003");
  EXPECT_EQ(synth_clip(12345, 42, 0.5).name, "synth_s12345_042");
}

TEST(Synth, ClipIsIndependentOfSetSize) {
  SynthParams p;
  p.seed = 9;
  p.rigs = 6;
  p.seconds = 1.5;
  const auto set = synth_clips(p);
  ASSERT_EQ(set.size(), 6u);
  for (int i : {0, 4, 5}) {
    const SynthClip alone = synth_clip(9, i, 1.5);
    EXPECT_EQ(set[i].name, alone.name);
    EXPECT_EQ(format_bvh(set[i].bvh.skeleton, set[i].bvh.motion),
              format_bvh(alone.bvh.skeleton, alone.bvh.motion));
  }
  p.rigs = 2;
  const auto small = synth_clips(p);
  EXPECT_EQ(format_bvh(small[1].bvh.skeleton, small[1].bvh.motion),
            format_bvh(set[1].bvh.skeleton, set[1].bvh.motion));
}

TEST(Synth, RigsVaryOverTwoHundredClips) {
  std::set<std::string> orders;
  std::set<int> fps;
  std::set<double> units;
  int lo = 1000, hi = 0, with_six = 0;
  for (int i = 0; i < 200; ++i) {
    const SynthClip c = synth_clip(1, i, 0.1);
    const Skeleton& sk = c.bvh.skeleton;
    lo = std::min(lo, sk.size());
    hi = std::max(hi, sk.size());
    EXPECT_GE(sk.size(), 12) << c.name;
    EXPECT_LE(sk.size(), 70) << c.name;
    bool six = false;
    for (int j = 0; j < sk.size(); ++j) {
      const Joint& jt = sk.joints[j];
      orders.insert(jt.rotation_order());
      EXPECT_EQ(jt.rotation_channel_count(), 3);
      if (j == 0) {
        EXPECT_EQ(jt.channels.size(), 6u);
      } else if (jt.channels.size() == 6) {
        six = true;
        // position channels equal the offset at every frame
        for (int f = 0; f < c.bvh.motion.frames; ++f)
          for (int a = 0; a < 3; ++a) EXPECT_EQ(c.bvh.motion.frame(f)[jt.first_channel + a], jt.offset[a]);
      }
    }
    with_six += six;
    fps.insert(static_cast<int>(std::lround(c.bvh.motion.fps())));
    units.insert(c.info.units_per_metre);
    EXPECT_GE(c.info.height_m, 1.4);
    EXPECT_LE(c.info.height_m, 2.0);
  }
  EXPECT_LE(lo, 15);
  EXPECT_GE(hi, 55);
  EXPECT_GE(orders.size(), 3u);
  EXPECT_EQ(fps, (std::set<int>{30, 60, 120}));
  EXPECT_EQ(units.size(), 4u);
  EXPECT_GT(with_six, 0);
  EXPECT_LT(with_six, 200);
}

TEST(Synth, RigDoesNotDependOnLength) {
  for (int i : {2, 11}) {
    const SynthClip a = synth_clip(3, i, 0.2), b = synth_clip(3, i, 3.0);
    Motion none;
    none.channels = a.bvh.skeleton.channel_count();
    EXPECT_EQ(format_bvh(a.bvh.skeleton, none), format_bvh(b.bvh.skeleton, none));
    EXPECT_EQ(a.bvh.motion.frame_time, b.bvh.motion.frame_time);
    // the first frames agree too
    for (int k = 0; k < a.bvh.motion.channels; ++k) EXPECT_EQ(a.bvh.motion.frame(1)[k], b.bvh.motion.frame(1)[k]);
  }
}

TEST(Synth, EveryClipParsesBack) {
  for (int i = 0; i < 30; ++i) {
    const SynthClip c = synth_clip(5, i, 1.0);
    const Motion& m = c.bvh.motion;
    EXPECT_EQ(m.frames, static_cast<int>(std::lround(1.0 * m.fps())));
    const BvhFile back = parse_bvh(format_bvh(c.bvh.skeleton, m), c.name);
    ASSERT_EQ(back.skeleton.size(), c.bvh.skeleton.size()) << c.name;
    EXPECT_EQ(back.skeleton.channel_count(), c.bvh.skeleton.channel_count());
    EXPECT_EQ(back.motion.frames, m.frames);
    for (int j = 0; j < back.skeleton.size(); ++j) {
      EXPECT_EQ(back.skeleton.joints[j].name, c.bvh.skeleton.joints[j].name);
      EXPECT_EQ(back.skeleton.joints[j].rotation_order(), c.bvh.skeleton.joints[j].rotation_order());
    }
    for (std::size_t k = 0; k < m.values.size(); k += 97)
      EXPECT_NEAR(back.motion.values[k], m.values[k], 1e-6 * (1 + std::abs(m.values[k])));
  }
}

TEST(Synth, WriteSynthWritesEveryClip) {
  const auto dir = std::filesystem::temp_directory_path() / ("anyrig_test_synth_" + std::to_string(::getpid())) / "sub";
  SynthParams p;
  p.rigs = 3;
  p.seed = 77;
  p.seconds = 0.5;
  const auto paths = write_synth(dir, p);
  ASSERT_EQ(paths.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const SynthClip c = synth_clip(77, i, 0.5);
    EXPECT_EQ(paths[i], dir / (c.name + ".bvh"));
    const BvhFile f = read_bvh(paths[i]);
    EXPECT_EQ(f.skeleton.size(), c.bvh.skeleton.size());
    EXPECT_EQ(f.motion.frames, c.bvh.motion.frames);
  }
  std::filesystem::remove_all(dir.parent_path());
  SynthParams bad = p;
  bad.rigs = 0;
  EXPECT_THROW(write_synth(dir, bad), std::invalid_argument);
}

TEST(Synth, RestPoseIsUprightWithLeftAtPlusX) {
  for (int i = 0; i < 60; ++i) {
    const SynthClip c = synth_clip(2, i, 0.1);
    const Skeleton& sk = c.bvh.skeleton;
    const RestInfo r = rest_info(sk);
    const Pose rest = forward_kinematics(sk, nullptr);
    const double height = r.ymax - r.ymin;
    EXPECT_NEAR(height / c.info.units_per_metre, c.info.height_m, 1e-3) << c.name;
    EXPECT_GT(rest.position[r.top].y(), rest.position[0].y() + 0.2 * height) << c.name;
    EXPECT_GT(rest.position[0].y(), rest.position[r.lfoot].y() + 0.3 * height) << c.name;
    EXPECT_GT(rest.position[0].y(), rest.position[r.rfoot].y() + 0.3 * height) << c.name;
    EXPECT_LT(std::abs(rest.position[r.top].x()), 0.05 * height) << c.name;  // the head, centred
    for (int j = 0; j < sk.size(); ++j) {
      if (names_left(sk.joints[j].name)) {
        EXPECT_GE(rest.position[j].x(), 0.0) << c.name << " " << sk.joints[j].name;
      }
    }
  }
}

TEST(Synth, WalkIsPlausible) {
  std::vector<double> leg, stride;
  for (int i = 0; i < 40; ++i) {
    const SynthClip c = synth_clip(11, i, 4.0);
    const Skeleton& sk = c.bvh.skeleton;
    const Motion& m = c.bvh.motion;
    const RestInfo r = rest_info(sk);
    const double height = r.ymax - r.ymin;
    const double u = c.info.units_per_metre;
    const double h = c.info.heading_deg * kPi / 180;
    const Vec3 fwd(std::sin(h), 0, std::cos(h));
    for (double v : m.values) ASSERT_TRUE(std::isfinite(v)) << c.name;

    std::vector<double> lowest(m.frames), lf(m.frames), rf(m.frames), rooty(m.frames);
    Pose pose;
    for (int f = 0; f < m.frames; ++f) {
      forward_kinematics(sk, m.frame(f), pose);
      double low = 1e300;
      for (const Vec3& p : points(pose, sk)) {
        ASSERT_TRUE(p.allFinite()) << c.name;
        low = std::min(low, p.y());
      }
      lowest[f] = low;
      lf[f] = (pose.position[r.lfoot] - pose.position[0]).dot(fwd);
      rf[f] = (pose.position[r.rfoot] - pose.position[0]).dot(fwd);
      rooty[f] = pose.position[0].y();
    }
    // The feet touch the ground: the lowest point of the clip is at y = 0, and every frame
    // has a joint near the ground (one foot is always down in a walk; at heel strike the
    // lowest joint is the ball of a foot whose heel, not a joint, is on the ground).
    const double lowest_all = *std::min_element(lowest.begin(), lowest.end());
    EXPECT_LT(std::abs(lowest_all), 0.03 * height) << c.name;
    for (int f = 0; f < m.frames; ++f) {
      EXPECT_GT(lowest[f], -0.005 * height) << c.name << " frame " << f;
      EXPECT_LT(lowest[f], 0.06 * height) << c.name << " frame " << f;
    }

    // The root travels in the drawn heading at a walking speed.
    Pose first, last;
    forward_kinematics(sk, m.frame(0), first);
    forward_kinematics(sk, m.frame(m.frames - 1), last);
    const Vec3 d = last.position[0] - first.position[0];
    const double angle = std::atan2(d.x(), d.z()) * 180 / kPi;
    double diff = angle - c.info.heading_deg;
    diff -= 360.0 * std::round(diff / 360.0);
    EXPECT_LT(std::abs(diff), 10.0) << c.name;
    const double seconds = (m.frames - 1) * m.frame_time;
    const double speed = std::hypot(d.x(), d.z()) / seconds;
    EXPECT_GE(speed, 0.5 * u) << c.name;
    EXPECT_LE(speed, 2.5 * u) << c.name;
    EXPECT_NEAR(speed / u, c.info.speed_mps, 0.1 * c.info.speed_mps) << c.name;
    // Unit-free: speed in heights per second, as a 1.4-2.0 m person walks at 0.5-2.5 m/s.
    EXPECT_GT(speed / height, 0.5 / 2.0) << c.name;
    EXPECT_LT(speed / height, 2.5 / 1.4) << c.name;

    // Feet alternate.
    EXPECT_LT(correlation(lf, rf), -0.5) << c.name;
    // The pelvis bobs: a visible but small vertical motion.
    const auto [ymin, ymax] = std::minmax_element(rooty.begin(), rooty.end());
    EXPECT_GT(*ymax - *ymin, 0.003 * height) << c.name;
    EXPECT_LT(*ymax - *ymin, 0.06 * height) << c.name;

    leg.push_back(c.info.leg_m);
    stride.push_back(c.info.stride_m);
    EXPECT_GT(c.info.cadence_hz, 0.6);
    EXPECT_LT(c.info.cadence_hz, 1.4);
  }
  // Rig geometry predicts the motion: longer legs take longer strides.
  EXPECT_GT(correlation(leg, stride), 0.5);
}

TEST(Synth, BobIsTwicePerCycle) {
  // The root height's main harmonic is at twice the gait frequency (one bob per step), not
  // once per cycle (a limp) or three times. (Heel rise and heel strike add a smaller wiggle
  // at four times the frequency; in a minority of clips it is as strong as the bob.)
  int bob_over_1_3 = 0, bob_over_4 = 0;
  const int clips = 20;
  for (int i = 0; i < clips; ++i) {
    const SynthClip c = synth_clip(4, i, 6.0);
    const Motion& m = c.bvh.motion;
    const int y = c.bvh.skeleton.joints[0].first_channel + 1;
    // whole cycles only, so the harmonics are clean
    const int frames = static_cast<int>(std::floor(c.info.cadence_hz * m.frames * m.frame_time) /
                                        c.info.cadence_hz / m.frame_time);
    ASSERT_GT(frames, 10);
    double mean = 0;
    for (int f = 0; f < frames; ++f) mean += m.frame(f)[y] / frames;
    double amp[5] = {0};
    for (int k = 1; k <= 4; ++k) {
      double re = 0, im = 0;
      for (int f = 0; f < frames; ++f) {
        const double a = 2 * kPi * k * c.info.cadence_hz * f * m.frame_time;
        re += (m.frame(f)[y] - mean) * std::cos(a);
        im += (m.frame(f)[y] - mean) * std::sin(a);
      }
      amp[k] = std::hypot(re, im);
    }
    bob_over_1_3 += amp[2] > amp[1] && amp[2] > amp[3];
    bob_over_4 += amp[2] > amp[4];
  }
  EXPECT_GE(bob_over_1_3, clips * 9 / 10);
  EXPECT_GE(bob_over_4, clips * 6 / 10);
}
