// The command line as a user meets it: exit codes, one-line errors naming the file, no
// half-written output, the --json keys.
#include <gtest/gtest.h>

#include <cmath>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_support.hpp"

using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

using Result = anyrig::testing::CliRun;
using anyrig::testing::last_line;

fs::path scratch() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / ("anyrig-cli-" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

Result run(const std::string& args) { return anyrig::testing::run_anyrig(args, scratch()); }

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

const char* kTinyRig =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    " JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n"
    "}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n0 0 0 0 0 0 0 0 0\n0 0 1 0 0 0 0 0 0\n";

class Cli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Result r = run("synth --out " + (scratch() / "walks").string() + " --rigs 8 --seed 3");
    ASSERT_EQ(r.code, 0) << r.err;
  }
};

}  // namespace

TEST_F(Cli, HelpAndUsage) {
  EXPECT_EQ(run("--help").code, 0);
  for (const char* c : {"info", "synth", "train", "generate", "evaluate"}) {
    const Result r = run(std::string(c) + " --help");
    EXPECT_EQ(r.code, 0) << c;
    EXPECT_NE(r.out.find("--"), std::string::npos) << c;
  }
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("train --data x").code, 2);                     // no -o
  EXPECT_EQ(run("train --data x -o m --backend gpu").code, 2);  // not a backend
}

