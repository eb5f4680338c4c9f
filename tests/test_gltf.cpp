// glTF rigs in and out: a character made in the test (tests/gltf_character.hpp: rest
// rotations, an armature that turns and scales, a skinned mesh) read as a skeleton whose rest
// pose and animation match the node tree's, written back with a walk that reads back as the
// same motion and leaves the asset untouched, BVH rigs as skeleton-only files, the refusals,
// and the command line (generate with glTF rigs and outputs, --fps, folders of rigs, --data).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/fileio.hpp"
#include "generation/generate.hpp"
#include "gltf_character.hpp"
#include "learning/model.hpp"
#include "rig/bvh.hpp"
#include "rig/gltf.hpp"
#include "synthesis/synth.hpp"
#include "test_support.hpp"

using namespace anyrig;
using anyrig::testing::Character;
using anyrig::testing::make_character;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kMetres = 0.0564;  // the synth rigs' CMU units

const BvhFile& synth_rig() {
  static const BvhFile b = synth_clip(3, 0, 2.0).bvh;
  return b;
}

// The joint with the most children below the root (a scale there moves every child).
int branching_joint(const Skeleton& sk) {
  int best = 1;
  for (int j = 1; j < sk.size(); ++j)
    if (sk.joints[j].children.size() > sk.joints[best].children.size()) best = j;
  return best;
}

std::string error_of(const std::string& bytes, const std::string& source = "char.glb") {
  try {
    parse_gltf(bytes, source, ".");
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("WRONG EXCEPTION TYPE: ") + e.what();
  }
  return "";
}

#define EXPECT_REFUSED(bytes, part)                                                      \
  do {                                                                                   \
    const std::string msg_ = error_of(bytes);                                            \
    ASSERT_FALSE(msg_.empty()) << "expected an error containing: " << (part);             \
    EXPECT_EQ(msg_.rfind("char.glb: ", 0), 0u) << msg_;                                   \
    EXPECT_EQ(msg_.find('\n'), std::string::npos) << msg_;                                \
    EXPECT_NE(msg_.find(part), std::string::npos) << msg_;                                \
  } while (0)

// World positions of every joint, frame by frame.
std::vector<std::vector<Vec3>> positions(const Skeleton& sk, const Motion& m) {
  std::vector<std::vector<Vec3>> out;
  Pose p;
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(sk, m.frame(f), p);
    out.push_back(p.position);
  }
  return out;
}

double max_distance(const std::vector<std::vector<Vec3>>& a, const std::vector<std::vector<Vec3>>& b, double scale,
                    const Vec3& shift = Vec3::Zero()) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t f = 0; f < std::min(a.size(), b.size()); ++f)
    for (std::size_t j = 0; j < a[f].size(); ++j) worst = std::max(worst, (a[f][j] - (b[f][j] * scale + shift)).norm());
  return worst;
}

// The GLB's JSON chunk and BIN chunk.
std::pair<json, std::string> split_glb(const std::string& glb) {
  std::uint32_t jl = 0, bl = 0;
  std::memcpy(&jl, glb.data() + 12, 4);
  std::memcpy(&bl, glb.data() + 20 + jl, 4);
  return {json::parse(glb.substr(20, jl)), glb.substr(28 + jl, bl)};
}

Motion motion_of(const GltfRig& rig, const Motion& source_motion) {
  Motion m = source_motion;  // the same channel layout: root 6, others 3, ZYX
  EXPECT_EQ(m.channels, rig.file.skeleton.channel_count());
  return m;
}

}  // namespace

