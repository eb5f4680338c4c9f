// Writing a glTF rig back with an animation added (rig/gltf.hpp, docs/GLTF.md). The input's
// JSON is copied as it was and only added to: its buffers become one (the views re-pointed),
// external images are embedded, and the animation's keys go at the end of the buffer.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "core/error.hpp"
#include "core/fileio.hpp"
#include "rig/gltf_asset.hpp"

namespace anyrig {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

void pad(std::string& bin, std::size_t to, char with = '\0') {
  while (bin.size() % to) bin += with;
}

template <class T>
void put(std::string& bin, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  bin.append(b, sizeof(T));
}

// A URI's %XX escapes decoded (glTF URIs are RFC 3986).
std::string uri_decode(const std::string& uri) {
  std::string out;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      out += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

std::string image_mime(const std::string& uri) {
  std::string ext = fs::path(uri).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".webp") return "image/webp";
  if (ext == ".ktx2") return "image/ktx2";
  return "image/png";
}

int add_view(json& doc, std::size_t offset, std::size_t length) {
  if (!doc.contains("bufferViews")) doc["bufferViews"] = json::array();
  doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}});
  return static_cast<int>(doc["bufferViews"].size()) - 1;
}

// The input's buffers as one (each starting on 8 bytes, so every view keeps its alignment),
// its views re-pointed, and its external images embedded as views of it.
std::string merge_buffers(const GltfAsset& asset, json& doc) {
  std::string bin;
  std::vector<std::size_t> base;
  for (const std::string& b : asset.buffers) {
    pad(bin, 8);
    base.push_back(bin.size());
    bin += b;
  }
  auto repoint = [&](json& v) {
    const std::size_t b = v.value("buffer", 0);
    if (b >= base.size()) throw InputError(asset.base_dir.string(), 0, "a buffer view names a buffer out of range");
    v["buffer"] = 0;
    v["byteOffset"] = base[b] + v.value("byteOffset", std::size_t{0});
  };
  if (doc.contains("bufferViews"))
    for (json& v : doc["bufferViews"]) {
      repoint(v);
      if (v.contains("extensions") && v["extensions"].contains("EXT_meshopt_compression"))
        repoint(v["extensions"]["EXT_meshopt_compression"]);
    }
  if (doc.contains("images"))
    for (json& img : doc["images"]) {
      if (!img.contains("uri") || !img["uri"].is_string()) continue;
      const std::string uri = img["uri"];
      if (uri.rfind("data:", 0) == 0) continue;  // a data URI stays as it is
      const std::string bytes = read_file(asset.base_dir / uri_decode(uri));
      pad(bin, 8);
      img["bufferView"] = add_view(doc, bin.size(), bytes.size());
      if (!img.contains("mimeType")) img["mimeType"] = image_mime(uri);
      img.erase("uri");
      bin += bytes;
    }
  return bin;
}

std::string unique_name(const json& doc, const std::string& want) {
  std::set<std::string> taken;
  if (doc.contains("animations"))
    for (const json& a : doc["animations"]) taken.insert(a.value("name", ""));
  std::string name = want;
  for (int i = 1; taken.count(name); ++i) name = want + "_" + std::to_string(i);
  return name;
}

// Keys of one frame: each joint's node rotation (x y z w) and the written translations.
struct Keys {
  std::vector<Quat> rotation;
  std::vector<Vec3> translation;
};

Keys frame_keys(const GltfRig& rig, const Pose& pose, const std::vector<int>& moved) {
  const Skeleton& sk = rig.file.skeleton;
  const Eigen::Matrix4d& P = rig.asset->root_parent;
  const Mat3 above = nearest_rotation(P.block<3, 3>(0, 0));
  Keys k;
  for (int j = 0; j < sk.size(); ++j) {
    const int q = sk.joints[j].parent;
    const Mat3 Wq = q < 0 ? above : rig.rest_world[q].toRotationMatrix();
    k.rotation.push_back(Quat(Wq.transpose() * pose.local[j] * rig.rest_world[j].toRotationMatrix()).normalized());
  }
  for (int j : moved) {
    const int q = sk.joints[j].parent;
    if (q < 0) {
      k.translation.push_back((P.inverse() * pose.position[j].homogeneous()).head<3>());
    } else {
      const Mat3 frame = pose.rotation[q] * rig.rest_world[q].toRotationMatrix();
      k.translation.push_back(frame.transpose() * (pose.position[j] - pose.position[q]) / rig.rest_scale[q]);
    }
  }
  return k;
}

