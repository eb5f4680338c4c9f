// Reading a glTF rig (rig/gltf.hpp, docs/GLTF.md): tinygltf parses, this file picks the skin,
// builds the skeleton from the node tree and samples the first animation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <set>

#include "core/error.hpp"
#include "core/fileio.hpp"
#include "rig/bvh.hpp"
#include "rig/gltf_asset.hpp"
#include "rig/gltf_model.hpp"

namespace anyrig {

namespace {

namespace fs = std::filesystem;
using Mat4 = Eigen::Matrix4d;

[[noreturn]] void fail(const std::string& source, const std::string& what) { throw InputError(source, 0, what); }

// tinygltf's messages, several lines, as one.
std::string one_line(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\n' || c == '\r') {
      if (!out.empty() && out.back() != ' ') out += "; ";
    } else {
      out += c;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  return out;
}

bool finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

std::string node_label(const tinygltf::Model& m, int n) {
  return "node " + std::to_string(n) + (m.nodes[n].name.empty() ? "" : " '" + m.nodes[n].name + "'");
}

// A node's own transform at rest (its matrix, or T * R * S).
Mat4 rest_local(const tinygltf::Model& m, int n, const std::string& source) {
  const tinygltf::Node& node = m.nodes[n];
  if (!finite(node.matrix) || !finite(node.translation) || !finite(node.rotation) || !finite(node.scale))
    fail(source, node_label(m, n) + " has a transform that is not a finite number");
  Mat4 M = Mat4::Identity();
  if (node.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) M(r, c) = node.matrix[4 * c + r];
    if (M.row(3).transpose().cwiseAbs().isApprox(Eigen::Vector4d(0, 0, 0, 1), 1e-9) == false)
      fail(source, node_label(m, n) + " has a matrix that is not affine");
    return M;
  }
  if (node.translation.size() == 3) M.block<3, 1>(0, 3) = Vec3(node.translation[0], node.translation[1], node.translation[2]);
  Mat3 R = Mat3::Identity();
  if (node.rotation.size() == 4) {
    Quat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    if (q.norm() < 1e-9) fail(source, node_label(m, n) + " has a zero rotation quaternion");
    R = q.normalized().toRotationMatrix();
  }
  Vec3 s = Vec3::Ones();
  if (node.scale.size() == 3) s = Vec3(node.scale[0], node.scale[1], node.scale[2]);
  M.block<3, 3>(0, 0) = R * s.asDiagonal();
  return M;
}

// Each node's parent (-1 at a scene root); refuses a child out of range, a node with two
// parents and a cycle.
std::vector<int> node_parents(const tinygltf::Model& m, const std::string& source) {
  const int n = static_cast<int>(m.nodes.size());
  std::vector<int> parent(n, -1);
  for (int i = 0; i < n; ++i)
    for (int c : m.nodes[i].children) {
      if (c < 0 || c >= n) fail(source, node_label(m, i) + " has a child " + std::to_string(c) + " out of range");
      if (parent[c] >= 0 || c == i) fail(source, node_label(m, c) + " has two parents (the nodes must form trees)");
      parent[c] = i;
    }
  for (int i = 0; i < n; ++i) {
    int steps = 0;
    for (int p = parent[i]; p >= 0; p = parent[p])
      if (++steps > n) fail(source, node_label(m, i) + " is in a cycle of nodes");
  }
  return parent;
}

// The skin with the most joints (the lowest index among equals).
int pick_skin(const tinygltf::Model& m, const std::string& source) {
  if (m.skins.empty()) fail(source, "no skin: a glTF rig needs a skinned character (a skin with its joints)");
  int best = 0;
  for (int i = 1; i < static_cast<int>(m.skins.size()); ++i)
    if (m.skins[i].joints.size() > m.skins[best].joints.size()) best = i;
  if (m.skins[best].joints.empty()) fail(source, "skin " + std::to_string(best) + " has no joints");
  for (int j : m.skins[best].joints)
    if (j < 0 || j >= static_cast<int>(m.nodes.size()))
      fail(source, "skin " + std::to_string(best) + " names joint node " + std::to_string(j) + ", out of range");
  return best;
}

int depth_of(const std::vector<int>& parent, int n) {
  int d = 0;
  for (int p = parent[n]; p >= 0; p = parent[p]) ++d;
  return d;
}

// The skeleton's nodes in depth-first order: the skin's joints, their lowest common ancestor
// and every node on the way up to it.
std::vector<int> skeleton_nodes(const tinygltf::Model& m, const std::vector<int>& parent, int skin,
                                const std::string& source) {
  const std::vector<int>& joints = m.skins[skin].joints;
  int top = joints[0];
  for (int j : joints) {
    int a = top, b = j;
    int da = depth_of(parent, a), db = depth_of(parent, b);
    for (; da > db; --da) a = parent[a];
    for (; db > da; --db) b = parent[b];
    while (a != b && a >= 0) a = parent[a], b = parent[b];
    if (a < 0) fail(source, "the joints of skin " + std::to_string(skin) + " are in separate node trees");
    top = a;
  }
  std::set<int> keep(joints.begin(), joints.end());
  for (int j : joints)
    for (int p = j; p != top; p = parent[p]) keep.insert(p);
  keep.insert(top);
  std::vector<int> order, stack{top};
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    order.push_back(n);
    const auto& ch = m.nodes[n].children;
    for (auto it = ch.rbegin(); it != ch.rend(); ++it)
      if (keep.count(*it)) stack.push_back(*it);
  }
  return order;
}

