// BVH reader and writer, skeleton helpers and file helpers: round trips on hand-written rigs
// and on every real file in the shared data folder, and one test per pitfall of the format.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "rig/bvh.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"
#include "rig/skeleton.hpp"
#include "test_support.hpp"

using namespace anyrig;
using anyrig::testing::data_dir;
namespace fs = std::filesystem;

namespace {

BvhFile parse(const std::string& text) { return parse_bvh(text, "test.bvh"); }

/// The message of the InputError that parsing `text` throws ("" when it does not throw).
std::string parse_error(const std::string& text, const std::string& source = "test.bvh") {
  try {
    parse_bvh(text, source);
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("WRONG EXCEPTION TYPE: ") + e.what();
  }
  return "";
}

#define EXPECT_PARSE_ERROR(text, ...)                                               \
  do {                                                                              \
    std::string msg_ = parse_error(text);                                           \
    ASSERT_FALSE(msg_.empty()) << "expected an error";                              \
    EXPECT_EQ(msg_.find('\n'), std::string::npos) << msg_;                          \
    EXPECT_EQ(msg_.rfind("test.bvh", 0), 0u) << msg_;                               \
    for (const char* part_ : {__VA_ARGS__}) EXPECT_NE(msg_.find(part_), std::string::npos) << msg_ << "\n  lacks: " << part_; \
  } while (0)

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("anyrig_test_bvh_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
}

bool near_rel(double a, double b, double rel) { return std::abs(a - b) <= rel * std::max(1.0, std::max(std::abs(a), std::abs(b))); }

void expect_same_hierarchy(const Skeleton& a, const Skeleton& b) {
  ASSERT_EQ(a.size(), b.size());
  for (int i = 0; i < a.size(); ++i) {
    const Joint& x = a.joints[i];
    const Joint& y = b.joints[i];
    EXPECT_EQ(x.name, y.name) << i;
    EXPECT_EQ(x.parent, y.parent) << x.name;
    EXPECT_EQ(x.channels, y.channels) << x.name;
    EXPECT_EQ(x.first_channel, y.first_channel) << x.name;
    EXPECT_EQ(x.children, y.children) << x.name;
    EXPECT_EQ(x.has_end_site, y.has_end_site) << x.name;
    EXPECT_EQ(x.end_site_name, y.end_site_name) << x.name;
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(near_rel(x.offset[k], y.offset[k], 1e-9)) << x.name;
      EXPECT_TRUE(near_rel(x.end_site[k], y.end_site[k], 1e-9)) << x.name;
    }
  }
}

void expect_same_motion(const Motion& a, const Motion& b, double rel) {
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.channels, b.channels);
  EXPECT_TRUE(near_rel(a.frame_time, b.frame_time, 1e-12));
  ASSERT_EQ(a.values.size(), b.values.size());
  std::size_t bad = 0;
  for (std::size_t i = 0; i < a.values.size(); ++i)
    if (!near_rel(a.values[i], b.values[i], rel)) ++bad;
  EXPECT_EQ(bad, 0u);
}

const char* kRig = R"(HIERARCHY
ROOT Hips
{
	OFFSET 0 0 0
	CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
	JOINT LeftUpLeg
	{
		OFFSET 1.5 -2.25 0.125
		CHANNELS 3 Zrotation Xrotation Yrotation
		JOINT LeftLeg
		{
			OFFSET 0 -7.1 0
			CHANNELS 3 Zrotation Yrotation Xrotation
			End Site
			{
				OFFSET 0 -1 2
			}
		}
	}
	JOINT Spine
	{
		OFFSET 0 3 0
		CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation
		End Site Head_end
		{
			OFFSET 0 4 0
		}
	}
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18
-1 -2 -3 -4 -5 -6 -7 -8 -9 -10 -11 -12 -13 -14 -15 -16 -17 -18.5
)";

std::string small_rig(const std::string& motion_lines, int frames = 1, int channels = 3) {
  std::string s = "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS " + std::to_string(channels);
  const char* names[] = {"Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation"};
  for (int i = 0; i < channels; ++i) s += std::string(" ") + names[i % 6];
  s += "\n}\nMOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.1\n" + motion_lines;
  return s;
}

}  // namespace

// ---- hand-written rig: structure and round trip ----