TEST(GltfRead, TheRestPoseIsTheNodeTreesWithRotationsAndScalesBakedIn) {
  const Skeleton& sk = synth_rig().skeleton;
  const Character c = make_character(sk, nullptr, kMetres, 7, branching_joint(sk));
  const GltfRig rig = parse_gltf(c.glb(), "char.glb", ".");
  ASSERT_EQ(rig.file.skeleton.size(), sk.size());
  EXPECT_EQ(rig.file.motion.frames, 0);
  const Pose rest = forward_kinematics(rig.file.skeleton, nullptr);
  for (int j = 0; j < sk.size(); ++j) {
    EXPECT_EQ(rig.file.skeleton.joints[j].name, "mixamorig:" + sk.joints[j].name);
    EXPECT_EQ(rig.file.skeleton.joints[j].parent, sk.joints[j].parent);
    EXPECT_LT((rest.position[j] - c.world[j].block<3, 1>(0, 3)).norm(), 1e-9) << j;
    EXPECT_EQ(rig.nodes[j], c.joint_nodes[j]);
    EXPECT_TRUE(rig.rest_world[j].toRotationMatrix().isApprox(c.world[j].block<3, 3>(0, 0) / rig.rest_scale[j], 1e-9));
  }
  EXPECT_EQ(rig.file.skeleton.joints[0].rotation_order(), "ZYX");
  EXPECT_TRUE(rig.file.skeleton.joints[0].has_position_channels());
  EXPECT_EQ(rig.file.skeleton.channel_count(), 6 + 3 * (sk.size() - 1));
  // The same from the .gltf form, the buffer a base64 data URI.
  const GltfRig text = parse_gltf(c.gltf(), "char.gltf", ".");
  const Pose text_rest = forward_kinematics(text.file.skeleton, nullptr);
  for (int j = 0; j < sk.size(); ++j) EXPECT_LT((text_rest.position[j] - rest.position[j]).norm(), 1e-12);
}

TEST(GltfRead, AnAnimationIsSampledToTheRigsChannels) {
  const BvhFile& b = synth_rig();
  const Character c = make_character(b.skeleton, &b.motion, kMetres, 11);
  const GltfRig rig = parse_gltf(c.glb(), "char.glb", ".");
  EXPECT_EQ(rig.animation, "mocap");
  ASSERT_EQ(rig.file.motion.frames, b.motion.frames);
  EXPECT_NEAR(rig.file.motion.fps(), b.motion.fps(), 1e-9);
  // The keys are floats: within 0.1 mm of the source motion, placed where the armature stands.
  EXPECT_LT(max_distance(positions(rig.file.skeleton, rig.file.motion), positions(b.skeleton, b.motion), kMetres,
                         Vec3(0.5, 0, -0.25)),
            1e-4);
}

TEST(GltfWrite, TheWalkReadsBackAsTheSameMotionAndTheAssetIsUntouched) {
  const BvhFile& b = synth_rig();
  const Character c = make_character(b.skeleton, nullptr, kMetres, 5, branching_joint(b.skeleton));
  const GltfRig rig = parse_gltf(c.glb(), "char.glb", ".");
  const Character animated = make_character(b.skeleton, &b.motion, kMetres, 5, branching_joint(b.skeleton));
  const Motion walk = parse_gltf(animated.glb(), "a.glb", ".").file.motion;
  const std::string out = format_gltf(rig, motion_of(rig, walk), GltfAnimationOptions{}, true);
  const auto [doc, bin] = split_glb(out);
  for (const char* key : {"meshes", "materials", "skins", "extensionsUsed", "nodes", "scenes", "asset"})
    EXPECT_EQ(doc[key], c.doc[key]) << key;
  EXPECT_EQ(bin.substr(0, c.bin.size()), c.bin) << "the input's buffer comes first, byte for byte";
  ASSERT_EQ(doc["animations"].size(), 1u);
  EXPECT_EQ(doc["animations"][0]["name"], "walk");
  EXPECT_EQ(doc["animations"][0]["extras"]["anyrig"]["loop"], true);
  EXPECT_EQ(doc["animations"][0]["channels"].size(), static_cast<std::size_t>(b.skeleton.size() + 1));
  const GltfRig back = parse_gltf(out, "walk.glb", ".");
  ASSERT_EQ(back.file.motion.frames, walk.frames);
  EXPECT_LT(max_distance(positions(back.file.skeleton, back.file.motion), positions(rig.file.skeleton, walk), 1.0), 1e-4);
  // Written again into the asset that has it, the walk gets a name of its own.
  const auto [doc2, bin2] = split_glb(format_gltf(back, back.file.motion, GltfAnimationOptions{}, true));
  ASSERT_EQ(doc2["animations"].size(), 2u);
  EXPECT_EQ(doc2["animations"][1]["name"], "walk_1");
  // As .gltf: one JSON with the buffer inline, the same motion.
  const GltfRig text = parse_gltf(format_gltf(rig, walk, GltfAnimationOptions{}, false), "walk.gltf", ".");
  EXPECT_LT(max_distance(positions(text.file.skeleton, text.file.motion), positions(back.file.skeleton, back.file.motion), 1.0),
            1e-9);
}

