// A skinned glTF character made from a BVH rig, for the tests (not part of the library): every
// joint a node with its own rest rotation (drawn at random, as exporters leave bone rolls), an
// "Armature" node above the root that turns Z-up to Y-up and scales centimetres to metres (as
// FBX conversions write it), a box per bone skinned to the bone's two joints, and optionally an
// animation (the rig's own motion, keyed at its frames). The world rest pose is the rig's rest
// pose times `metres`; the test computes node transforms itself, independently of the reader.
#pragma once
#include <Eigen/Geometry>
#include <cstring>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/fileio.hpp"
#include "rig/kinematics.hpp"

namespace anyrig::testing {

struct Character {
  nlohmann::json doc;
  std::string bin;                 ///< the one buffer
  std::vector<Eigen::Matrix4d> world;  ///< each joint's world rest transform, as built
  std::vector<int> joint_nodes;    ///< the node of each joint of the source skeleton

  /// The file: GLB bytes, or .gltf JSON with the buffer as a data URI.
  /// (The world rest pose puts the rig's rest pose times `metres` at `origin`.)
  std::string glb() const;
  std::string gltf() const;
};

inline void put_floats(std::string& bin, const std::vector<double>& v) {
  for (double x : v) {
    const float f = static_cast<float>(x);
    char b[4];
    std::memcpy(b, &f, 4);
    bin.append(b, 4);
  }
}

/// Adds an accessor of `values` (floats) to the character's buffer.
inline int add_accessor(Character& c, const std::vector<double>& values, const char* type, int count,
                        nlohmann::json extra = nlohmann::json::object(), int component = 5126) {
  while (c.bin.size() % 4) c.bin += '\0';
  const std::size_t at = c.bin.size();
  if (component == 5126) {
    put_floats(c.bin, values);
  } else {  // 5123: unsigned short
    for (double x : values) {
      const auto u = static_cast<std::uint16_t>(x);
      char b[2];
      std::memcpy(b, &u, 2);
      c.bin.append(b, 2);
    }
  }
  c.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", c.bin.size() - at}});
  nlohmann::json a = {{"bufferView", c.doc["bufferViews"].size() - 1}, {"componentType", component},
                      {"count", count}, {"type", type}};
  a.update(extra);
  c.doc["accessors"].push_back(a);
  return static_cast<int>(c.doc["accessors"].size()) - 1;
}

inline Eigen::Matrix4d trs(const Vec3& t, const Quat& r, double s) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = r.toRotationMatrix() * s;
  m.block<3, 1>(0, 3) = t;
  return m;
}