TEST(Bvh, ParsesHandWrittenRig) {
  BvhFile b = parse(kRig);
  const Skeleton& s = b.skeleton;
  ASSERT_EQ(s.size(), 4);
  EXPECT_EQ(s.joints[0].name, "Hips");
  EXPECT_EQ(s.joints[1].name, "LeftUpLeg");
  EXPECT_EQ(s.joints[2].name, "LeftLeg");
  EXPECT_EQ(s.joints[3].name, "Spine");
  EXPECT_EQ(s.joints[0].parent, -1);
  EXPECT_EQ(s.joints[1].parent, 0);
  EXPECT_EQ(s.joints[2].parent, 1);
  EXPECT_EQ(s.joints[3].parent, 0);
  EXPECT_EQ(s.joints[0].children, (std::vector<int>{1, 3}));
  EXPECT_EQ(s.joints[1].children, (std::vector<int>{2}));
  EXPECT_TRUE(s.joints[2].children.empty());
  EXPECT_EQ(s.joints[0].first_channel, 0);
  EXPECT_EQ(s.joints[1].first_channel, 6);
  EXPECT_EQ(s.joints[2].first_channel, 9);
  EXPECT_EQ(s.joints[3].first_channel, 12);
  EXPECT_EQ(s.channel_count(), 18);
  EXPECT_EQ(s.joints[1].offset, Vec3(1.5, -2.25, 0.125));
  EXPECT_TRUE(s.joints[2].has_end_site);
  EXPECT_EQ(s.joints[2].end_site, Vec3(0, -1, 2));
  EXPECT_EQ(s.joints[2].end_site_name, "");
  EXPECT_EQ(s.joints[3].end_site_name, "Head_end");
  EXPECT_FALSE(s.joints[1].has_end_site);
  EXPECT_EQ(b.motion.frames, 2);
  EXPECT_EQ(b.motion.channels, 18);
  EXPECT_NEAR(b.motion.frame_time, 0.0333333, 1e-15);
  EXPECT_EQ(b.motion.frame(1)[17], -18.5);
  EXPECT_EQ(b.motion.frame(0)[0], 1.0);
  EXPECT_EQ(b.source, "test.bvh");
}

TEST(Bvh, RoundTripHandWrittenRig) {
  BvhFile a = parse(kRig);
  // Values that need all 17 digits.
  a.motion.values[3] = 0.1 + 0.2;
  a.motion.values[4] = 1.0 / 3.0;
  a.motion.values[5] = -123456.78901234567;
  a.motion.values[6] = 1e-300;
  std::string text = format_bvh(a.skeleton, a.motion);
  BvhFile b = parse(text);
  expect_same_hierarchy(a.skeleton, b.skeleton);
  expect_same_motion(a.motion, b.motion, 1e-15);
  EXPECT_EQ(b.motion.values[3], 0.1 + 0.2);
  EXPECT_EQ(b.motion.values[4], 1.0 / 3.0);
  // Output uses tabs and the declared channel order.
  EXPECT_NE(text.find("\tJOINT LeftUpLeg\n"), std::string::npos);
  EXPECT_NE(text.find("CHANNELS 3 Zrotation Xrotation Yrotation"), std::string::npos);
  EXPECT_NE(text.find("End Site Head_end"), std::string::npos);
  EXPECT_NE(text.find("Frames: 2\nFrame Time: "), std::string::npos);
  // Formatting the re-read file gives the same bytes.
  EXPECT_EQ(format_bvh(b.skeleton, b.motion), text);
}

TEST(Bvh, FormatRefusesInconsistentMotion) {
  BvhFile a = parse(kRig);
  Motion m = a.motion;
  m.values.pop_back();
  EXPECT_THROW(format_bvh(a.skeleton, m), InputError);
  m = a.motion;
  m.values[0] = std::nan("");
  EXPECT_THROW(format_bvh(a.skeleton, m), InputError);
  m = a.motion;
  m.channels = 17;
  EXPECT_THROW(format_bvh(a.skeleton, m), InputError);
}

// ---- real data ----

TEST(BvhData, RoundTripEveryRealFile) {
  fs::path dir = data_dir();
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no real data at " << dir << " (set ANYRIG_DATA)";
  std::vector<fs::path> files = list_bvh_files({dir.string()});
  ASSERT_GT(files.size(), 10u);
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    BvhFile a = read_bvh(f);
    EXPECT_EQ(a.source, f.string());
    EXPECT_GT(a.skeleton.size(), 1);
    EXPECT_GT(a.motion.frames, 0);
    EXPECT_EQ(a.motion.values.size(), static_cast<std::size_t>(a.motion.frames) * a.motion.channels);
    BvhFile b = parse_bvh(format_bvh(a.skeleton, a.motion), "roundtrip");
    expect_same_hierarchy(a.skeleton, b.skeleton);
    expect_same_motion(a.motion, b.motion, 1e-6);
  }
}