TEST(GltfWrite, ABvhRigBecomesASkeletonInMetresAndReadsBack) {
  const BvhFile& b = synth_rig();
  Skeleton sk = b.skeleton;
  sk.joints.back().has_end_site = true;
  sk.joints.back().end_site = Vec3(0, 3, 1);
  sk.joints.back().end_site_name = "Tip";
  const GltfRig made = gltf_from_skeleton(sk, "dir/rig.bvh", kMetres);
  const std::string out = format_gltf(made, b.motion, GltfAnimationOptions{}, true);
  const auto [doc, bin] = split_glb(out);
  EXPECT_EQ(doc["nodes"][0]["name"], "rig");
  EXPECT_FALSE(doc.contains("meshes"));
  EXPECT_EQ(doc["skins"][0]["joints"].size(), static_cast<std::size_t>(sk.size()));
  const GltfRig back = parse_gltf(out, "rig.glb", ".");
  ASSERT_EQ(back.file.skeleton.size(), sk.size());
  for (int j = 0; j < sk.size(); ++j) {
    EXPECT_EQ(back.file.skeleton.joints[j].name, sk.joints[j].name);
    EXPECT_LT((back.file.skeleton.joints[j].offset - kMetres * sk.joints[j].offset).norm(), 1e-12);
  }
  EXPECT_TRUE(back.file.skeleton.joints.back().has_end_site);
  EXPECT_EQ(back.file.skeleton.joints.back().end_site_name, "Tip");
  EXPECT_LT((back.file.skeleton.joints.back().end_site - kMetres * Vec3(0, 3, 1)).norm(), 1e-12);
  EXPECT_LT(max_distance(positions(back.file.skeleton, back.file.motion), positions(sk, b.motion), kMetres), 1e-4);
}

TEST(GltfWrite, TheTravelGoesOnTheRootMotionJoint) {
  const BvhFile& b = synth_rig();
  const Rig rig = make_rig(b.skeleton, &b.motion, b.source);
  EXPECT_EQ(root_motion_joint(rig), 0) << "the synth rigs' root is the hub";
  // A root above a hub with position channels, no motion to tell which travels: at the hub's
  // place (not on the ground) the hub carries the travel; on the ground under it, the root
  // (the game-engine convention, docs/RIGS.md).
  Skeleton sk;
  Joint root;
  root.name = "root";
  root.channels = {ChannelType::Xposition, ChannelType::Yposition, ChannelType::Zposition};
  sk.joints.push_back(root);
  for (Joint j : b.skeleton.joints) {
    j.parent = j.parent + 1;
    for (int& c : j.children) ++c;
    sk.joints.push_back(j);
  }
  sk.joints[0].children = {1};
  int ch = 0;
  for (Joint& j : sk.joints) j.first_channel = ch, ch += static_cast<int>(j.channels.size());
  const Rig grounded = make_rig(sk, nullptr, "grounded.bvh");
  ASSERT_EQ(grounded.layout.hub, 1);
  EXPECT_EQ(root_motion_joint(grounded), 1);
  Skeleton standing = sk;
  const Pose rest = forward_kinematics(sk, nullptr);
  double lo = 0;
  for (int j = 0; j < sk.size(); ++j) lo = std::min({lo, rest.position[j].y(), rest.end_site[j].y()});
  standing.joints[1].offset.y() -= lo;  // the hub stands over the root, the feet on its ground
  EXPECT_EQ(root_motion_joint(make_rig(standing, nullptr, "standing.bvh")), 0);
  // where its own motion keeps the root still while the hips walk, the hips carry it
  Motion still;
  still.frames = 2;
  still.channels = sk.channel_count();
  still.frame_time = 1.0 / 30;
  still.values.assign(2 * static_cast<std::size_t>(still.channels), 0.0);
  const int hub_z = sk.joints[1].first_channel + 2;  // the hub's Zposition (synth roots: X Y Z first)
  ASSERT_EQ(sk.joints[1].channels[2], ChannelType::Zposition);
  for (int f = 0; f < 2; ++f)
    for (std::size_t c = 0; c < 3; ++c) still.values[f * still.channels + sk.joints[1].first_channel + c] = sk.joints[1].offset[c];
  still.values[still.channels + hub_z] += 2.0 * grounded.reference.height;
  const Rig walking_hips = make_rig(sk, &still, "grounded.bvh");
  EXPECT_EQ(root_motion_joint(walking_hips), 1);
}