TEST_F(Cli, BadOptionValuesAreUsageErrors) {
  const std::string walks = (scratch() / "walks").string();
  const fs::path model = scratch() / "never.json";
  Result r = run("train --data " + walks + " -o " + model.string() + " --alpha -1 --backend cpu");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(last_line(r.err).find("--alpha"), std::string::npos) << r.err;
  r = run("train --data " + walks + " -o " + model.string() + " --features position,wings --backend cpu");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(last_line(r.err).find("wings"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(model));
}

TEST_F(Cli, DivergingGradientDescentWritesNoModel) {
  const fs::path model = scratch() / "diverged.json";
  const Result r = run("train --data " + (scratch() / "walks").string() + " -o " + model.string() +
                       " --solver gd --alpha 50 --backend cpu");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(last_line(r.err).find("--alpha 50"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(model));
}

TEST_F(Cli, BadInputIsOneLineNamingTheFileWithExitCodeOne) {
  const fs::path d = scratch();
  write(d / "empty.bvh", "");
  write(d / "binary.bvh", std::string("\x7f" "ELF\0\0\0\x01\x02\x03", 10));
  write(d / "short.bvh", std::string(kTinyRig).substr(0, std::string(kTinyRig).size() - 4) + "\n");
  std::string one = "HIERARCHY\nROOT Only\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3\n";
  write(d / "one.bvh", one);
  fs::create_directories(d / "nobvh");
  write(d / "nobvh" / "readme.txt", "no clips here");
  write(d / "foreign.json", "{\"weights\": [1, 2, 3]}");
  // four rotation channels on one joint: once a stack buffer overflow in the Euler conversion
  std::string four = kTinyRig;
  four.replace(four.find("CHANNELS 3 Zrotation Xrotation Yrotation"), 40, "CHANNELS 4 Zrotation Xrotation Yrotation Zrotation");
  four.replace(four.find("0 0 0 0 0 0 0 0 0\n"), 18, "0 0 0 0 0 0 0 0 0 0\n");
  four.replace(four.find("0 0 1 0 0 0 0 0 0\n"), 18, "0 0 1 0 0 0 0 0 0 0\n");
  write(d / "fourrot.bvh", four);
  struct Case {
    std::string args, needle;
  };
  const std::vector<Case> cases = {
      {"info " + (d / "missing.bvh").string(), "missing.bvh"},
      {"info " + (d / "empty.bvh").string(), "empty.bvh"},
      {"info " + (d / "binary.bvh").string(), "binary.bvh"},
      {"info " + (d / "short.bvh").string(), "short.bvh:"},
      {"train --backend cpu -o " + (d / "m.json").string() + " --data " + (d / "nobvh").string(), "nobvh"},
      {"train --backend cpu -o " + (d / "m.json").string() + " --data " + (d / "one.bvh").string(), "one.bvh"},
      {"info " + (d / "fourrot.bvh").string(), "fourrot.bvh:9:"},
      {"train --backend cpu -o " + (d / "m.json").string() + " --data " + (d / "fourrot.bvh").string() + " " +
           (scratch() / "walks").string(),
       "fourrot.bvh:9:"},
      {"generate --model " + (d / "foreign.json").string() + " --rig " + (d / "one.bvh").string() + " -o " +
           (d / "out.bvh").string(),
       "foreign.json"},
  };
  for (const Case& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.code, 1) << c.args << "\n" << r.err;
    const std::string line = last_line(r.err);
    EXPECT_NE(line.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(line.find("internal error"), std::string::npos) << line;
  }
  // a parse error names the line
  const Result r = run("info " + (d / "short.bvh").string());
  EXPECT_NE(last_line(r.err).find("short.bvh:20"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "m.json"));
  EXPECT_FALSE(fs::exists(d / "out.bvh"));
}

TEST_F(Cli, TrainGenerateEvaluateWithJson) {
  // the paper's method (--paper): rotations regressed, T frames written, DTW scores
  const fs::path d = scratch();
  const std::string walks = (d / "walks").string();
  Result r = run("train --paper --data " + walks + " -o " + (d / "model.json").string() + " --json " +
                 (d / "train.json").string() + " --backend cpu");
  ASSERT_EQ(r.code, 0) << r.err;
  const json t = json::parse(slurp(d / "train.json"));
  for (const char* key : {"clips", "joints", "k", "frames", "kmeans_iterations", "backend", "gd_cost", "exact_cost", "seconds"})
    EXPECT_TRUE(t.contains(key)) << key;
  EXPECT_EQ(t["clips"], 8);
  EXPECT_EQ(t["method"], "paper");
  EXPECT_TRUE(t["seconds"].contains("kmeans"));

  r = run("synth --out " + (d / "rig").string() + " --rigs 1 --seed 99");
  ASSERT_EQ(r.code, 0);
  const std::string rig = (d / "rig" / "synth_s99_000.bvh").string();
  r = run("generate --model " + (d / "model.json").string() + " --rig " + rig + " -o " + (d / "walk.bvh").string() +
          " --backend cpu --json " + (d / "gen.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("walk.bvh"), std::string::npos);
  EXPECT_NE(r.out.find("DTW error"), std::string::npos);
  EXPECT_TRUE(json::parse(slurp(d / "gen.json")).contains("dtw_translation"));
  r = run("info " + (d / "walk.bvh").string());
  EXPECT_EQ(r.code, 0) << r.err;

  r = run("evaluate --paper --data " + walks + " --backend cpu --json " + (d / "eval.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const json e = json::parse(slurp(d / "eval.json"));
  for (const char* key : {"dtw_translation", "dtw_rotation", "baselines", "train_clips", "test_clips"})
    EXPECT_TRUE(e.contains(key)) << key;
  EXPECT_TRUE(e["baselines"]["all_points"].contains("dtw_translation"));
  EXPECT_TRUE(e["baselines"]["nearest_joint"].contains("dtw_rotation"));
  EXPECT_EQ(e["train_clips"].get<int>() + e["test_clips"].get<int>(), 8);

  r = run("evaluate --paper --data " + walks + " --model " + (d / "model.json").string() + " --backend cpu --json " +
          (d / "evalm.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(slurp(d / "evalm.json"))["test_clips"], 8);
}

TEST_F(Cli, TheWalkMethodIsTheDefault) {
  const fs::path d = scratch();
  const std::string walks = (d / "walks").string();
  Result r = run("train --data " + walks + " -o " + (d / "walk.json").string() + " --json " +
                 (d / "train.json").string() + " --backend cpu");
  ASSERT_EQ(r.code, 0) << r.err;
  const json t = json::parse(slurp(d / "train.json"));
  EXPECT_EQ(t["method"], "walk");
  EXPECT_EQ(t["clips"], 8);                 // clips, not cycles
  EXPECT_GT(t["cycles"].get<int>(), 8);     // 4 s walks hold several cycles each
  EXPECT_GT(t["cycle_seconds"].get<double>(), 0.6);
  EXPECT_LT(t["cycle_seconds"].get<double>(), 1.8);
  ASSERT_TRUE(t["selection"].is_object());  // solver and ridge by cross-validation
  EXPECT_EQ(t["selection"]["cv_error"].size(), t["selection"]["ridges"].size());
  const double cycle = t["cycle_seconds"].get<double>();

  r = run("synth --out " + (d / "rig").string() + " --rigs 1 --seed 99");
  ASSERT_EQ(r.code, 0);
  const std::string rig = (d / "rig" / "synth_s99_000.bvh").string();
  r = run("generate --model " + (d / "walk.json").string() + " --rig " + rig + " -o " + (d / "w.bvh").string() +
          " --cycles 3 --backend cpu --json " + (d / "gen.json").string() + " --plots " + (d / "plots").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const json g = json::parse(slurp(d / "gen.json"));
  EXPECT_EQ(g["frames"], 3 * static_cast<int>(std::lround(cycle * 30)));
  for (const char* key : {"pose_error_cm", "stride_ratio", "foot_skate_cm_per_s", "penetration_cm", "foot_lift_ratio", "arm_swing_ratio"})
    EXPECT_TRUE(g.contains(key)) << key;
  EXPECT_TRUE(fs::exists(d / "plots" / "synth_s99_000_strip.png"));
  EXPECT_TRUE(fs::exists(d / "plots" / "synth_s99_000_feet.png"));
  EXPECT_TRUE(fs::exists(d / "plots" / "synth_s99_000_arms.png"));
  r = run("info " + (d / "w.bvh").string() + " --json " + (d / "info.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(slurp(d / "info.json"))["frames"], g["frames"]);
  // exactly N frames, and a clear refusal of zero cycles
  r = run("generate --model " + (d / "walk.json").string() + " --rig " + rig + " -o " + (d / "w50.bvh").string() +
          " --frames 50 --backend cpu --json " + (d / "gen50.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(slurp(d / "gen50.json"))["frames"], 50);
  r = run("generate --model " + (d / "walk.json").string() + " --rig " + rig + " -o " + (d / "w0.bvh").string() +
          " --cycles 0 --backend cpu");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(last_line(r.err).find("--cycles"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "w0.bvh"));
  // a walk at a speed inside the training walks' range goes at that speed; one outside is
  // refused, naming the range, and nothing is written
  const json pace = json::parse(slurp(d / "walk.json"))["config"]["pace"];
  const double speed = 1.7 * pace["speed_mean"].get<double>();
  r = run("generate --model " + (d / "walk.json").string() + " --rig " + rig + " -o " + (d / "ws.bvh").string() +
          " --speed " + std::to_string(speed) + " --backend cpu --json " + (d / "gens.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(json::parse(slurp(d / "gens.json"))["speed_m_per_s"].get<double>(), speed, 1e-3 * speed);
  r = run("generate --model " + (d / "walk.json").string() + " --rig " + rig + " -o " + (d / "wf.bvh").string() +
          " --speed " + std::to_string(3 * 1.7 * pace["speed_max"].get<double>()) + " --backend cpu");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(last_line(r.err).find("outside the training walks'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "wf.bvh"));

  r = run("evaluate --data " + walks + " --backend cpu --json " + (d / "eval.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const json e = json::parse(slurp(d / "eval.json"));
  for (const char* key : {"pose_error_cm", "stride_ratio", "foot_skate_cm_per_s", "penetration_cm", "foot_lift_ratio", "arm_swing_ratio", "dtw_translation",
                          "foot_lift_cm", "true_foot_lift_cm", "arm_swing_cm", "true_arm_swing_cm", "foot_lift_ratio_of_means",
                          "arm_swing_ratio_of_means"})
    EXPECT_TRUE(e.contains(key)) << key;
  // the ratio of means is the ratio of the two means it is made of
  ASSERT_TRUE(e["arm_swing_cm"].is_number() && e["true_arm_swing_cm"].is_number()) << e.dump();
  EXPECT_NEAR(e["arm_swing_ratio_of_means"].get<double>(),
              e["arm_swing_cm"].get<double>() / e["true_arm_swing_cm"].get<double>(), 1e-9);
  // (no "real_walk" row here: procedural rigs differ in joint count, and a real walk is only
  // compared on the same skeleton; test_walk checks it on CMU)
  for (const char* base : {"paper", "all_points", "nearest_joint"})
    for (const char* key : {"pose_error_cm", "stride_ratio", "foot_skate_cm_per_s", "penetration_cm", "foot_lift_ratio", "arm_swing_ratio"})
      EXPECT_TRUE(e["baselines"][base].contains(key)) << base << " " << key;
  EXPECT_EQ(e["split"], "subject");
  EXPECT_EQ(e["train_clips"].get<int>() + e["test_clips"].get<int>(), 8);

  r = run("evaluate --data " + walks + " --model " + (d / "walk.json").string() + " --backend cpu --json " +
          (d / "evalm.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = json::parse(slurp(d / "evalm.json"));
  EXPECT_EQ(m["test_clips"], 8);
  EXPECT_TRUE(m.contains("pose_error_cm"));
}

TEST_F(Cli, SynthIsDeterministic) {
  const fs::path d = scratch();
  ASSERT_EQ(run("synth --out " + (d / "a").string() + " --rigs 3 --seed 42").code, 0);
  ASSERT_EQ(run("synth --out " + (d / "b").string() + " --rigs 3 --seed 42").code, 0);
  for (int i = 0; i < 3; ++i) {
    const std::string name = "synth_s42_00" + std::to_string(i) + ".bvh";
    EXPECT_EQ(slurp(d / "a" / name), slurp(d / "b" / name)) << name;
    EXPECT_FALSE(slurp(d / "a" / name).empty());
  }
}