TEST(BvhData, KnownFacts) {
  fs::path dir = data_dir();
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no real data at " << dir << " (set ANYRIG_DATA)";
  BvhFile c = read_bvh(dir / "cmu-walk" / "02_01.bvh");
  EXPECT_EQ(c.skeleton.size(), 31);
  EXPECT_EQ(c.skeleton.channel_count(), 96);
  EXPECT_EQ(c.motion.channels, 96);
  EXPECT_NEAR(c.motion.fps(), 120.0, 1e-3);
  EXPECT_EQ(c.skeleton.joints[0].name, "Hips");
  EXPECT_EQ(c.skeleton.joints[0].channels.size(), 6u);
  EXPECT_EQ(c.skeleton.joints[1].rotation_order(), "ZYX");
  EXPECT_EQ(c.skeleton.path(c.skeleton.find("LeftLeg")), "Hips/LHipJoint/LeftUpLeg/LeftLeg");
  EXPECT_EQ(c.skeleton.depth(c.skeleton.find("LeftLeg")), 3);

  fs::path bandai = dir / "other-rigs" / "bandai-namco";
  if (fs::is_directory(bandai)) {
    BvhFile b = read_bvh(list_bvh_files({bandai.string()}).front());
    EXPECT_EQ(b.skeleton.size(), 22);
    EXPECT_EQ(b.skeleton.channel_count(), 132);
    EXPECT_NEAR(b.motion.fps(), 30.0, 1e-3);
    for (const Joint& j : b.skeleton.joints) EXPECT_TRUE(j.has_position_channels()) << j.name;
  }
  fs::path max = dir / "other-rigs" / "cmu-3dsmax-friendly";
  if (fs::is_directory(max)) {  // CRLF line endings in part of these files, ZXY on the arms
    BvhFile m = read_bvh(list_bvh_files({max.string()}).front());
    EXPECT_EQ(m.skeleton.size(), 31);
    bool zxy = false;
    for (const Joint& j : m.skeleton.joints) zxy = zxy || j.rotation_order() == "ZXY";
    EXPECT_TRUE(zxy);
  }
}

TEST(BvhData, LargestCmuFileParsesConsistently) {
  fs::path dir = data_dir() / "cmu-walk";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no real data at " << dir;
  fs::path big;
  std::uintmax_t size = 0;
  for (auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".bvh" && e.file_size() > size) size = e.file_size(), big = e.path();
  std::string text = read_file(big);
  EXPECT_EQ(text.size(), size);
  BvhFile a = parse_bvh(text, big.string());
  EXPECT_GT(a.motion.frames, 1000);
}

// ---- hierarchy pitfalls ----

TEST(Bvh, MixedRotationOrdersPerJoint) {
  BvhFile b = parse(R"(HIERARCHY
ROOT R
{
OFFSET 0 0 0
CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
JOINT A
{
OFFSET 0 1 0
CHANNELS 3 Zrotation Xrotation Yrotation
}
JOINT B
{
OFFSET 0 1 0
CHANNELS 3 Xrotation Yrotation Zrotation
}
}
MOTION
Frames: 1
Frame Time: 0.1
0 0 0 1 2 3 4 5 6 7 8 9
)");
  EXPECT_EQ(b.skeleton.joints[0].rotation_order(), "ZYX");
  EXPECT_EQ(b.skeleton.joints[1].rotation_order(), "ZXY");
  EXPECT_EQ(b.skeleton.joints[2].rotation_order(), "XYZ");
  EXPECT_EQ(b.skeleton.joints[1].rotation_axes(), (std::vector<int>{2, 0, 1}));
  EXPECT_EQ(b.skeleton.joints[1].channels[0], ChannelType::Zrotation);
}

TEST(Bvh, ThreeAndSixChannelsAnywhereAndPositionChannelsOnJoints) {
  BvhFile b = parse(R"(HIERARCHY
ROOT R
{
OFFSET 0 0 0
CHANNELS 3 Zrotation Xrotation Yrotation
JOINT A
{
OFFSET 0 1 0
CHANNELS 6 Zrotation Xposition Yrotation Yposition Xrotation Zposition
JOINT B
{
OFFSET 0 1 0
CHANNELS 1 Yrotation
JOINT C
{
OFFSET 0 1 0
CHANNELS 0
}
}
}
}
MOTION
Frames: 1
Frame Time: 0.1
1 2 3 4 5 6 7 8 9 10
)");
  const Skeleton& s = b.skeleton;
  EXPECT_FALSE(s.joints[0].has_position_channels());
  EXPECT_TRUE(s.joints[1].has_position_channels());
  EXPECT_EQ(s.joints[1].rotation_channel_count(), 3);
  EXPECT_EQ(s.joints[1].rotation_order(), "ZYX");
  EXPECT_EQ(s.joints[1].channels[1], ChannelType::Xposition);
  EXPECT_EQ(s.joints[1].first_channel, 3);
  EXPECT_EQ(s.joints[2].first_channel, 9);
  EXPECT_EQ(s.joints[3].first_channel, 10);
  EXPECT_EQ(s.joints[3].rotation_order(), "");
  EXPECT_EQ(s.channel_count(), 10);
  EXPECT_EQ(b.motion.frame(0)[9], 10.0);
  EXPECT_EQ(s.depth(3), 3);
}