// Joint names: the node's, "node_N" where it has none, "_N" added to a repeated one.
std::vector<std::string> joint_names(const tinygltf::Model& m, const std::vector<int>& nodes) {
  std::map<std::string, int> seen;
  for (int n : nodes) ++seen[m.nodes[n].name];
  std::vector<std::string> names;
  for (int n : nodes) {
    const std::string& name = m.nodes[n].name;
    if (name.empty()) names.push_back("node_" + std::to_string(n));
    else if (seen[name] > 1) names.push_back(name + "_" + std::to_string(n));
    else names.push_back(name);
  }
  return names;
}

// A rotation and its uniform scale from a linear map; false where the map is not a rotation
// times a uniform scale (mirrored, or scaled differently along its axes).
bool similarity(const Mat3& L, Mat3& R, double& s) {
  const double det = L.determinant();
  if (!(det > 0)) return false;
  s = std::cbrt(det);
  R = nearest_rotation(L);
  return (L / s - R).cwiseAbs().maxCoeff() < 1e-4;
}

}  // namespace

Mat4 gltf_rest_local(const tinygltf::Model& m, int n, const std::string& source) { return rest_local(m, n, source); }

namespace {

// The End Site anyrig writes into a leaf joint's extras (gltf_from_skeleton), in world space.
void end_site_of(const nlohmann::ordered_json& doc, int n, const Mat4& world, Joint& jt) {
  const auto& nodes = doc.find("nodes");
  if (nodes == doc.end() || !nodes->is_array() || n >= static_cast<int>(nodes->size())) return;
  const nlohmann::ordered_json& node = (*nodes)[n];
  if (!node.contains("extras") || !node["extras"].is_object() || !node["extras"].contains("anyrig_end_site")) return;
  const nlohmann::ordered_json& e = node["extras"]["anyrig_end_site"];
  if (!e.is_object() || !e.contains("offset") || !e["offset"].is_array() || e["offset"].size() != 3) return;
  Vec3 local;
  for (int a = 0; a < 3; ++a) {
    if (!e["offset"][a].is_number()) return;
    local[a] = e["offset"][a].get<double>();
  }
  jt.end_site = world.block<3, 3>(0, 0) * local;
  jt.has_end_site = jt.end_site.allFinite();
  if (e.contains("name") && e["name"].is_string()) jt.end_site_name = e["name"].get<std::string>();
}

// The rest pose: world transforms, the skeleton's offsets, each joint's world rotation. Returns
// the world rest transform of every skeleton node.
std::map<int, Mat4> build_skeleton(const tinygltf::Model& m, const std::vector<int>& parent, GltfRig& rig, GltfAsset& asset) {
  const std::string& source = rig.file.source;
  const std::vector<int>& nodes = rig.nodes;
  std::map<int, Mat4> world;
  std::vector<int> chain;  // the root's ancestors, top down
  for (int p = parent[nodes[0]]; p >= 0; p = parent[p]) chain.insert(chain.begin(), p);
  Mat4 above = Mat4::Identity();
  for (int p : chain) above = above * rest_local(m, p, source);
  asset.root_parent = above;
  const std::vector<std::string> names = joint_names(m, nodes);
  std::map<int, int> joint_of;
  Skeleton& sk = rig.file.skeleton;
  for (std::size_t j = 0; j < nodes.size(); ++j) {
    const int n = nodes[j];
    joint_of[n] = static_cast<int>(j);
    const int pj = j == 0 ? -1 : joint_of.at(parent[n]);
    const Mat4& up = pj < 0 ? above : world.at(parent[n]);
    world[n] = up * rest_local(m, n, source);
    Mat3 R;
    double s;
    if (!similarity(world[n].block<3, 3>(0, 0), R, s)) {
      const bool leaf = std::none_of(m.nodes[n].children.begin(), m.nodes[n].children.end(),
                                     [&](int c) { return std::find(nodes.begin(), nodes.end(), c) != nodes.end(); });
      if (!leaf || !(world[n].block<3, 3>(0, 0).determinant() > 0))
        fail(source, node_label(m, n) + ": its rest scale is not uniform (or mirrors); anyrig keeps rest rotations "
                     "and uniform scales on the nodes above a joint");
    }
    if (pj < 0) {
      Mat3 Rp;
      double sp;
      if (!similarity(above.block<3, 3>(0, 0), Rp, sp))
        fail(source, "the nodes above joint " + node_label(m, n) + " scale unevenly or mirror");
    }
    rig.rest_world.push_back(Quat(nearest_rotation(world[n].block<3, 3>(0, 0))));
    rig.rest_scale.push_back(std::cbrt(world[n].block<3, 3>(0, 0).determinant()));
    Joint jt;
    jt.name = names[j];
    jt.parent = pj;
    const Vec3 at = world[n].block<3, 1>(0, 3);
    jt.offset = pj < 0 ? at : Vec3(at - world.at(parent[n]).block<3, 1>(0, 3));
    if (!jt.offset.allFinite()) fail(source, node_label(m, n) + ": its rest position is not a finite number");
    end_site_of(asset.doc, n, world[n], jt);
    using C = ChannelType;
    if (pj < 0) jt.channels = {C::Xposition, C::Yposition, C::Zposition};
    jt.channels.insert(jt.channels.end(), {C::Zrotation, C::Yrotation, C::Xrotation});
    jt.first_channel = sk.channel_count();
    if (pj >= 0) sk.joints[pj].children.push_back(static_cast<int>(j));
    sk.joints.push_back(std::move(jt));
  }
  return world;
}

// A skin joint index as read (a float accessor may hold any number), for a message.
std::string joint_number(double k) {
  char text[32];
  std::snprintf(text, sizeof text, "%.15g", k);
  return text;
}

// GltfRig::mesh: the character's skinned meshes posed at rest (each vertex by its joints'
// world rest transforms times their inverse bind matrices, the glTF skinning formula), and for
// each joint of the skeleton the lowest of the vertices it moves most and the one farthest from
// the joint's rest place (`rest_at`, the skeleton's rest positions). Every mesh node with a
// skin counts, whichever skin (exporters give clothes and shoes skins of their own over the same
// joints); a vertex moved most by a node outside the skeleton counts for none. Primitives with a
// sparse or missing POSITION, JOINTS_0 or WEIGHTS_0 are left out (morph targets not applied).
MeshPoints mesh_points(const tinygltf::Model& m, const std::vector<int>& parent, const GltfRig& rig,
                       std::map<int, Mat4> world, const std::vector<Vec3>& rest_at) {
  const std::string& source = rig.file.source;
  std::map<int, int> joint_of;
  for (std::size_t j = 0; j < rig.nodes.size(); ++j) joint_of[rig.nodes[j]] = static_cast<int>(j);
  // any node's world rest transform (the skeleton's are known; the node tree has no cycle),
  // up the tree to a known one and back down, without recursion
  auto world_of = [&](int n) -> Mat4 {
    std::vector<int> down;
    for (int a = n; a >= 0 && !world.count(a); a = parent[a]) down.push_back(a);
    const int top = down.empty() ? n : parent[down.back()];
    Mat4 w = down.empty() || top >= 0 ? world.at(down.empty() ? n : top) : Mat4::Identity();
    for (auto it = down.rbegin(); it != down.rend(); ++it) world[*it] = w = w * rest_local(m, *it, source);
    return w;
  };
  std::map<int, std::vector<Mat4>> posed;  // skin: each skin joint's world rest times its inverse bind
  auto skin_pose = [&](int s) -> const std::vector<Mat4>& {
    auto it = posed.find(s);
    if (it != posed.end()) return it->second;
    const tinygltf::Skin& sk = m.skins[s];
    const std::string what = "skin " + std::to_string(s);
    std::vector<double> ibm;
    if (sk.inverseBindMatrices >= 0) {
      ibm = gltf_accessor(m, sk.inverseBindMatrices, 16, source, what + " inverse bind matrices");
      if (ibm.size() < 16 * sk.joints.size()) fail(source, what + ": fewer inverse bind matrices than joints");
    }
    std::vector<Mat4> pose;
    for (std::size_t k = 0; k < sk.joints.size(); ++k) {
      const int n = sk.joints[k];
      if (n < 0 || n >= static_cast<int>(m.nodes.size()))
        fail(source, what + " names joint node " + std::to_string(n) + ", out of range");
      pose.push_back(world_of(n) * (ibm.empty() ? Mat4::Identity() : Mat4(Eigen::Map<const Mat4>(ibm.data() + 16 * k))));
    }
    return posed[s] = std::move(pose);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  MeshPoints out{std::vector<Vec3>(rig.nodes.size(), Vec3::Constant(nan)),
                 std::vector<Vec3>(rig.nodes.size(), Vec3::Constant(nan))};
  std::vector<double> farthest(rig.nodes.size(), -1.0);
  auto attribute = [](const tinygltf::Primitive& p, const char* name) {
    const auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
  };
  auto dense = [&](int a) { return a >= 0 && a < static_cast<int>(m.accessors.size()) && !m.accessors[a].sparse.isSparse; };
  for (std::size_t n = 0; n < m.nodes.size(); ++n) {
    const tinygltf::Node& node = m.nodes[n];
    if (node.skin < 0 || node.skin >= static_cast<int>(m.skins.size()) || node.mesh < 0 ||
        node.mesh >= static_cast<int>(m.meshes.size()))
      continue;
    const std::vector<Mat4>& pose = skin_pose(node.skin);
    const std::vector<int>& skin_joints = m.skins[node.skin].joints;
    const std::size_t K = pose.size();
    for (const tinygltf::Primitive& prim : m.meshes[node.mesh].primitives) {
      const int P = attribute(prim, "POSITION"), J = attribute(prim, "JOINTS_0"), W = attribute(prim, "WEIGHTS_0");
      if (!dense(P) || !dense(J) || !dense(W)) continue;
      const std::string what = "mesh " + std::to_string(node.mesh);
      const std::vector<double> pos = gltf_accessor(m, P, 3, source, what + " POSITION", true);
      const std::vector<double> js = gltf_accessor(m, J, 4, source, what + " JOINTS_0", true);
      const std::vector<double> ws = gltf_accessor(m, W, 4, source, what + " WEIGHTS_0");
      const std::size_t count = pos.size() / 3;
      if (js.size() != 4 * count || ws.size() != 4 * count)
        fail(source, what + ": JOINTS_0 and WEIGHTS_0 do not have one element per vertex");
      for (std::size_t v = 0; v < count; ++v) {
        const Eigen::Vector4d x(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2], 1.0);
        Eigen::Vector4d at = Eigen::Vector4d::Zero();
        double sum = 0, most = 0;
        int main = -1;
        for (int i = 0; i < 4; ++i) {
          const double w = ws[4 * v + i];
          if (!(w > 0)) continue;
          const double k = js[4 * v + i];
          if (k < 0 || k >= static_cast<double>(K))
            fail(source, what + ": vertex " + std::to_string(v) + " names skin joint " + joint_number(k) + ", out of range");
          at += w * (pose[static_cast<std::size_t>(k)] * x);
          sum += w;
          if (w > most) most = w, main = static_cast<int>(k);
        }
        if (main < 0) continue;
        const Vec3 p = at.head<3>() / sum;
        const auto j = joint_of.find(skin_joints[static_cast<std::size_t>(main)]);
        if (j == joint_of.end()) continue;
        const auto k = static_cast<std::size_t>(j->second);
        Vec3& l = out.lows[k];
        if (std::isnan(l.y()) || p.y() < l.y()) l = p;
        const double d = (p - rest_at[k]).norm();
        if (d > farthest[k]) farthest[k] = d, out.tips[k] = p;
      }
    }
  }
  return out;
}

}  // namespace