// A box around each bone (its near half on the parent joint, its far half on the child), the skin
// and a material with an extension, added to the character. `sole` (metres, 0: none): the
// corners at the lowest joints (within 2% of the body's height of the lowest: the toes) and at
// their parents (the ankles) reach down to one plane that far below the lowest joint, a flat
// sole under each foot from the heel to the toes. `tails`: a box from each leaf joint to its
// End Site too, moved by the leaf alone (Blender's box per bone, head to tail: the mesh reaches
// where the bone ends, which glTF cannot say).
inline void add_skinned_boxes(Character& c, const Skeleton& sk, const Pose& rest, double metres, const Vec3& origin,
                              double sole = 0.0, bool tails = false) {
  std::vector<double> pos, joints, weights, ibm;
  std::vector<double> index;
  double lowest = 1e300, highest = -1e300;
  for (const Vec3& x : rest.position) lowest = std::min(lowest, x.y()), highest = std::max(highest, x.y());
  std::vector<bool> foot(sk.size(), false);
  for (int j = 0; j < sk.size() && sole > 0; ++j)
    if (rest.position[j].y() <= lowest + 0.02 * (highest - lowest)) {
      foot[j] = true;
      if (sk.joints[j].parent >= 0) foot[sk.joints[j].parent] = true;
    }
  auto drop = [&](int j) { return foot[j] ? (rest.position[j].y() - lowest) * metres + sole : 0.0; };
  for (int j = 0; j < sk.size(); ++j) {
    const int p = sk.joints[j].parent;
    if (p < 0) continue;
    const Vec3 a = rest.position[p] * metres + origin, b = rest.position[j] * metres + origin;
    const double r = 0.03;
    const int base = static_cast<int>(pos.size() / 3);
    for (int k = 0; k < 8; ++k) {
      const Vec3 v = (k & 4 ? b : a) + Vec3(k & 1 ? r : -r, -drop(k & 4 ? j : p), k & 2 ? r : -r);
      pos.insert(pos.end(), {v.x(), v.y(), v.z()});
      joints.insert(joints.end(), {static_cast<double>(k & 4 ? j : p), 0, 0, 0});
      weights.insert(weights.end(), {1, 0, 0, 0});
    }
    for (int f : {0, 1, 5, 0, 5, 4, 2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5}) index.push_back(base + f);
  }
  for (int j = 0; j < sk.size() && tails; ++j) {
    if (!sk.joints[j].children.empty() || !sk.joints[j].has_end_site) continue;
    const Vec3 a = rest.position[j] * metres + origin, b = rest.end_site[j] * metres + origin;
    const double r = 0.03;
    const int base = static_cast<int>(pos.size() / 3);
    for (int k = 0; k < 8; ++k) {
      const Vec3 v = (k & 4 ? b : a) + Vec3(k & 1 ? r : -r, 0, k & 2 ? r : -r);
      pos.insert(pos.end(), {v.x(), v.y(), v.z()});
      joints.insert(joints.end(), {static_cast<double>(j), 0, 0, 0});
      weights.insert(weights.end(), {1, 0, 0, 0});
    }
    for (int f : {0, 1, 5, 0, 5, 4, 2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5}) index.push_back(base + f);
  }
  for (int j = 0; j < sk.size(); ++j) {
    const Eigen::Matrix4d inv = c.world[j].inverse();
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row) ibm.push_back(inv(row, col));
  }
  Vec3 lo = Vec3::Constant(1e30), hi = Vec3::Constant(-1e30);
  for (std::size_t i = 0; i < pos.size(); i += 3)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], pos[i + a]), hi[a] = std::max(hi[a], pos[i + a]);
  const int vcount = static_cast<int>(pos.size() / 3);
  const int P = add_accessor(c, pos, "VEC3", vcount, {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}});
  const int J = add_accessor(c, joints, "VEC4", vcount, nlohmann::json::object(), 5123);
  const int Wt = add_accessor(c, weights, "VEC4", vcount);
  const int I = add_accessor(c, index, "SCALAR", static_cast<int>(index.size()), nlohmann::json::object(), 5123);
  const int B = add_accessor(c, ibm, "MAT4", sk.size());
  nlohmann::json primitive = {{"indices", I}, {"material", 0}};
  primitive["attributes"] = {{"POSITION", P}, {"JOINTS_0", J}, {"WEIGHTS_0", Wt}};
  nlohmann::json mesh = {{"name", "Body"}};
  mesh["primitives"] = nlohmann::json::array({primitive});
  c.doc["meshes"] = nlohmann::json::array({mesh});
  nlohmann::json material = {{"name", "skin"}};
  material["pbrMetallicRoughness"]["baseColorFactor"] = {0.8, 0.6, 0.5, 1.0};
  material["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = 1.0;
  c.doc["materials"] = nlohmann::json::array({material});
  c.doc["extensionsUsed"] = {"KHR_materials_emissive_strength"};
  nlohmann::json skin_joints = nlohmann::json::array();
  for (int n : c.joint_nodes) skin_joints.push_back(n);
  c.doc["skins"] = nlohmann::json::array(
      {nlohmann::json{{"name", "Armature"}, {"joints", skin_joints}, {"inverseBindMatrices", B}, {"skeleton", 2}}});
}

// The motion as an animation "mocap": every joint's rotation (r = Wq^-1 L W, docs/GLTF.md), the
// root's translation in the armature's space.
inline void add_mocap(Character& c, const Skeleton& sk, const Motion* motion, double metres, const Quat& up, double cm,
                      const std::vector<Quat>& W) {
  std::vector<double> times, tr;
  Pose pose;
  std::vector<std::vector<double>> per(sk.size());
  for (int f = 0; f < motion->frames; ++f) {
    times.push_back(f * motion->frame_time);
    forward_kinematics(sk, motion->frame(f), pose);
    for (int j = 0; j < sk.size(); ++j) {
      const int p = sk.joints[j].parent;
      const Quat Wp = p < 0 ? up : W[p];
      const Quat r = Wp.conjugate() * Quat(pose.local[j]) * W[j];  // docs/GLTF.md: r = Wq^-1 L W
      per[j].insert(per[j].end(), {r.x(), r.y(), r.z(), r.w()});
    }
    const Vec3 t = up.conjugate() * (pose.position[0] * metres) * cm;
    tr.insert(tr.end(), {t.x(), t.y(), t.z()});
  }
  const int n = motion->frames;
  const int T = add_accessor(c, times, "SCALAR", n, {{"min", {times.front()}}, {"max", {times.back()}}});
  nlohmann::json samplers = nlohmann::json::array(), channels = nlohmann::json::array();
  for (int j = 0; j < sk.size(); ++j) {
    samplers.push_back({{"input", T}, {"output", add_accessor(c, per[j], "VEC4", n)}, {"interpolation", "LINEAR"}});
    channels.push_back({{"sampler", j}, {"target", {{"node", j + 2}, {"path", "rotation"}}}});
  }
  samplers.push_back({{"input", T}, {"output", add_accessor(c, tr, "VEC3", n)}, {"interpolation", "LINEAR"}});
  channels.push_back({{"sampler", sk.size()}, {"target", {{"node", 2}, {"path", "translation"}}}});
  c.doc["animations"] =
      nlohmann::json::array({nlohmann::json{{"name", "mocap"}, {"samplers", samplers}, {"channels", channels}}});
}