TEST(Bvh, EndSiteWithAndWithoutNameAndChildlessJoint) {
  BvhFile b = parse(R"(HIERARCHY
ROOT R
{
OFFSET 0 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
JOINT A
{
OFFSET 0 1 0
CHANNELS 3 Zrotation Yrotation Xrotation
End Site A_tip
{
OFFSET 0 2 0
}
}
JOINT B
{
OFFSET 0 1 0
CHANNELS 3 Zrotation Yrotation Xrotation
End Site
{
OFFSET 0 3 0
}
}
JOINT Leaf
{
OFFSET 1 0 0
CHANNELS 3 Zrotation Yrotation Xrotation
}
}
MOTION
Frames: 0
Frame Time: 0.1
)");
  const Skeleton& s = b.skeleton;
  ASSERT_EQ(s.size(), 4);
  EXPECT_TRUE(s.joints[1].has_end_site);
  EXPECT_EQ(s.joints[1].end_site_name, "A_tip");
  EXPECT_EQ(s.joints[1].end_site, Vec3(0, 2, 0));
  EXPECT_TRUE(s.joints[2].has_end_site);
  EXPECT_EQ(s.joints[2].end_site_name, "");
  EXPECT_FALSE(s.joints[3].has_end_site);
  EXPECT_TRUE(s.joints[3].children.empty());
  EXPECT_EQ(b.motion.frames, 0);
  // And back.
  BvhFile c = parse(format_bvh(s, b.motion));
  expect_same_hierarchy(s, c.skeleton);
}

TEST(Bvh, NamesWithSpacesAndColons) {
  BvhFile b = parse("HIERARCHY\nROOT mixamorig:Hips  \n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n"
                    "JOINT Left Arm\t\n{\nOFFSET 1 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n}\n}\n"
                    "MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 4 5 6\n");
  EXPECT_EQ(b.skeleton.joints[0].name, "mixamorig:Hips");
  EXPECT_EQ(b.skeleton.joints[1].name, "Left Arm");
  EXPECT_EQ(b.skeleton.find("Left Arm"), 1);
  EXPECT_EQ(b.skeleton.find("Left"), -1);
  EXPECT_EQ(b.skeleton.path(1), "mixamorig:Hips/Left Arm");
  BvhFile c = parse(format_bvh(b.skeleton, b.motion));
  EXPECT_EQ(c.skeleton.joints[1].name, "Left Arm");
}

TEST(Bvh, BracesOnTheSameLineAsOtherTokens) {
  BvhFile b = parse("HIERARCHY\nROOT Hips {\n  OFFSET 0 0 0 CHANNELS 3 Zrotation Yrotation Xrotation\n"
                    "  JOINT Left Arm { OFFSET 1 2 3 CHANNELS 3 Zrotation Yrotation Xrotation End Site { OFFSET 0 1 0 } }\n"
                    "  JOINT B{OFFSET 4 5 6}}\nMOTION Frames: 1 Frame Time: 0.5\n1 2 3 4 5 6\n");
  const Skeleton& s = b.skeleton;
  ASSERT_EQ(s.size(), 3);
  EXPECT_EQ(s.joints[0].name, "Hips");
  EXPECT_EQ(s.joints[1].name, "Left Arm");
  EXPECT_EQ(s.joints[1].offset, Vec3(1, 2, 3));
  EXPECT_TRUE(s.joints[1].has_end_site);
  EXPECT_EQ(s.joints[2].name, "B");
  EXPECT_EQ(s.joints[2].offset, Vec3(4, 5, 6));
  EXPECT_EQ(s.joints[2].parent, 0);
  EXPECT_EQ(b.motion.frame_time, 0.5);
}

TEST(Bvh, DeepNestingDoesNotOverflowTheStack) {
  const int depth = 100000;
  std::string s = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n";
  for (int i = 1; i < depth; ++i)
    s += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n";
  s += "End Site\n{\nOFFSET 0 1 0\n}\n";
  for (int i = 0; i < depth; ++i) s += "}\n";
  s += "MOTION\nFrames: 1\nFrame Time: 0.1\n";
  for (int i = 0; i < depth * 3; ++i) s += "0 ";
  s += "\n";
  BvhFile b = parse(s);
  ASSERT_EQ(b.skeleton.size(), depth);
  EXPECT_EQ(b.skeleton.joints[depth - 1].parent, depth - 2);
  EXPECT_EQ(b.skeleton.depth(depth - 1), depth - 1);
  EXPECT_EQ(b.skeleton.joints[depth - 1].first_channel, 3 * (depth - 1));
  EXPECT_TRUE(b.skeleton.joints[depth - 1].has_end_site);
  // Writing it is iterative too.
  std::string out = format_bvh(b.skeleton, b.motion);
  EXPECT_EQ(parse(out).skeleton.size(), depth);
}

