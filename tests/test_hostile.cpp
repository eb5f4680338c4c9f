// Hostile inputs (docs/LIMITS.md): files and options made to exhaust time or memory, to
// overflow a conversion, or to replace something that is not a file. Each is built here in
// code; each must end in its exit code with one line naming the file or the option, and leave
// no output behind. Good inputs at the limits must still finish (no timing is asserted: the
// topology searches are linear by construction, and a quadratic one would not finish).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "core/fileio.hpp"
#include "core/limits.hpp"
#include "generation/generate.hpp"
#include "learning/model.hpp"
#include "motion/clip.hpp"
#include "motion/resample.hpp"
#include "rig/bvh.hpp"
#include "synthesis/synth.hpp"
#include "test_support.hpp"

using namespace anyrig;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

const fs::path& scratch() {
  static const fs::path d = anyrig::testing::temp_dir("hostile");
  return d;
}

// A fresh folder per test (write_file_atomic cleans a folder once per process).
fs::path folder(const std::string& name) {
  const fs::path d = scratch() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The message of the InputError `fn` throws ("" when it throws none).
template <class F>
std::string input_error(F fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

template <class F>
std::string usage_error(F fn) {
  try {
    fn();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

const std::string kRootChannels = "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
const std::string kTwoFrames = "MOTION\nFrames: 2\nFrame Time: 0.0333333\n0 0 0 0 0 0\n0 0 1 0 0 0\n";

// A rig of `n` joints below the root in one chain.
std::string deep_chain(int n) {
  std::string s = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\n" + kRootChannels;
  for (int i = 0; i < n; ++i) s += "JOINT j" + std::to_string(i) + "{ OFFSET 0 1 0\n";
  s.append(static_cast<std::size_t>(n), '}');
  return s + "\n}\n" + kTwoFrames;
}

// A root with `n` children, each a chain of `length` joints.
std::string wide_root(int n, int length) {
  std::string s = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\n" + kRootChannels;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < length; ++k) s += "JOINT c" + std::to_string(i) + "_" + std::to_string(k) + "{ OFFSET 0 1 0\n";
    s.append(static_cast<std::size_t>(length), '}');
    s += "\n";
  }
  return s + "}\n" + kTwoFrames;
}

// A chain with a leaf on every joint of it.
std::string comb(int n) {
  std::string s = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\n" + kRootChannels;
  for (int i = 0; i < n; ++i) s += "JOINT c" + std::to_string(i) + "{ OFFSET 0 1 0 JOINT l" + std::to_string(i) + "{ OFFSET 1 0 0 }\n";
  s.append(static_cast<std::size_t>(n), '}');
  return s + "\n}\n" + kTwoFrames;
}

const std::string kTinyRig =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    " JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n"
    "}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n0 0 0 0 0 0 0 0 0\n0 0 1 0 0 0 0 0 0\n";

}  // namespace

// ---- rigs: the topology searches are linear ----

TEST(HostileRig, DeepChainsWideRootsAndCombsAtTheJointLimitFinish) {
  const int chain = limits::kMaxJoints - 1;  // with the root: exactly the limit
  const BvhFile deep = parse_bvh(deep_chain(chain), "deep.bvh");
  ASSERT_EQ(deep.skeleton.size(), limits::kMaxJoints);
  EXPECT_EQ(deep.skeleton.depth(chain), chain);
  EXPECT_TRUE(deep.skeleton.in_subtree(1, chain));
  EXPECT_EQ(deep.skeleton.subtree_end(1), limits::kMaxJoints);
  const Rig r = make_rig(deep.skeleton, &deep.motion, deep.source);
  EXPECT_EQ(r.size(), limits::kMaxJoints);
  for (const std::string& text : {wide_root(chain, 1), wide_root(chain / 3, 3), comb(chain / 2)}) {
    const BvhFile b = parse_bvh(text, "wide.bvh");
    const Rig w = make_rig(b.skeleton, &b.motion, b.source);
    EXPECT_EQ(w.size(), b.skeleton.size());
    EXPECT_LE(w.layout.legs.size(), 2u);
  }
}

TEST(HostileRig, MoreJointsThanTheLimitAreRefusedInOneLine) {
  const std::string e = input_error([] { parse_bvh(deep_chain(limits::kMaxJoints), "huge.bvh"); });
  EXPECT_NE(e.find("huge.bvh:"), std::string::npos) << e;
  EXPECT_NE(e.find("more than " + std::to_string(limits::kMaxJoints) + " joints"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(HostileRig, IndexedTopologyAnswersAsTheParentWalkDoes) {
  // a random tree stored depth-first: each joint's parent is on the path to the joint before it
  std::mt19937 rng(7);
  Skeleton s;
  std::vector<int> path;
  for (int j = 0; j < 400; ++j) {
    Joint jt;
    jt.name = std::to_string(j).insert(0, 1, 'j');  // not "j" + ...: GCC 12 -Wrestrict misjudges it
    if (j > 0) {
      path.resize(1 + std::uniform_int_distribution<std::size_t>(0, path.size() - 1)(rng));
      jt.parent = path.back();
      s.joints[jt.parent].children.push_back(j);
    }
    s.joints.push_back(jt);
    path.push_back(j);
  }
  Skeleton indexed = s;
  indexed.index_topology();
  ASSERT_TRUE(indexed.topology_indexed());
  ASSERT_FALSE(s.topology_indexed());
  for (int a = 0; a < s.size(); ++a) {
    EXPECT_EQ(indexed.depth(a), s.depth(a));
    EXPECT_EQ(indexed.subtree_end(a), s.subtree_end(a));
    for (int b = -1; b < s.size(); ++b) EXPECT_EQ(indexed.in_subtree(a, b), s.in_subtree(a, b)) << a << " " << b;
  }
  // not depth-first (a subtree split by a joint of another branch): left unindexed, still right
  Skeleton odd;
  for (int parent : {-1, 0, 0, 1}) {
    Joint jt;
    jt.parent = parent;
    odd.joints.push_back(jt);
  }
  odd.index_topology();
  EXPECT_FALSE(odd.topology_indexed());
  EXPECT_EQ(odd.depth(3), 2);
  EXPECT_TRUE(odd.in_subtree(1, 3));
  EXPECT_FALSE(odd.in_subtree(2, 3));
}

TEST(HostileRig, ManyMirrorImageBranchesOnOneJointFinish) {
  // thousands of identical three-joint chains on the root: all mirror candidates of each other
  const BvhFile b = parse_bvh(wide_root(5000, 3), "legs.bvh");
  const RigLayout L = find_layout(b.skeleton);
  ASSERT_EQ(L.legs.size(), 2u);
  for (int leg : L.legs) {
    EXPECT_EQ(b.skeleton.joints[leg].parent, 0);
    // only the first kMaxMirrorCandidates chains are compared
    EXPECT_LT(leg, 1 + 3 * limits::kMaxMirrorCandidates);
  }
}

// ---- files read ----

TEST(HostileFile, DevicesFifosAndFoldersAreRefusedWithoutReading) {
  EXPECT_NE(input_error([] { read_file("/dev/zero"); }).find("/dev/zero: is a character device"), std::string::npos);
  const fs::path d = folder("read");
  const fs::path fifo = d / "walk.bvh";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // no writer ever opens it: reading must not wait for one
  EXPECT_NE(input_error([&] { read_bvh(fifo); }).find("is a FIFO"), std::string::npos);
  EXPECT_NE(input_error([&] { read_file(d); }).find("is a folder"), std::string::npos);
}

TEST(HostileFile, FilesOverTheSizeLimitAreRefused) {
  const fs::path p = folder("size") / "big.bvh";
  write(p, std::string(1000, ' '));
  EXPECT_EQ(read_file(p, 1000).size(), 1000u);
  const std::string e = input_error([&] { read_file(p, 999); });
  EXPECT_NE(e.find("big.bvh: is 1000 bytes, more than the 999"), std::string::npos) << e;
}

TEST(HostileFile, FrameTimesOutsideTheirRangeAreRefused) {
  const std::string rig = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\nFrames: 2\n";
  for (const char* t : {"1e300", "3601", "1e-7"}) {
    const std::string e = input_error([&] { parse_bvh(rig + "Frame Time: " + t + "\n1\n2\n", "slow.bvh"); });
    EXPECT_NE(e.find("slow.bvh:9: Frame Time"), std::string::npos) << t << ": " << e;
  }
  EXPECT_EQ(parse_bvh(rig + "Frame Time: 3600\n1\n2\n", "slow.bvh").motion.frame_time, 3600.0);
}

TEST(HostileFile, ResamplingIsBoundedBeforeAllocating) {
  // two frames an hour apart, resampled to 1000 fps: 3.6 million frames
  const BvhFile b = parse_bvh(std::string(kTinyRig).replace(kTinyRig.find("0.0333333"), 9, "3600"), "hour.bvh");
  ClipOptions o;
  o.fps = 1000;
  EXPECT_GT(resampled_count(b.motion.frames, b.motion.frame_time, o.fps), limits::kMaxFrames);
  const std::string e = input_error([&] { prepare_clip(b, o); });
  EXPECT_NE(e.find("hour.bvh: 2 frames at"), std::string::npos) << e;
  EXPECT_NE(e.find("more than the 1000000 frames"), std::string::npos) << e;
  EXPECT_THROW(resample(b.skeleton, b.motion, o.fps), InputError);
  o.fps = 1e9;
  EXPECT_NE(usage_error([&] { o.check(); }).find("--fps"), std::string::npos);
  // a good rate still resamples: 30 fps over the hour
  o.fps = 30;
  EXPECT_NEAR(resampled_count(b.motion.frames, b.motion.frame_time, o.fps), 108001.0, 1.0);
}

TEST(HostileFile, TooLargeARigForTrainingIsOneFileSkipped) {
  const fs::path d = folder("batch");
  SynthParams p;
  p.rigs = 2;
  p.seconds = 2;
  const auto good = write_synth(d, p);
  write(d / "a_broken.bvh", "HIERARCHY\nROOT\n");
  write(d / "z_wide.bvh", wide_root(limits::kMaxClipJoints, 1));
  std::vector<std::string> paths{(d / "a_broken.bvh").string()};
  for (const auto& g : good) paths.push_back(g.string());
  paths.push_back((d / "z_wide.bvh").string());
  const LoadedClips r = load_clips(paths, ClipOptions{}, BadFiles::skip);
  ASSERT_EQ(r.clips.size(), 2u);
  EXPECT_EQ(r.clips[0].source, good[0].string());
  ASSERT_EQ(r.skipped.size(), 2u);  // in path order, one line each
  EXPECT_EQ(r.skipped[0].find((d / "a_broken.bvh").string() + ":2:"), 0u) << r.skipped[0];
  EXPECT_EQ(r.skipped[1].find((d / "z_wide.bvh").string() + ": a rig of 1001 joints"), 0u) << r.skipped[1];
  for (const std::string& e : r.skipped) EXPECT_EQ(e.find('\n'), std::string::npos);
  // stopping: the first bad file in path order, whichever thread met it
  const std::string e = input_error([&] { load_clips(paths, ClipOptions{}); });
  EXPECT_EQ(e.find((d / "a_broken.bvh").string()), 0u) << e;
}

// ---- files written ----

TEST(HostileOutput, OnlyRegularFilesAreReplacedAndLinksAreFollowed) {
  const fs::path d = folder("write");
  const fs::path fifo = d / "fifo.bvh";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(input_error([&] { write_file_atomic(fifo, "x"); }).find("fifo.bvh: cannot write: is a FIFO"), std::string::npos);
  EXPECT_TRUE(fs::is_fifo(fifo));
  fs::create_directories(d / "dir.bvh");
  EXPECT_NE(input_error([&] { write_file_atomic(d / "dir.bvh", "x"); }).find("is a folder"), std::string::npos);
  // a link to a regular file: the file is replaced, the link stays
  write(d / "real.bvh", "old");
  fs::create_symlink("real.bvh", d / "link.bvh");
  write_file_atomic(d / "link.bvh", "new");
  EXPECT_TRUE(fs::is_symlink(d / "link.bvh"));
  EXPECT_EQ(slurp(d / "real.bvh"), "new");
  // a dangling link, a link to a FIFO: refused, nothing created
  fs::create_symlink("nowhere.bvh", d / "dangling.bvh");
  EXPECT_NE(input_error([&] { write_file_atomic(d / "dangling.bvh", "x"); }).find("symbolic link to nothing"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(d / "nowhere.bvh"));
  fs::create_symlink("fifo.bvh", d / "tofifo.bvh");
  EXPECT_NE(input_error([&] { write_file_atomic(d / "tofifo.bvh", "x"); }).find("symbolic link to a FIFO"),
            std::string::npos);
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++entries;
  EXPECT_EQ(entries, 6);  // fifo, dir, real, link, dangling, tofifo: no temporaries
}

TEST(HostileOutput, TemporariesOfKilledRunsAreRemoved) {
  const fs::path d = folder("debris");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // its PID now names no process
  const std::string dead = std::to_string(child);
  const auto age = [&](const fs::path& p) { fs::last_write_time(p, fs::file_time_type::clock::now() - std::chrono::hours(1)); };
  write(d / (".out.bvh.tmp-" + dead + "-0"), "half a file");
  age(d / (".out.bvh.tmp-" + dead + "-0"));
  write(d / (".other.json.tmp-" + dead + "-3"), "half a file");
  age(d / (".other.json.tmp-" + dead + "-3"));
  write(d / (".fresh.bvh.tmp-" + dead + "-0"), "being written, maybe");  // too recent to tell
  write(d / ".notours.tmp-x-0", "kept");
  write_file_atomic(d / "out.bvh", "whole");
  EXPECT_EQ(slurp(d / "out.bvh"), "whole");
  EXPECT_FALSE(fs::exists(d / (".out.bvh.tmp-" + dead + "-0")));
  EXPECT_FALSE(fs::exists(d / (".other.json.tmp-" + dead + "-3")));
  EXPECT_TRUE(fs::exists(d / (".fresh.bvh.tmp-" + dead + "-0")));
  EXPECT_TRUE(fs::exists(d / ".notours.tmp-x-0"));
}

TEST(HostileOutput, AnOutputSetWritesAllOrNone) {
  const fs::path d = folder("set");
  EXPECT_NE(input_error([&] { OutputSet({d / "a.bvh", d / "missing" / "b.json"}); }).find("does not exist"),
            std::string::npos);
  EXPECT_NE(input_error([&] { OutputSet({d / "a.bvh", d / "a.bvh"}); }).find("the same file"), std::string::npos);
  {
    OutputSet s({d / "a.bvh", d / "b.json", ""});
    s.stage(d / "a.bvh", "A");
    // the work fails before the second output: the set is dropped uncommitted
  }
  EXPECT_TRUE(fs::is_empty(d));
  write(d / "b.json", "old");
  {
    OutputSet s({d / "a.bvh", d / "b.json"});
    s.stage(d / "a.bvh", "A");
    s.stage(d / "b.json", "B");
    EXPECT_EQ(slurp(d / "b.json"), "old");  // nothing replaced before the commit
    s.commit();
  }
  EXPECT_EQ(slurp(d / "a.bvh"), "A");
  EXPECT_EQ(slurp(d / "b.json"), "B");
}

// ---- model fields ----

namespace {

// A small valid walk model.
Model tiny_model() {
  Model m;
  m.clip.fps = 30;
  m.frames = 4;
  m.features = FeatureSet::parse("position,offset");
  const int f = m.features.rig_count();
  m.rig_std.mean = Eigen::RowVectorXd::Zero(f);
  m.rig_std.sd = Eigen::RowVectorXd::Ones(f);
  m.centroids = RowMatrix::Zero(1, f);
  m.theta = {RowMatrix::Zero(f + 1, kChannels * m.frames)};
  m.sizes = {1};
  m.method = Method::walk;
  m.clip.reference = ReferenceMode::canonical;
  m.cycle_seconds = 1.1;
  m.stance.assign(2 * m.frames, 0.5);
  m.hub_path.assign(m.frames, Vec3(0, 1, 0));
  m.train_clips = 1;
  m.train_joints = 1;
  m.train_sources = {"walk.bvh"};
  return m;
}

// The message of loading the tiny model with its JSON text changed by `edit`.
std::string load_edited(const std::string& name, const std::function<void(std::string&)>& edit) {
  const fs::path p = scratch() / name;
  std::string text = format_model(tiny_model());
  edit(text);
  write(p, text);
  return input_error([&] { load_model(p); });
}

std::string load_with(const std::string& name, const std::function<void(json&)>& edit) {
  return load_edited(name, [&](std::string& text) {
    json j = json::parse(text);
    edit(j);
    text = j.dump();
  });
}

}  // namespace

TEST(HostileModel, EveryFieldIsRangeCheckedAndNamed) {
  struct Case {
    const char* field;
    json value;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"frames", 1e300, "\"config.frames\" is 1e+300, outside [1, 1000000]"},
      {"frames", 400000000, "\"config.frames\" is 400000000"},
      {"frames", 300000000.0, "\"config.frames\""},
      {"frames", 4.5, "\"config.frames\" is 4.5, not a whole number"},
      {"frames", "4", "\"config.frames\" should be a whole number"},
      {"iterations", 1e62, "\"config.iterations\" is 1e+62"},
      {"k", 0, "\"config.k\" is 0"},
      {"k", 18446744073709551615ull, "\"config.k\""},
      {"fps", 1e7, "\"config.fps\" is 10000000.0, outside (0, 1000]"},
      {"fps", 0, "\"config.fps\""},
      {"cycle_seconds", 1e6, "\"config.cycle_seconds\" is 1000000.0, outside [0, 60]"},
      {"cycle_seconds", 1e300, "\"config.cycle_seconds\""},
      {"foot_clearance", 2, "\"config.foot_clearance\" is 2, outside [0, 1]"},
      {"foot_clearance", -0.1, "\"config.foot_clearance\""},
      {"arm_swing", 3, "\"config.arm_swing\" is 3, outside [0, 2]"},
      {"arm_swing", -1, "\"config.arm_swing\""},
      {"cluster_parts", 3, "\"config.cluster_parts\" should be an array"},
      {"cluster_parts", json::array({1, 2}), "\"config.cluster_parts\" has 2 values"},
      {"cluster_parts", json::array({1.5}), "\"config.cluster_parts\" should hold whole numbers"},
      {"cluster_parts", json::array({8192}), "\"config.cluster_parts[0]\" is 8192, outside [0, 8191]"},
      {"alpha", -1, "\"config.alpha\""},
      {"ridge", -1, "\"config.ridge\""},
      {"cycles", -2, "\"config.cycles\""},
      {"heading", 1, "\"config.heading\" should be true or false"},
      {"solver", "newton", "\"config.solver\" is 'newton'"},
  };
  for (const Case& c : cases) {
    const std::string e = load_with(std::string("model_") + c.field + ".json", [&](json& j) { j["config"][c.field] = c.value; });
    EXPECT_NE(e.find(std::string("model_") + c.field + ".json: corrupt anyrig model: " + c.message), std::string::npos)
        << c.field << " = " << c.value.dump() << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos);
  }
  EXPECT_NE(load_with("stance.json", [](json& j) { j["config"]["stance"][3] = 1e308; }).find("\"config.stance[3]\" is 1e+308"),
            std::string::npos);
  EXPECT_NE(load_with("hub.json", [](json& j) { j["config"]["hub_path"].push_back(0); }).find("\"config.hub_path\" has 13 values"),
            std::string::npos);
  EXPECT_NE(load_with("sizes.json", [](json& j) { j["cluster_sizes"][0] = -1; }).find("\"cluster_sizes[0]\""), std::string::npos);
  EXPECT_NE(load_with("clips.json", [](json& j) { j["training"]["clips"] = 1e20; }).find("\"training.clips\""), std::string::npos);
}

// The peaks' slopes on speed (WalkPace): written and read back as they were, absent in a model
// written before them (0: the mean pace's peaks at every speed), and range-checked by name.
TEST(HostileModel, PeakSlopesOnSpeedRoundTripAndAreRangeChecked) {
  Model m = tiny_model();
  m.pace.mean = 1, m.pace.min = 0.5, m.pace.max = 1.5;
  m.pace.cadence_a = 90, m.pace.cadence_b = 20, m.pace.cadence_min = 80, m.pace.cadence_max = 130;
  m.pace.slope.assign(3 * static_cast<std::size_t>(m.k()) * m.frames, 0.0);
  m.pace.foot_clearance_slope = 0.026, m.pace.arm_swing_slope = 0.38;
  const fs::path p = scratch() / "paced.json";
  write(p, format_model(m));
  const Model back = load_model(p);
  EXPECT_EQ(back.pace.foot_clearance_slope, 0.026);
  EXPECT_EQ(back.pace.arm_swing_slope, 0.38);
  json j = json::parse(format_model(m));
  j["config"]["pace"].erase("foot_clearance_slope");
  j["config"]["pace"].erase("arm_swing_slope");
  write(p, j.dump());
  const Model old = load_model(p);
  EXPECT_EQ(old.pace.foot_clearance_slope, 0.0);
  EXPECT_EQ(old.pace.arm_swing_slope, 0.0);
  j["config"]["pace"]["arm_swing_slope"] = 20;
  write(p, j.dump());
  const std::string e = input_error([&] { load_model(p); });
  EXPECT_NE(e.find("paced.json: corrupt anyrig model: \"config.pace.arm_swing_slope\" is 20, outside [-10, 10]"),
            std::string::npos)
      << e;
}

TEST(HostileModel, VersionsOverflowsAndShortArraysAreRefused) {
  EXPECT_NE(load_with("version.json", [](json& j) { j["version"] = 4294967297ull; })
                .find("version.json: anyrig model format version 4294967297; this anyrig reads version 1"),
            std::string::npos);
  const std::string inf = load_edited("inf.json", [](std::string& t) { t.replace(t.find("\"fps\":30.0"), 10, "\"fps\":1e999"); });
  EXPECT_NE(inf.find("inf.json: corrupt anyrig model: number overflow"), std::string::npos) << inf;
  // a row count that the file does not hold is refused before the matrix is allocated
  const std::string rows = load_with("rows.json", [](json& j) {
    j["config"]["frames"] = 1000000;
    j["config"]["stance"] = json::array();
    j["config"]["hub_path"] = json::array();
    j["config"]["method"] = "paper";
  });
  EXPECT_NE(rows.find("theta[0] row 0 should have 6000000 values"), std::string::npos) << rows;
  // whole numbers written as floats, and the model as written, still load
  const fs::path p = scratch() / "float.json";
  std::string text = format_model(tiny_model());
  text.replace(text.find("\"frames\":4"), 10, "\"frames\":4.0");
  write(p, text);
  EXPECT_EQ(load_model(p).frames, 4);
}

TEST(HostileModel, NamesThatAreNotUtf8AreWrittenReplaced) {
  Model m = tiny_model();
  m.train_sources = {"walk\xff\xfe.bvh"};
  const fs::path p = scratch() / "names.json";
  save_model(p, m);
  EXPECT_EQ(load_model(p).train_sources[0], "walk\xEF\xBF\xBD\xEF\xBF\xBD.bvh");
}

// ---- generation bounds ----

TEST(HostileGenerate, FramesAndCyclesBeyondTheLimitsAreUsageErrors) {
  WalkOptions w;
  w.cycles = INT_MAX;
  EXPECT_NE(usage_error([&] { w.check(); }).find("--cycles 2147483647"), std::string::npos);
  w.cycles = 1;
  w.fps = 30;
  w.cycle_seconds = 1e300;
  EXPECT_NE(usage_error([&] { w.check(); }).find("frames"), std::string::npos);
  GenerateOptions g;
  g.frames = INT_MAX;
  EXPECT_NE(usage_error([&] { g.check(); }).find("--frames"), std::string::npos);
  EXPECT_NE(usage_error([] { limits::check_motion_size(1000, limits::kMaxMotionValues, "--cycles 3"); }).find("values"),
            std::string::npos);
}

// ---- the command line ----

namespace {

using Result = anyrig::testing::CliRun;
using anyrig::testing::last_line;

Result run(const std::string& args) { return anyrig::testing::run_anyrig(args, scratch()); }

class HostileCli : public ::testing::Test {
 protected:
  static fs::path dir() { return scratch() / "cli"; }
  static void SetUpTestSuite() {
    fs::remove_all(dir());
    fs::create_directories(dir());
    Result r = run("synth --out " + (dir() / "walks").string() + " --rigs 4 --seconds 3");
    ASSERT_EQ(r.code, 0) << r.err;
    r = run("train --backend cpu --data " + (dir() / "walks").string() + " -o " + (dir() / "model.json").string());
    ASSERT_EQ(r.code, 0) << r.err;
  }
  static std::string rig() { return (dir() / "walks" / "synth_s1_000.bvh").string(); }
  static std::string model() { return (dir() / "model.json").string(); }
};

}  // namespace

TEST_F(HostileCli, EachHostileInputIsItsExitCodeAndOneLineAndNoOutput) {
  const fs::path d = dir();
  const json good = json::parse(slurp(model()));
  auto hostile_model = [&](const std::string& name, const char* field, const json& v) {
    json j = good;
    j["config"][field] = v;
    write(d / name, j.dump());
    return (d / name).string();
  };
  write(d / "hour.bvh", std::string(kTinyRig).replace(kTinyRig.find("0.0333333"), 9, "1e300"));
  ASSERT_EQ(::mkfifo((d / "fifo.bvh").c_str(), 0600), 0);
  const std::string out = (d / "out.bvh").string(), m_out = (d / "m.json").string();
  struct Case {
    std::string args;
    int code;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {"train --backend cpu --data /dev/zero -o " + m_out, 1, "/dev/zero: is a character device"},
      {"info " + (d / "fifo.bvh").string(), 1, "fifo.bvh: is a FIFO"},
      {"info " + (d / "hour.bvh").string(), 1, "hour.bvh:18: Frame Time '1e300'"},
      {"generate --model " + hostile_model("cycle.json", "cycle_seconds", 1e6) + " --rig " + rig() + " -o " + out, 1,
       "cycle.json: corrupt anyrig model: \"config.cycle_seconds\""},
      {"generate --model " + hostile_model("fps.json", "fps", 1e7) + " --rig " + rig() + " -o " + out, 1,
       "fps.json: corrupt anyrig model: \"config.fps\""},
      {"generate --model " + hostile_model("frames.json", "frames", 3e8) + " --rig " + rig() + " -o " + out, 1,
       "frames.json: corrupt anyrig model: \"config.frames\""},
      {"generate --model " + model() + " --rig " + rig() + " -o " + out + " --cycles 2147483647", 2, "--cycles: '2147483647'"},
      {"generate --model " + model() + " --rig " + rig() + " -o " + out + " --frames 2147483647", 2, "--frames"},
      {"generate --model " + model() + " --rig " + rig() + " -o " + (d / "fifo.bvh").string(), 1,
       "fifo.bvh: cannot write: is a FIFO"},
      {"generate --model " + model() + " --rig " + rig() + " -o " + out + " --json " + (d / "none" / "g.json").string(), 1,
       "g.json: cannot write: folder"},
      {"train --backend cpu --data " + (d / "walks").string() + " -o " + m_out + " --json " + (d / "none" / "t.json").string(),
       1, "t.json: cannot write: folder"},
      {"train --backend cpu --data " + (d / "walks").string() + " -o " + m_out + " --fps 1e9", 2, "--fps"},
  };
  for (const Case& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.err;
    const std::string line = last_line(r.err);
    EXPECT_EQ(line.find("anyrig: "), 0u) << c.args << "\n" << r.err;
    EXPECT_NE(line.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
    EXPECT_FALSE(fs::exists(m_out)) << c.args;
  }
  EXPECT_TRUE(fs::is_fifo(d / "fifo.bvh"));
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST_F(HostileCli, SkipBadTrainsOnTheRestAndCountsThem) {
  const fs::path data = dir() / "mixed";
  fs::remove_all(data);
  fs::copy(dir() / "walks", data);
  write(data / "broken.bvh", "HIERARCHY\nROOT Hips\n{\n");
  fs::copy_file(data / "synth_s1_001.bvh", data / "name\xff.bvh");  // a file name that is not UTF-8
  const std::string m = (dir() / "skip.json").string(), summary = (dir() / "skip_train.json").string();
  Result r = run("train --backend cpu --data " + data.string() + " -o " + m);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(last_line(r.err).find("broken.bvh:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(m));
  r = run("train --backend cpu --skip-bad --data " + data.string() + " -o " + m + " --json " + summary);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("anyrig: skipped " + (data / "broken.bvh").string() + ":"), std::string::npos) << r.err;
  const json j = json::parse(slurp(summary));
  EXPECT_EQ(j["skipped_files"], 1);
  EXPECT_EQ(j["clips"], 5);
  int replaced = 0;
  for (const std::string& s : load_model(m).train_sources) {
    EXPECT_EQ(s.find("broken"), std::string::npos) << s;
    replaced += s.find("name\xEF\xBF\xBD.bvh") != std::string::npos;
  }
  EXPECT_GT(replaced, 0);
}

TEST_F(HostileCli, OutputsThroughLinksAndOverDebris) {
  const fs::path d = dir() / "links";
  fs::remove_all(d);
  fs::create_directories(d);
  write(d / "real.bvh", "old");
  fs::create_symlink("real.bvh", d / "walk.bvh");
  const Result r = run("generate --model " + model() + " --rig " + rig() + " -o " + (d / "walk.bvh").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(d / "walk.bvh"));
  EXPECT_EQ(slurp(d / "real.bvh").rfind("HIERARCHY", 0), 0u);
  // a joint name that is not UTF-8 goes into info's JSON replaced
  std::string odd = kTinyRig;
  odd.replace(odd.find("Spine"), 5, "Sp\xffne");
  write(d / "odd.bvh", odd);
  const Result info = run("info " + (d / "odd.bvh").string() + " --json " + (d / "odd.json").string());
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(json::parse(slurp(d / "odd.json"))["joints"][1]["name"], "Sp\xEF\xBF\xBDne");
}