TEST(GltfRead, BadFilesAreRefusedInOneLineNamingTheFile) {
  const Skeleton& sk = synth_rig().skeleton;
  const BvhFile& b = synth_rig();
  const Character good = make_character(sk, &b.motion, kMetres, 3);
  EXPECT_REFUSED(std::string("glTF\x02\0\0\0", 8), "glTF");
  EXPECT_REFUSED(std::string("{\"asset\": {\"version\": \"2.0\"}"), "glTF");
  EXPECT_REFUSED(good.glb().substr(0, 100), "glTF");
  {
    Character c = good;
    c.doc.erase("skins");
    c.doc["nodes"][1].erase("skin");
    EXPECT_REFUSED(c.glb(), "no skin");
  }
  {
    Character c = good;
    c.doc["nodes"][1]["children"] = {3};  // joint node 3 under the mesh node as well as its parent
    EXPECT_REFUSED(c.glb(), "two parents");
  }
  {
    Character c = good;  // the root under its own last descendant, nothing above it
    c.doc["nodes"][0].erase("children");
    c.doc["nodes"][c.joint_nodes.back()]["children"] = {2};
    EXPECT_REFUSED(c.glb(), "cycle");
  }
  {
    Character c = good;
    c.doc["skins"][0]["joints"].push_back(999);
    EXPECT_REFUSED(c.glb(), "out of range");
  }
  {
    Character c = good;
    const int last = static_cast<int>(c.doc["accessors"].size()) - 1;
    c.doc["accessors"][last]["count"] = 100000;  // the root's translation keys, far past the buffer
    EXPECT_REFUSED(c.glb(), "accessor");
  }
  {
    Character c = good;  // a NaN in the last key of the root translation (the buffer's end)
    const float nan = std::nanf("");
    std::memcpy(c.bin.data() + c.bin.size() - 4, &nan, 4);
    EXPECT_REFUSED(c.glb(), "not a finite number");
  }
  {
    Character c = good;
    c.doc["nodes"][c.joint_nodes[branching_joint(sk)]]["scale"] = {1.0, 2.0, 1.0};
    EXPECT_REFUSED(c.glb(), "not uniform");
  }
  {
    Character c = good;
    c.doc["animations"][0]["samplers"][0]["interpolation"] = "BOUNCY";
    EXPECT_REFUSED(c.glb(), "interpolation");
  }
  {
    Character c = good;  // the mesh's first vertex moved by skin joint 999 (the mesh is posed for its soles)
    const int a = c.doc["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"].get<int>();
    const json& view = c.doc["bufferViews"][c.doc["accessors"][a]["bufferView"].get<int>()];
    const std::uint16_t far = 999;
    std::memcpy(c.bin.data() + view.value("byteOffset", std::size_t{0}), &far, 2);
    EXPECT_REFUSED(c.glb(), "names skin joint 999, out of range");
  }
  {
    Character c = good;
    const int a = c.doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"].get<int>();
    c.doc["accessors"][a]["count"] = 8;  // weights for one box's corners only
    EXPECT_REFUSED(c.glb(), "one element per vertex");
  }
  for (const float last : {1e7f, 3e38f}) {  // a sampler's last key moved a season (or 1e31 years) on
    Character c = good;
    const json& acc = c.doc["accessors"][c.doc["animations"][0]["samplers"][0]["input"].get<int>()];
    const json& view = c.doc["bufferViews"][acc["bufferView"].get<int>()];
    const std::size_t at = view.value("byteOffset", std::size_t{0}) + acc.value("byteOffset", std::size_t{0}) +
                           (acc["count"].get<std::size_t>() - 1) * sizeof(float);
    std::memcpy(c.bin.data() + at, &last, sizeof(float));
    c.doc["accessors"][c.doc["animations"][0]["samplers"][0]["input"].get<int>()]["max"] = {last};
    EXPECT_REFUSED(c.glb(), "frames or");
  }
}