TEST(Bvh, OneJointRigAndRigWithoutMotion) {
  BvhFile b = parse("HIERARCHY\nROOT Only\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n}\n");
  EXPECT_EQ(b.skeleton.size(), 1);
  EXPECT_EQ(b.motion.frames, 0);
  EXPECT_EQ(b.motion.channels, 3);
  EXPECT_NEAR(b.motion.frame_time, 1.0 / 30.0, 1e-15);
  EXPECT_TRUE(b.motion.values.empty());
  BvhFile c = parse("HIERARCHY\nROOT Only\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n}\nMOTION\nFrames: 0\n"
                    "Frame Time: 0.0166667\n");
  EXPECT_EQ(c.motion.frames, 0);
  EXPECT_NEAR(c.motion.fps(), 60.0, 1e-3);
}

TEST(Bvh, SecondRootIsRefused) {
  std::string s = std::string("HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n}\n") +
                  "ROOT Other Rig\n{\nOFFSET 0 0 0\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n";
  EXPECT_PARSE_ERROR(s, "test.bvh:7:", "second ROOT 'Other Rig' at line 7", "one skeleton per file");
}

TEST(Bvh, HierarchyErrors) {
  EXPECT_PARSE_ERROR("HIERARCHY\n", "no ROOT");
  EXPECT_PARSE_ERROR("HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 0.1\n", "test.bvh:2:", "expected ROOT");
  EXPECT_PARSE_ERROR("HIERARCHY\nROOT A\n{\nOFFSET 0 0\n}\n", "test.bvh:5:", "OFFSET");
  EXPECT_PARSE_ERROR("HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation\n}\n", "test.bvh:6:", "channel name");
  EXPECT_PARSE_ERROR("HIERARCHY\nROOT A\n{\nCHANNELS 1 Wrotation\n}\n", "test.bvh:4:", "'Wrotation'");
  EXPECT_PARSE_ERROR("HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\n", "missing '}'", "'A'");
  EXPECT_PARSE_ERROR("HIERARCHY\nROOT A\nOFFSET 0 0 0\n}\n", "test.bvh:3:", "expected '{'");
  EXPECT_PARSE_ERROR("HIERARCHY\nROOT\n{\n}\n", "test.bvh:2:", "without a name");
  EXPECT_PARSE_ERROR("HIERARCHY\nROOT A\n{\nFOO 1\n}\n", "test.bvh:4:", "'FOO'");
  EXPECT_PARSE_ERROR("HIERARCHY\nROOT A\n{\nOFFSET 0 nan 0\n}\n", "test.bvh:4:", "finite");
  EXPECT_PARSE_ERROR("HIERARCHY\nROOT A\n{\nCHANNELS 99999999999 Xrotation\n}\n", "test.bvh:4:", "channel count");
  EXPECT_PARSE_ERROR("HIERARCHY\nROOT A\n{\n}\nGARBAGE\n", "test.bvh:5:", "expected MOTION");
}

TEST(Bvh, RepeatedChannelsAreRefused) {
  // Four rotation channels, a repeated axis or hundreds of channels on one joint have no
  // meaning as Euler angles; the reader refuses them, naming the line and the joint.
  auto rig = [](const std::string& channels) {
    return "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\nJOINT Arm\n{\n"
           "OFFSET 0 1 0\nCHANNELS " + channels + "\n}\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n";
  };
  EXPECT_PARSE_ERROR(rig("4 Zrotation Xrotation Yrotation Zrotation"), "test.bvh:9:", "'Arm'", "repeats Zrotation");
  EXPECT_PARSE_ERROR(rig("4 Zrotation Zrotation Zrotation Xrotation"), "test.bvh:9:", "'Arm'", "repeats Zrotation");
  EXPECT_PARSE_ERROR(rig("2 Xposition Xposition"), "test.bvh:9:", "repeats Xposition");
  std::string many = "600";
  for (int i = 0; i < 600; ++i) many += i % 2 ? " Xrotation" : " Yrotation";
  EXPECT_PARSE_ERROR(rig(many), "test.bvh:9:", "'Arm'", "repeats Yrotation");
  // six distinct channels in any order remain fine
  EXPECT_EQ(parse(rig("6 Yrotation Xposition Zrotation Zposition Xrotation Yposition")).skeleton.joints[1].channels.size(), 6u);
}

// ---- motion pitfalls ----