// The animation's keys appended to `bin` (one view) and its accessors, samplers and channels
// added to `doc`.
void add_animation(const GltfRig& rig, const Motion& motion, const GltfAnimationOptions& o, json& doc,
                   std::string& bin) {
  const Skeleton& sk = rig.file.skeleton;
  std::vector<int> moved;
  for (int j = 0; j < sk.size(); ++j)
    if (j == o.travel_joint || sk.joints[j].has_position_channels()) moved.push_back(j);
  const int n = sk.size(), frames = motion.frames;
  std::vector<Keys> keys;
  Pose pose;
  for (int f = 0; f < frames; ++f) {
    forward_kinematics(sk, motion.frame(f), pose);
    keys.push_back(frame_keys(rig, pose, moved));
    for (int j = 0; f > 0 && j < n; ++j)  // the same hemisphere as the key before: no flips
      if (keys[f].rotation[j].dot(keys[f - 1].rotation[j]) < 0) keys[f].rotation[j].coeffs() *= -1;
  }
  pad(bin, 8);
  const std::size_t start = bin.size();
  if (!doc.contains("accessors")) doc["accessors"] = json::array();
  const int view = add_view(doc, start, 0);
  auto accessor = [&](const char* type, int count, json extra) {
    json a = {{"bufferView", view}, {"byteOffset", bin.size() - start}, {"componentType", 5126},
              {"count", count}, {"type", type}};
    a.update(extra);
    doc["accessors"].push_back(a);
    return static_cast<int>(doc["accessors"].size()) - 1;
  };
  const double last = (frames - 1) * motion.frame_time;
  const int input = accessor("SCALAR", frames, {{"min", {0.0}}, {"max", {last}}});
  for (int f = 0; f < frames; ++f) put(bin, static_cast<float>(f * motion.frame_time));
  json samplers = json::array(), channels = json::array();
  auto channel = [&](int joint, const char* path, int output) {
    samplers.push_back({{"input", input}, {"output", output}, {"interpolation", "LINEAR"}});
    channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", rig.nodes[joint]}, {"path", path}}}});
  };
  for (int j = 0; j < n; ++j) {
    const int out = accessor("VEC4", frames, json::object());
    for (int f = 0; f < frames; ++f)
      for (double c : {keys[f].rotation[j].x(), keys[f].rotation[j].y(), keys[f].rotation[j].z(), keys[f].rotation[j].w()})
        put(bin, static_cast<float>(c));
    channel(j, "rotation", out);
  }
  for (std::size_t m = 0; m < moved.size(); ++m) {
    const int out = accessor("VEC3", frames, json::object());
    for (int f = 0; f < frames; ++f)
      for (int a = 0; a < 3; ++a) put(bin, static_cast<float>(keys[f].translation[m][a]));
    channel(moved[m], "translation", out);
  }
  doc["bufferViews"][view]["byteLength"] = bin.size() - start;
  if (!doc.contains("animations")) doc["animations"] = json::array();
  const double fps = motion.frame_time > 0 ? 1.0 / motion.frame_time : 0.0;
  doc["animations"].push_back({{"name", unique_name(doc, o.name)}, {"channels", channels}, {"samplers", samplers},
                               {"extras", {{"anyrig", {{"fps", fps}, {"frames", frames}, {"loop", o.loop}}}}}});
}

std::string glb(const json& doc, std::string bin) {
  std::string text = doc.dump();
  pad(text, 4, ' ');
  pad(bin, 4);
  std::string out;
  put<std::uint32_t>(out, 0x46546C67);  // "glTF"
  put<std::uint32_t>(out, 2);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(text.size()));
  put<std::uint32_t>(out, 0x4E4F534A);  // "JSON"
  out += text;
  put<std::uint32_t>(out, static_cast<std::uint32_t>(bin.size()));
  put<std::uint32_t>(out, 0x004E4942);  // "BIN\0"
  out += bin;
  return out;
}

}  // namespace