TEST(GltfRead, ReadRigFileAndListFilesTakeBothFormats) {
  const fs::path dir = anyrig::testing::temp_dir("gltf-files");
  const BvhFile& b = synth_rig();
  write_file_atomic(dir / "a.glb", make_character(b.skeleton, nullptr, kMetres, 2).glb());
  write_bvh(dir / "b.bvh", b.skeleton, b.motion);
  write_file_atomic(dir / "c.txt", "not a rig");
  const auto found = list_files({dir.string()}, {".bvh", ".gltf", ".glb"});
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(read_rig_file(found[0]).skeleton.size(), b.skeleton.size());
  EXPECT_EQ(read_rig_file(found[1]).motion.frames, b.motion.frames);
  EXPECT_TRUE(is_gltf_path("X.GLB"));
  EXPECT_FALSE(is_gltf_path("x.bvh"));
  fs::remove_all(dir);
}

// A character's feet: its joints stand inside them, the mesh's soles below. The reader poses
// the skinned mesh at rest (GltfRig::mesh) and make_rig finds the soles 4 cm under the toe
// joints (the test character's toe corners reach that far down), 0 where the boxes end at the
// joints, whatever the rest rotations and a scaled joint; without the mesh nothing tells.
TEST(GltfRead, TheSolesOfASkinnedMeshAreFoundUnderTheFootJoints) {
  const BvhFile& b = synth_rig();
  for (double sole : {0.0, 0.04}) {
    Character c = make_character(b.skeleton, nullptr, kMetres, 9, branching_joint(b.skeleton), "mixamorig:", sole);
    add_end_sites_at_leaves(c, b.skeleton);  // the toes end at the joints: the soles are below them
    const GltfRig g = parse_gltf(c.glb(), "char.glb", ".");
    ASSERT_EQ(g.mesh.lows.size(), static_cast<std::size_t>(g.file.skeleton.size()));
    const Rig rig = make_rig(g.file.skeleton, &g.file.motion, "char.glb", ReferenceMode::canonical, nullptr, &g.mesh);
    EXPECT_EQ(rig.sole.from, "mesh") << sole;
    EXPECT_NEAR(rig.sole.depth, sole, 1e-5);  // metres
    const std::vector<Vec3> nan(g.mesh.lows.size(), Vec3::Constant(std::nan("")));
    const MeshPoints none{nan, nan};
    EXPECT_NE(make_rig(g.file.skeleton, &g.file.motion, "char.glb", ReferenceMode::canonical, nullptr, &none).sole.from,
              "mesh");
    // the mesh on a skin of its own over the same joints (as exporters give clothes and shoes):
    // the rig is the first skin's, the soles still the mesh's
    Character two = c;
    two.doc["skins"].push_back(two.doc["skins"][0]);
    two.doc["nodes"][1]["skin"] = 1;
    const GltfRig g2 = parse_gltf(two.glb(), "char.glb", ".");
    const Rig rig2 = make_rig(g2.file.skeleton, &g2.file.motion, "char.glb", ReferenceMode::canonical, nullptr, &g2.mesh);
    EXPECT_EQ(rig2.sole.from, "mesh");
    EXPECT_NEAR(rig2.sole.depth, sole, 1e-5);
  }
}

namespace {

using Ran = anyrig::testing::CliRun;
Ran anyrig_cli(const std::string& args, const fs::path& dir) { return anyrig::testing::run_anyrig(args, dir); }

// A walk model trained on a few procedural walks, and a folder to work in, made once.
const fs::path& cli_dir() {
  static const fs::path d = anyrig::testing::trained_cli_dir("gltf-cli", 8, 4, "train");
  return d;
}

std::string generate_args(const fs::path& rig, const fs::path& out, const std::string& more = "") {
  return "generate --backend cpu --model " + (cli_dir() / "model.json").string() + " --rig " + rig.string() + " -o " +
         out.string() + " " + more;
}

}  // namespace