TEST(Bvh, CrlfCrOnlyTabsBlankLinesTrailingSpaces) {
  std::string lf = std::string(kRig);
  BvhFile ref = parse(lf);
  auto replace_all = [](std::string s, const std::string& from, const std::string& to) {
    for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
    return s;
  };
  for (const std::string& eol : {std::string("\r\n"), std::string("\r")}) {
    BvhFile b = parse(replace_all(lf, "\n", eol));
    expect_same_hierarchy(ref.skeleton, b.skeleton);
    expect_same_motion(ref.motion, b.motion, 0);
  }
  // Tabs between numbers, blank lines, trailing spaces and tabs.
  std::string messy = replace_all(lf, " ", "\t \t");
  messy = replace_all(messy, "\n", "  \t\n\n");
  BvhFile m = parse(messy);
  expect_same_hierarchy(ref.skeleton, m.skeleton);
  expect_same_motion(ref.motion, m.motion, 0);
  // Line numbers still count correctly with CR-only and CRLF endings.
  EXPECT_PARSE_ERROR(replace_all(small_rig("1 2\n"), "\n", "\r"), "test.bvh:10:");
  EXPECT_PARSE_ERROR(replace_all(small_rig("1 2\n"), "\n", "\r\n"), "test.bvh:10:");
}

TEST(Bvh, LeadingDotScientificNotationAndPlus) {
  BvhFile b = parse(std::string("HIERARCHY\nROOT A\n{\nOFFSET .5 -.25 +1.5\nCHANNELS 6 Xposition Yposition Zposition "
                                "Zrotation Yrotation Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: .0083333\n") +
                    "1e-05 -2.5E-7 1.5E+02 +3 -0 1e-320\n");
  EXPECT_EQ(b.skeleton.joints[0].offset, Vec3(0.5, -0.25, 1.5));
  EXPECT_NEAR(b.motion.frame_time, 0.0083333, 1e-15);
  EXPECT_NEAR(b.motion.fps(), 120.0, 1e-2);
  const double* f = b.motion.frame(0);
  EXPECT_DOUBLE_EQ(f[0], 1e-5);
  EXPECT_DOUBLE_EQ(f[1], -2.5e-7);
  EXPECT_DOUBLE_EQ(f[2], 150.0);
  EXPECT_DOUBLE_EQ(f[3], 3.0);
  EXPECT_EQ(f[4], 0.0);
  EXPECT_NEAR(f[5], 0.0, 1e-300);
}

TEST(Bvh, TooFewOrTooManyNumbersNameTheLine) {
  // Motion lines start at line 10 of small_rig.
  EXPECT_PARSE_ERROR(small_rig("1 2 3\n4 5\n", 2), "test.bvh:11:", "has 2 numbers, expected 3");
  EXPECT_PARSE_ERROR(small_rig("1 2 3\n4 5 6 7 8\n", 2), "test.bvh:11:", "has 5 numbers, expected 3");
  EXPECT_PARSE_ERROR(small_rig("1 2 3 4\n", 1), "test.bvh:10:", "expected 3");
  // Blank lines between frames are skipped but counted.
  EXPECT_PARSE_ERROR(small_rig("1 2 3\n\n\n4 5\n", 2), "test.bvh:13:");
  // More lines than Frames: declares.
  EXPECT_PARSE_ERROR(small_rig("1 2 3\n4 5 6\n", 1), "test.bvh:11:", "more motion lines");
}

TEST(Bvh, FramesLargerThanTheLinesPresent) {
  EXPECT_PARSE_ERROR(small_rig("1 2 3\n4 5 6\n", 3), "test.bvh:8:", "Frames: 3", "ends after 2 motion lines");
  EXPECT_PARSE_ERROR(small_rig("", 1), "test.bvh:8:", "ends after 0");
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_PARSE_ERROR(small_rig("1 2 3\n", 2000000000), "test.bvh:8:", "Frames: 2000000000");
  EXPECT_PARSE_ERROR(small_rig("1 2 3\n", 2000000000, 6), "Frames: 2000000000");
  EXPECT_NO_THROW(parse(small_rig("1 2 3\n", 1)));  // the rig itself is fine
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(secs, 0.5);
  EXPECT_PARSE_ERROR(small_rig("1 2 3\n", 1).replace(small_rig("").find("Frames: 1"), 9, "Frames: 99999999999999999999"),
                     "too large");
  EXPECT_PARSE_ERROR(small_rig("1 2 3\n", 1).replace(small_rig("").find("Frames: 1"), 9, "Frames: -1"), "negative");
}

TEST(Bvh, NanAndInfinityAreRefused) {
  EXPECT_PARSE_ERROR(small_rig("1 nan 3\n"), "test.bvh:10:", "'nan'", "not a finite number");
  EXPECT_PARSE_ERROR(small_rig("1 2 inf\n"), "test.bvh:10:", "'inf'");
  EXPECT_PARSE_ERROR(small_rig("1 -Infinity 3\n"), "test.bvh:10:");
  EXPECT_PARSE_ERROR(small_rig("1 1e999 3\n"), "test.bvh:10:", "not a finite number");
  EXPECT_PARSE_ERROR(small_rig("1 NaN 3\n"), "test.bvh:10:");
}