/// The character of `sk` (and, where `motion` has frames, its animation). `roll` draws the
/// rest rotations (0: none); `scaled_joint` >= 0 gets a uniform rest scale of 2 on its node
/// (its children's translations halved to keep the pose). `sole`, `tails`: add_skinned_boxes'.
inline Character make_character(const Skeleton& sk, const Motion* motion, double metres, unsigned roll,
                                int scaled_joint = -1, const std::string& prefix = "mixamorig:", double sole = 0.0,
                                bool tails = false) {
  Character c;
  c.doc = {{"scene", 0}, {"nodes", nlohmann::json::array()}, {"bufferViews", nlohmann::json::array()},
           {"accessors", nlohmann::json::array()}};
  c.doc["asset"]["version"] = "2.0";
  c.doc["scenes"] = nlohmann::json::array({nlohmann::json{{"nodes", {0, 1}}}});
  std::mt19937 rng(roll);
  std::normal_distribution<double> g(0, 1);
  const Quat up(Eigen::AngleAxisd(-M_PI / 2, Vec3::UnitX()));  // the armature's turn: its Z-up to Y-up
  const double cm = 100;                                      // the joints' units: centimetres
  const Vec3 origin(0.5, 0, -0.25);                            // where the armature stands
  c.doc["nodes"].push_back({{"name", "Armature"}, {"children", {2}}, {"rotation", {up.x(), up.y(), up.z(), up.w()}},
                            {"scale", {1 / cm, 1 / cm, 1 / cm}}, {"translation", {origin.x(), origin.y(), origin.z()}}});
  c.doc["nodes"].push_back({{"name", "Body"}, {"mesh", 0}, {"skin", 0}});
  const Pose rest = forward_kinematics(sk, nullptr);
  std::vector<Quat> W(sk.size());    // world rest rotations
  std::vector<double> S(sk.size());  // world scales
  for (int j = 0; j < sk.size(); ++j) {
    const int p = sk.joints[j].parent;
    W[j] = roll ? Quat(g(rng), g(rng), g(rng), g(rng)).normalized() : up;
    const Quat Wp = p < 0 ? up : W[p];
    const double sp = p < 0 ? 1 / cm : S[p], own = j == scaled_joint ? 2.0 : 1.0;
    S[j] = sp * own;
    const Vec3 at = rest.position[j] * metres + origin, parent_at = p < 0 ? origin : Vec3(rest.position[p] * metres + origin);
    const Vec3 t = Wp.conjugate() * (at - parent_at) / sp;
    const Quat r = Wp.conjugate() * W[j];
    nlohmann::json node = {{"name", prefix + sk.joints[j].name}, {"translation", {t.x(), t.y(), t.z()}},
                           {"rotation", {r.x(), r.y(), r.z(), r.w()}}};
    if (own != 1.0) node["scale"] = {own, own, own};
    if (!sk.joints[j].children.empty()) {
      node["children"] = nlohmann::json::array();
      for (int ch : sk.joints[j].children) node["children"].push_back(ch + 2);
    }
    c.doc["nodes"].push_back(node);
    c.joint_nodes.push_back(j + 2);
    c.world.push_back(trs(at, W[j], S[j]));
  }
  add_skinned_boxes(c, sk, rest, metres, origin, sole, tails);
  if (motion && motion->frames > 0) add_mocap(c, sk, motion, metres, up, cm, W);
  while (c.bin.size() % 4) c.bin += '\0';
  c.doc["buffers"] = nlohmann::json::array({nlohmann::json{{"byteLength", c.bin.size()}}});
  return c;
}

/// An End Site at each leaf joint itself (anyrig's node extras, as it writes a BVH rig's End
/// Sites): a rig whose file says where its bones end, so make_rig takes no End Site from the
/// mesh (end_sites_from_mesh).
inline void add_end_sites_at_leaves(Character& c, const Skeleton& sk) {
  for (int j = 0; j < sk.size(); ++j)
    if (sk.joints[j].children.empty()) c.doc["nodes"][c.joint_nodes[j]]["extras"]["anyrig_end_site"] = {{"offset", {0, 0, 0}}};
}

inline std::string Character::glb() const {
  std::string text = doc.dump();
  while (text.size() % 4) text += ' ';
  std::string out = "glTF";
  auto u32 = [&](std::uint32_t v) {
    char b[4];
    std::memcpy(b, &v, 4);
    out.append(b, 4);
  };
  u32(2);
  u32(static_cast<std::uint32_t>(28 + text.size() + bin.size()));
  u32(static_cast<std::uint32_t>(text.size()));
  u32(0x4E4F534A);
  out += text;
  u32(static_cast<std::uint32_t>(bin.size()));
  u32(0x004E4942);
  out += bin;
  return out;
}

inline std::string Character::gltf() const {
  nlohmann::json d = doc;
  d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(bin);
  return d.dump();
}

}  // namespace anyrig::testing