TEST(GltfCli, AGltfCharacterWalksOutAsALoopingGlbAndAsBvh) {
  const fs::path& d = cli_dir();
  const BvhFile& b = synth_rig();
  write_file_atomic(d / "char.glb", make_character(b.skeleton, nullptr, kMetres, 9, branching_joint(b.skeleton)).glb());
  const Ran r = anyrig_cli(generate_args(d / "char.glb", d / "walk.glb", "--cycles 2 --json " + (d / "g.json").string()), d);
  ASSERT_EQ(r.code, 0) << r.err;
  const json g = json::parse(read_file(d / "g.json"));
  const GltfRig walk = read_gltf(d / "walk.glb");
  EXPECT_EQ(walk.animation, "walk");
  ASSERT_EQ(walk.file.motion.frames, g["frames"].get<int>());
  EXPECT_EQ((walk.file.motion.frames - 1) % 2, 0) << "two whole cycles and the closing key";
  // The closing key is the first pose again (the loop), one walk further on.
  const Pose first = forward_kinematics(walk.file.skeleton, walk.file.motion.frame(0));
  const Pose last = forward_kinematics(walk.file.skeleton, walk.file.motion.frame(walk.file.motion.frames - 1));
  for (int j = 0; j < walk.file.skeleton.size(); ++j) EXPECT_TRUE(first.local[j].isApprox(last.local[j], 1e-5)) << j;
  EXPECT_GT((last.position[0] - first.position[0]).norm(), 0.5) << "the root travels (metres)";
  // The same character written as BVH: its rest-baked skeleton in metres.
  ASSERT_EQ(anyrig_cli(generate_args(d / "char.glb", d / "walk.bvh"), d).code, 0);
  EXPECT_EQ(read_bvh(d / "walk.bvh").skeleton.size(), b.skeleton.size());
}

// A character whose foot and head bones are leaves, its mesh reaching past them to where the
// bones end (Blender's export: glTF has no bone tails; the BVH rig it was made from has End Sites
// there). make_rig takes those ends from the mesh, the vertex each leaf moves most that is
// farthest from it (end_sites_from_mesh), so the rig is as tall as its BVH rig and walks its
// stride. Without them its height stopped at the head and ankle joints, and the walk was made
// for a body of longer legs: on Blender's own export of a procedural rig (tests/gltf_clients.sh's
// character) the stride came out 1.32 body heights against the BVH rig's 0.81.
TEST(GltfRead, LeafFeetAndHeadTakeTheirEndsFromTheMesh) {
  const BvhFile& b = synth_rig();
  const Character c = make_character(b.skeleton, nullptr, kMetres, 3, -1, "mixamorig:", 0.0, /*tails=*/true);
  const GltfRig g = parse_gltf(c.glb(), "char.glb", ".");
  const Rig mine = make_rig(g.file.skeleton, nullptr, "char.glb", ReferenceMode::canonical, nullptr, &g.mesh);
  const Rig plain = make_rig(g.file.skeleton, nullptr, "char.glb", ReferenceMode::canonical);
  const Rig bvh = make_rig(b.skeleton, nullptr, b.source, ReferenceMode::canonical);
  std::vector<int> ends = mine.layout.leg_tips;
  ends.push_back(mine.layout.head);
  const Pose at = forward_kinematics(mine.skeleton, nullptr), was = forward_kinematics(b.skeleton, nullptr);
  for (int j : ends) {
    ASSERT_TRUE(mine.skeleton.joints[j].has_end_site) << mine.skeleton.joints[j].name;
    EXPECT_FALSE(plain.skeleton.joints[j].has_end_site);
    // at the tail box's far corner: the BVH End Site, 3 cm (the box's half width) to each side
    const Vec3 d = (at.end_site[j] - at.position[j]) - (was.end_site[j] - was.position[j]) * kMetres;
    EXPECT_NEAR(d.norm(), std::sqrt(2.0) * 0.03, 1e-6) << mine.skeleton.joints[j].name;
  }
  const double h = bvh.reference.height * kMetres;
  std::printf("[gltf] leaf feet and head: the rig %.3f m high with the mesh's ends, %.3f without, its BVH rig %.3f\n",
              mine.reference.height, plain.reference.height, h);
  EXPECT_NEAR(mine.reference.height, h, 0.01 * h);
  EXPECT_LT(plain.reference.height, 0.97 * h);
  const Model model = load_model(cli_dir() / "model.json");
  auto stride = [&](const Rig& rig) {
    PaceResult got;
    generate_walk(model, rig, WalkOptions{}, Pace{}, &got);
    return got.stride;
  };
  const double s_mine = stride(mine), s_plain = stride(plain), s_bvh = stride(bvh);
  std::printf("[gltf] stride: %.3f body heights with the mesh's ends, %.3f without, the BVH rig's %.3f\n", s_mine, s_plain, s_bvh);
  EXPECT_NEAR(s_mine, s_bvh, 0.03 * s_bvh);
}