TEST(Bvh, NonNumericTokens) {
  EXPECT_PARSE_ERROR(small_rig("1 abc 3\n"), "test.bvh:10:", "expected a number", "'abc'");
  EXPECT_PARSE_ERROR(small_rig("1 2.5x 3\n"), "test.bvh:10:", "'2.5x'");
  EXPECT_PARSE_ERROR(small_rig("1 +-2 3\n"), "test.bvh:10:", "'+-2'");
  EXPECT_PARSE_ERROR(small_rig("1 2,5 3\n"), "test.bvh:10:", "'2,5'");
  EXPECT_PARSE_ERROR(small_rig("1 0x10 3\n"), "test.bvh:10:", "'0x10'");
}

TEST(Bvh, FrameHeaderErrors) {
  std::string rig = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\n";
  EXPECT_PARSE_ERROR(rig + "Frames: 1\nFrame Time: 0\n1\n", "test.bvh:9:", "must be positive");
  EXPECT_PARSE_ERROR(rig + "Frames: 1\nFrame Time: -0.1\n1\n", "test.bvh:9:", "must be positive");
  EXPECT_PARSE_ERROR(rig + "Frames: 1\nFrame Time: nan\n1\n", "test.bvh:9:");
  EXPECT_PARSE_ERROR(rig + "Frames: x\nFrame Time: 0.1\n1\n", "test.bvh:8:", "frame count");
  EXPECT_PARSE_ERROR(rig + "Frame Time: 0.1\n1\n", "test.bvh:8:", "Frames:");
  EXPECT_PARSE_ERROR(rig + "Frames: 1\n1\n", "test.bvh:9:", "Frame Time:");
  EXPECT_PARSE_ERROR(rig, "end of file");
  // Tolerated spellings.
  EXPECT_EQ(parse(rig + "Frames : 1\nFrame Time : 0.25\n7\n").motion.frame_time, 0.25);
  EXPECT_EQ(parse(rig + "Frames:\t1\r\nFrame Time:\t0.25\r\n7\r\n").motion.values[0], 7.0);
  EXPECT_EQ(parse(rig + "Frames:2\nFrame Time:0.5\n7\n8\n").motion.values[1], 8.0);
}

// ---- not BVH at all ----

TEST(Bvh, EmptyAndBinaryInput) {
  EXPECT_PARSE_ERROR("", "empty");
  EXPECT_PARSE_ERROR("  \n\n\t\n", "empty");
  std::string bin("\x7f" "ELF\x02\x01\x01\0\0\0", 10);
  EXPECT_PARSE_ERROR(bin, "binary");
  EXPECT_PARSE_ERROR(std::string(kRig) + std::string("\0\0", 2), "binary");
  EXPECT_PARSE_ERROR("\x89PNG\r\n\x1a\n", "not a BVH file", "HIERARCHY");
  EXPECT_PARSE_ERROR("{\"json\": true}\n", "not a BVH file");
  // A UTF-8 byte order mark is fine.
  EXPECT_EQ(parse("\xEF\xBB\xBF" + std::string(kRig)).skeleton.size(), 4);
}

TEST(Bvh, ReadBvhErrorsNameTheFile) {
  TempDir tmp;
  fs::path missing = tmp.path / "nope.bvh";
  try {
    read_bvh(missing);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  fs::path empty = tmp.path / "empty.bvh";
  write_text(empty, "");
  try {
    read_bvh(empty);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(empty.string(), 0), 0u) << e.what();
  }
  fs::path bin = tmp.path / "bin.bvh";
  write_text(bin, std::string("\0\1\2\3HIERARCHY", 13));
  try {
    read_bvh(bin);
    FAIL() << "no error";
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_EQ(m.rfind(bin.string(), 0), 0u) << m;
    EXPECT_NE(m.find("binary"), std::string::npos) << m;
  }
  fs::path bad = tmp.path / "bad.bvh";
  write_text(bad, small_rig("1 2\n"));
  try {
    read_bvh(bad);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(bad.string() + ":10:", 0), 0u) << e.what();
  }
  EXPECT_THROW(read_bvh(tmp.path), InputError);  // a folder
}

// ---- writing ----

TEST(BvhWrite, WriteAndReadBack) {
  TempDir tmp;
  BvhFile a = parse(kRig);
  fs::path out = tmp.path / "out.bvh";
  write_bvh(out, a.skeleton, a.motion);
  BvhFile b = read_bvh(out);
  expect_same_hierarchy(a.skeleton, b.skeleton);
  expect_same_motion(a.motion, b.motion, 1e-12);
  // Nothing else left in the folder (no temporaries).
  int n = 0;
  for ([[maybe_unused]] auto& e : fs::directory_iterator(tmp.path)) ++n;
  EXPECT_EQ(n, 1);
}