GltfRig parse_gltf(std::string_view bytes, const std::string& source, const fs::path& base_dir) {
  if (bytes.size() > 0xffffffffu) fail(source, "file too large for glTF (over 4 GiB)");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(
      [](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
        return true;  // images are copied through as bytes, never decoded
      },
      nullptr);
  tinygltf::Model m;
  std::string err, warn;
  const bool glb = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const auto size = static_cast<unsigned int>(bytes.size());
  const bool ok = glb ? loader.LoadBinaryFromMemory(&m, &err, &warn, data, size, base_dir.string())
                      : loader.LoadASCIIFromString(&m, &err, &warn, bytes.data(), size, base_dir.string());
  if (!ok) fail(source, "glTF: " + (err.empty() ? std::string("tinygltf refused the file") : one_line(err)));
  auto asset = std::make_shared<GltfAsset>();
  asset->base_dir = base_dir;
  std::string_view json_text = bytes;
  if (glb) {  // the JSON chunk, which tinygltf has checked: header (12 bytes), chunk length, type
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, 4);
    if (bytes.size() < 20 || length > bytes.size() - 20) fail(source, "glTF: the JSON chunk runs past the end of the file");
    json_text = bytes.substr(20, length);
  }
  asset->doc = nlohmann::ordered_json::parse(json_text, nullptr, false);
  if (asset->doc.is_discarded() || !asset->doc.is_object()) fail(source, "glTF: the JSON does not parse");
  for (const tinygltf::Buffer& b : m.buffers) asset->buffers.emplace_back(b.data.begin(), b.data.end());
  GltfRig rig;
  rig.file.source = source;
  const std::vector<int> parent = node_parents(m, source);
  const int skin = pick_skin(m, source);
  rig.nodes = skeleton_nodes(m, parent, skin, source);
  const std::map<int, Mat4> world = build_skeleton(m, parent, rig, *asset);
  rig.mesh = mesh_points(m, parent, rig, world, forward_kinematics(rig.file.skeleton, nullptr).position);
  rig.file.motion.channels = rig.file.skeleton.channel_count();
  if (!m.animations.empty()) {
    rig.file.motion = gltf_sample_animation(m, 0, parent, rig, source);
    rig.animation = m.animations[0].name;
  }
  rig.asset = std::move(asset);
  return rig;
}

GltfRig read_gltf(const fs::path& path) {
  const std::string bytes = read_file(path);
  return parse_gltf(bytes, path.string(), path.parent_path());
}

bool is_gltf_path(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".gltf" || ext == ".glb";
}

BvhFile read_rig_file(const fs::path& path) {
  if (is_gltf_path(path)) return read_gltf(path).file;
  return read_bvh(path);
}

}  // namespace anyrig
