// Foot contacts and gait cycles against the procedural walks, whose cadence and stride are known.
#include <gtest/gtest.h>

#include <cmath>

#include "motion/gait.hpp"
#include "synthesis/synth.hpp"

using namespace anyrig;

TEST(Gait, CyclesOfProceduralWalksHaveTheDrawnCadenceAndStride) {
  int checked = 0;
  for (int i = 0; i < 12; ++i) {
    const SynthClip s = synth_clip(8, i);
    const Clip c = prepare_clip(s.bvh, ClipOptions{});
    const auto cycles = find_cycles(c, GaitOptions{});
    // a 4 s walk at about one cycle a second holds at least two whole cycles
    ASSERT_GE(cycles.size(), 2u) << s.name;
    for (const GaitCycle& g : cycles) {
      EXPECT_NEAR(g.seconds, 1.0 / s.info.cadence_hz, 2.5 / c.fps) << s.name;  // within 2.5 frames
      EXPECT_NEAR(g.stride, s.info.stride_m / s.info.height_m, 0.05) << s.name;
      EXPECT_LT(g.turn_degrees, 5.0) << s.name;
      ++checked;
    }
  }
  EXPECT_GE(checked, 24);
}

TEST(Gait, ContactsAlternateBetweenTheFeet) {
  const Clip c = prepare_clip(synth_clip(8, 3).bvh, ClipOptions{});
  const FootContacts fc = foot_contacts(c, GaitOptions{});
  ASSERT_EQ(fc.strikes.size(), 2u);
  std::vector<std::pair<int, int>> events;
  for (int foot = 0; foot < 2; ++foot)
    for (int f : fc.strikes[foot]) events.push_back({f, foot});
  std::sort(events.begin(), events.end());
  ASSERT_GE(events.size(), 4u);
  for (std::size_t e = 1; e < events.size(); ++e) EXPECT_NE(events[e].second, events[e - 1].second) << e;
  // a planted foot barely moves
  for (int foot = 0; foot < 2; ++foot)
    for (int f = 1; f < c.frames; ++f)
      if (fc.planted[foot][f] && fc.planted[foot][f - 1]) {
        EXPECT_LT(fc.height[foot][f], 0.06);
      }
}

TEST(Gait, CycleClipStartsAtTheOriginHeadsPlusZAndHasTFrames) {
  const Clip c = prepare_clip(synth_clip(8, 5).bvh, ClipOptions{});
  const auto cycles = find_cycles(c, GaitOptions{});
  ASSERT_FALSE(cycles.empty());
  const Clip k = cycle_clip(c, cycles[0], 32, 0);
  EXPECT_EQ(k.frames, 32);
  EXPECT_NEAR(k.pos(0, 0).x(), 0, 1e-12);
  EXPECT_NEAR(k.pos(0, 0).z(), 0, 1e-12);
  // the last frame sits one frame short of the next contact: nearly a whole stride ahead, on +Z
  const Vec3 last = k.pos(31, 0);
  EXPECT_NEAR(last.x(), 0, 0.03);
  EXPECT_NEAR(last.z(), cycles[0].stride * 31.0 / 32.0, 0.03);
  EXPECT_NE(k.source.find("#cycle0"), std::string::npos);
  // phase 0 is the left foot's contact: the left foot is down at frame 0
  const RigLayout L = find_layout(k.rig.skeleton);
  EXPECT_LT(k.pos(0, L.leg_tips[0]).y(), k.pos(0, L.leg_tips[1]).y() + 1e-9);
}

TEST(Gait, StandingIsNotWalking) {
  SynthClip s = synth_clip(8, 1);
  // freeze the motion at its first frame: no cycle may be found
  Motion& m = s.bvh.motion;
  for (int f = 1; f < m.frames; ++f) std::copy_n(m.frame(0), m.channels, m.frame(f));
  const Clip c = prepare_clip(s.bvh, ClipOptions{});
  EXPECT_TRUE(find_cycles(c, GaitOptions{}).empty());
}