TEST(BvhWrite, IntoMissingFolderThrowsAndLeavesNothing) {
  TempDir tmp;
  BvhFile a = parse(kRig);
  fs::path out = tmp.path / "no" / "such" / "dir" / "out.bvh";
  try {
    write_bvh(out, a.skeleton, a.motion);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(out.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(tmp.path / "no"));
  int n = 0;
  for ([[maybe_unused]] auto& e : fs::directory_iterator(tmp.path)) ++n;
  EXPECT_EQ(n, 0);
}

TEST(BvhWrite, ExistingFileIsReplacedWhole) {
  TempDir tmp;
  fs::path out = tmp.path / "out.bvh";
  write_text(out, std::string(1 << 20, 'x'));  // longer than the new content
  BvhFile a = parse(kRig);
  write_bvh(out, a.skeleton, a.motion);
  std::string text = read_file(out);
  EXPECT_EQ(text, format_bvh(a.skeleton, a.motion));
  EXPECT_EQ(text.find('x' + std::string(10, 'x')), std::string::npos);
  int n = 0;
  for ([[maybe_unused]] auto& e : fs::directory_iterator(tmp.path)) ++n;
  EXPECT_EQ(n, 1);
}

TEST(BvhWrite, BadMotionLeavesTheOldFile) {
  TempDir tmp;
  fs::path out = tmp.path / "out.bvh";
  write_text(out, "old");
  BvhFile a = parse(kRig);
  a.motion.values[2] = INFINITY;
  EXPECT_THROW(write_bvh(out, a.skeleton, a.motion), InputError);
  EXPECT_EQ(read_file(out), "old");
}

TEST(BvhWrite, OntoAFolderFailsAndRemovesTheTemporary) {
  TempDir tmp;
  fs::path dir = tmp.path / "adir";
  fs::create_directories(dir / "inside");
  EXPECT_THROW(write_file_atomic(dir, "data"), InputError);
  EXPECT_TRUE(fs::is_directory(dir / "inside"));
  int n = 0;
  for ([[maybe_unused]] auto& e : fs::directory_iterator(tmp.path)) ++n;
  EXPECT_EQ(n, 1);
}

// ---- file helpers ----

TEST(FileIo, ListBvhFiles) {
  TempDir tmp;
  fs::create_directories(tmp.path / "a" / "sub");
  fs::create_directories(tmp.path / "empty");
  write_text(tmp.path / "a" / "z.bvh", "");
  write_text(tmp.path / "a" / "b.BVH", "");
  write_text(tmp.path / "a" / "sub" / "c.Bvh", "");
  write_text(tmp.path / "a" / "notes.txt", "");
  write_text(tmp.path / "a" / "x.bvh.bak", "");
  write_text(tmp.path / "single.txt", "");
  auto files = list_bvh_files({(tmp.path / "a").string(), (tmp.path / "single.txt").string()});
  ASSERT_EQ(files.size(), 4u);
  EXPECT_EQ(files[0], tmp.path / "a" / "b.BVH");
  EXPECT_EQ(files[1], tmp.path / "a" / "sub" / "c.Bvh");
  EXPECT_EQ(files[2], tmp.path / "a" / "z.bvh");
  EXPECT_EQ(files[3], tmp.path / "single.txt");  // a file is itself, whatever its extension
  try {
    list_bvh_files({(tmp.path / "missing").string()});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((tmp.path / "missing").string()), std::string::npos);
  }
  try {
    list_bvh_files({(tmp.path / "empty").string()});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((tmp.path / "empty").string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no .bvh"), std::string::npos);
  }
}

TEST(FileIo, ReadFileAndAtomicWrite) {
  TempDir tmp;
  fs::path p = tmp.path / "f.bin";
  std::string data("a\0b\r\nc", 6);
  write_file_atomic(p, data);
  EXPECT_EQ(read_file(p), data);
  write_file_atomic(p, "");
  EXPECT_EQ(read_file(p), "");
  EXPECT_THROW(read_file(tmp.path / "missing"), InputError);
}

TEST(Skeleton, ChannelNamesAndHelpers) {
  EXPECT_STREQ(channel_name(ChannelType::Xposition), "Xposition");
  EXPECT_STREQ(channel_name(ChannelType::Zrotation), "Zrotation");
  EXPECT_STREQ(channel_name(ChannelType::Yrotation), "Yrotation");
  BvhFile b = parse(kRig);
  EXPECT_EQ(b.skeleton.path(0), "Hips");
  EXPECT_EQ(b.skeleton.path(2), "Hips/LeftUpLeg/LeftLeg");
  EXPECT_EQ(b.skeleton.depth(0), 0);
  EXPECT_EQ(b.skeleton.depth(2), 2);
  EXPECT_EQ(b.skeleton.find("Spine"), 3);
  EXPECT_EQ(b.skeleton.find("nope"), -1);
  EXPECT_THROW(b.skeleton.depth(99), std::out_of_range);
}