// The soles on the floor as the character walks: generate stands the toe joints the mesh's
// 4 cm of sole above the floor (`floor:` on stdout, sole_depth in the JSON), so that in every
// frame where a foot's lowest joint stands on its ground, the mesh's lowest point (each joint's
// lowest rest vertex moved with it) touches y = 0, and no frame puts it more than 2 cm through
// (a toe box's front corner as the foot pitches at toe-off); before, those joints stood on the
// floor and the soles 4 cm below it. (A 1.67 m character: the synth rig's centimetres.)
TEST(GltfCli, ASkinnedCharactersSolesStandOnTheFloorAsItWalks) {
  const fs::path& d = cli_dir();
  const BvhFile& b = synth_rig();
  Character soled = make_character(b.skeleton, nullptr, 0.01, 5, -1, "mixamorig:", 0.04);
  add_end_sites_at_leaves(soled, b.skeleton);  // the toes end at the joints: the soles are below them
  write_file_atomic(d / "soled.glb", soled.glb());
  const Ran r = anyrig_cli(generate_args(d / "soled.glb", d / "soled_walk.glb", "--cycles 2 --json " + (d / "s.json").string()), d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("floor: the lowest foot joints stand 0.04 rig units"), std::string::npos) << r.out;
  const json g = json::parse(read_file(d / "s.json"));
  EXPECT_EQ(g["sole_from"], "mesh");
  EXPECT_NEAR(g["sole_depth"].get<double>(), 0.04, 1e-5);
  // `info` says it of the rig too, before any walk
  const Ran info = anyrig_cli("info " + (d / "soled.glb").string() + " --json " + (d / "si.json").string(), d);
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("floor         the lowest foot joints stand 0.04 above it (the mesh's soles)"), std::string::npos)
      << info.out;
  EXPECT_NEAR(json::parse(read_file(d / "si.json"))["sole_depth"].get<double>(), 0.04, 1e-5);
  const GltfRig walk = read_gltf(d / "soled_walk.glb");
  const Skeleton& sk = walk.file.skeleton;
  const Rig rig = make_rig(sk, nullptr, "walk", ReferenceMode::canonical, nullptr, &walk.mesh);
  const Pose rest = forward_kinematics(sk, nullptr);
  int standing = 0, touching = 0;
  double deepest = 1e300;
  Pose p;
  for (int f = 0; f < walk.file.motion.frames; ++f) {
    forward_kinematics(sk, walk.file.motion.frame(f), p);
    double mesh = 1e300, foot = 1e300;
    for (int j = 0; j < sk.size(); ++j)  // the rest-baked skeleton: a joint's world rotation is its turn from rest
      if (!std::isnan(walk.mesh.lows[j].y()))
        mesh = std::min(mesh, (p.position[j] + p.rotation[j] * (walk.mesh.lows[j] - rest.position[j])).y());
    for (int tip : rig.layout.leg_tips) foot = std::min({foot, p.position[tip].y(), p.position[sk.joints[tip].parent].y()});
    deepest = std::min(deepest, mesh);
    if (std::abs(foot - 0.04) < 1e-6) ++standing, touching += std::abs(mesh) < 0.01;
  }
  std::printf("[gltf] a foot joint on its ground in %d of %d frames, the mesh on the floor in %d of them, deepest %.2f cm\n",
              standing, walk.file.motion.frames, touching, deepest * 100);
  EXPECT_GT(standing, walk.file.motion.frames / 3);
  EXPECT_EQ(touching, standing);
  EXPECT_GT(deepest, -0.02);
}