std::string format_gltf(const GltfRig& rig, const Motion& motion, const GltfAnimationOptions& options, bool binary) {
  if (!rig.asset) throw std::invalid_argument("format_gltf: the rig has no glTF asset");
  if (motion.channels != rig.file.skeleton.channel_count() || motion.frames < 1)
    throw std::invalid_argument("format_gltf: the motion does not fit the rig");
  if (options.travel_joint < 0 || options.travel_joint >= rig.file.skeleton.size())
    throw std::invalid_argument("format_gltf: travel joint out of range");
  json doc = rig.asset->doc;
  std::string bin = merge_buffers(*rig.asset, doc);
  add_animation(rig, motion, options, doc, bin);
  if (binary) {
    doc["buffers"] = json::array({{{"byteLength", bin.size()}}});
    return glb(doc, std::move(bin));
  }
  doc["buffers"] = json::array({{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
  return doc.dump(1) + "\n";  // embedded images stay views of the one buffer, as .gltf allows too
}

namespace {
bool binary_gltf_path(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".glb";
}
}  // namespace

void write_gltf(const fs::path& path, const GltfRig& rig, const Motion& motion, const GltfAnimationOptions& options) {
  write_file_atomic(path, format_gltf(rig, motion, options, binary_gltf_path(path)));
}

void write_gltf(OutputSet& outputs, const fs::path& path, const GltfRig& rig, const Motion& motion,
                const GltfAnimationOptions& options) {
  outputs.stage(path, format_gltf(rig, motion, options, binary_gltf_path(path)));
}

GltfRig gltf_from_skeleton(const Skeleton& skeleton, const std::string& source, double metres_per_unit) {
  auto asset = std::make_shared<GltfAsset>();
  GltfRig rig;
  rig.file.source = source;
  rig.file.skeleton = skeleton;
  rig.file.motion.channels = skeleton.channel_count();
  const double s = metres_per_unit;
  json nodes = json::array();
  const std::string stem = fs::path(source).stem().string();
  nodes.push_back({{"name", stem.empty() ? "armature" : stem}, {"children", {1}}, {"scale", {s, s, s}}});
  std::string bin;
  const Pose rest = forward_kinematics(skeleton, nullptr);
  json joints = json::array();
  for (int j = 0; j < skeleton.size(); ++j) {
    const Joint& jt = skeleton.joints[j];
    json node = {{"name", jt.name}, {"translation", {jt.offset.x(), jt.offset.y(), jt.offset.z()}}};
    if (jt.has_end_site)  // kept for reading back (glTF has no bone tails); importers ignore extras
      node["extras"] = {{"anyrig_end_site", {{"offset", {jt.end_site.x(), jt.end_site.y(), jt.end_site.z()}},
                                             {"name", jt.end_site_name}}}};
    if (!jt.children.empty()) {
      node["children"] = json::array();
      for (int c : jt.children) node["children"].push_back(c + 1);
    }
    nodes.push_back(node);
    joints.push_back(j + 1);
    rig.nodes.push_back(j + 1);
    rig.rest_world.push_back(Quat::Identity());
    rig.rest_scale.push_back(1.0);
    // Inverse bind matrix (column-major): the inverse of the joint's world rest transform.
    Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
    world.block<3, 3>(0, 0) = s * Mat3::Identity();
    world.block<3, 1>(0, 3) = s * rest.position[j];
    const Eigen::Matrix4d inv = world.inverse();
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) put(bin, static_cast<float>(inv(r, c)));
  }
  json& doc = asset->doc;
  doc = {{"asset", {{"version", "2.0"}, {"generator", "anyrig"}}},
         {"scene", 0},
         {"scenes", {{{"nodes", {0}}}}},
         {"nodes", nodes},
         {"buffers", {{{"byteLength", bin.size()}}}},
         {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", bin.size()}}}},
         {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", skeleton.size()}, {"type", "MAT4"}}}},
         {"skins", {{{"name", stem.empty() ? "skeleton" : stem}, {"joints", joints}, {"inverseBindMatrices", 0},
                     {"skeleton", 1}}}}};
  asset->buffers.push_back(bin);
  rig.asset = std::move(asset);
  return rig;
}

double metres_per_unit(double height) {
  if (height >= 1.2 && height <= 2.3) return 1.0;
  if (height >= 120 && height <= 230) return 0.01;
  if (height >= 1200 && height <= 2300) return 0.001;
  if (height >= 47 && height <= 91) return 0.0254;
  if (height >= 21 && height <= 41) return 0.0564;
  return 1.0;
}

int root_motion_joint(const Rig& rig) {
  const int hub = rig.layout.hub;
  if (hub == 0) return 0;
  if (hub > 0 && hub < rig.size() && rig.skeleton.joints[hub].has_position_channels()) return hub;
  return 0;
}

}  // namespace anyrig