TEST(GltfCli, FpsSetsTheWrittenRateAndOnlyTheRatesGamesUse) {
  const fs::path& d = cli_dir();
  const BvhFile& b = synth_rig();
  write_bvh(d / "rig.bvh", b.skeleton, b.motion);
  ASSERT_EQ(anyrig_cli(generate_args(d / "rig.bvh", d / "w30.glb", "--json " + (d / "a.json").string()), d).code, 0);
  ASSERT_EQ(anyrig_cli(generate_args(d / "rig.bvh", d / "w24.glb", "--fps 24 --json " + (d / "b.json").string()), d).code, 0);
  const GltfRig w30 = read_gltf(d / "w30.glb"), w24 = read_gltf(d / "w24.glb");
  EXPECT_EQ(w24.file.motion.fps(), 24);
  EXPECT_EQ(json::parse(read_file(d / "b.json"))["fps"], 24);
  const double t30 = (w30.file.motion.frames - 1) / 30.0, t24 = (w24.file.motion.frames - 1) / 24.0;
  EXPECT_NEAR(t24, t30, 1.5 / 24) << "a cycle lasts as long at any rate";
  const Ran bad = anyrig_cli(generate_args(d / "rig.bvh", d / "w25.glb", "--fps 25"), d);
  EXPECT_EQ(bad.code, 2);
  EXPECT_FALSE(fs::exists(d / "w25.glb"));
}

TEST(GltfCli, AFolderOfRigsGivesAWalkEachAndReportsTheOneThatFails) {
  const fs::path& d = cli_dir();
  const fs::path rigs = d / "rigs", out = d / "walks";
  fs::create_directories(rigs);
  const BvhFile& b = synth_rig();
  write_bvh(rigs / "a.bvh", b.skeleton, b.motion);
  write_file_atomic(rigs / "b.glb", make_character(b.skeleton, nullptr, kMetres, 4).glb());
  write_file_atomic(rigs / "c.glb", "glTF but not really");
  const Ran r = anyrig_cli("generate --backend cpu --model " + (d / "model.json").string() + " --rig " + rigs.string() +
                               " --out-dir " + out.string() + " --json " + (d / "f.json").string(),
                           d);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(fs::exists(out / "a_walk.bvh"));
  EXPECT_TRUE(fs::exists(out / "b_walk.glb"));
  EXPECT_FALSE(fs::exists(out / "c_walk.glb"));
  std::istringstream lines(r.err);
  int errors = 0;
  for (std::string line; std::getline(lines, line);)
    if (line.find("c.glb") != std::string::npos) ++errors;
  EXPECT_EQ(errors, 1) << r.err;
  const json f = json::parse(read_file(d / "f.json"));
  ASSERT_EQ(f["rigs"].size(), 3u);
  EXPECT_TRUE(f["rigs"][2].contains("error"));
  EXPECT_EQ(anyrig_cli("generate --model x --rig " + rigs.string() + " -o y.bvh", d).code, 2) << "a folder needs --out-dir";
}

TEST(GltfCli, GltfClipsWithAnimationsTrainBesideBvhFiles) {
  const fs::path& d = cli_dir();
  const fs::path data = d / "mixed";
  fs::create_directories(data);
  for (int i = 0; i < 3; ++i) {
    const BvhFile c = synth_clip(8, i, 4.0).bvh;
    if (i == 0) write_file_atomic(data / "clip0.glb", make_character(c.skeleton, &c.motion, kMetres, 1).glb());
    else write_bvh(data / ("clip" + std::to_string(i) + ".bvh"), c.skeleton, c.motion);
  }
  const Ran r = anyrig_cli("train --backend cpu --ridge 0.01 --data " + data.string() + " -o " + (d / "mixed.json").string(), d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("reading 3 BVH and glTF"), std::string::npos) << r.err;
  // The glTF clip alone: its animation has walking cycles to train on.
  const Ran one = anyrig_cli("train --backend cpu --ridge 0.01 --data " + (data / "clip0.glb").string() + " -o " +
                                 (d / "one.json").string(),
                             d);
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(one.out.find("walk: 0 gait cycles"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("gait cycles"), std::string::npos) << one.out;
}
