// A glTF animation sampled to frames (rig/gltf_model.hpp): accessors read with every range
// checked, the samplers' LINEAR, STEP and CUBICSPLINE interpolation, and the node tree posed
// per frame and turned into the rest-baked skeleton's channels.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "core/error.hpp"
#include "core/limits.hpp"
#include "rig/gltf_model.hpp"

namespace anyrig {

namespace {

using Mat4 = Eigen::Matrix4d;

[[noreturn]] void fail(const std::string& source, const std::string& what) { throw InputError(source, 0, what); }

double component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const double v = static_cast<double>(*reinterpret_cast<const signed char*>(p));
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    default: return 0;  // refused by the caller
  }
}

// One sampler: key times and values (3 per key for CUBICSPLINE: in-tangent, value, out-tangent).
struct Track {
  std::vector<double> times;
  std::vector<double> values;
  int width = 3;  ///< components: 3 (translation, scale) or 4 (rotation, x y z w)
  enum class Mode { linear, step, cubic } mode = Mode::linear;

  Eigen::Vector4d key(int k, int part) const {  // part: 0 in-tangent, 1 value, 2 out-tangent
    const int stride = mode == Mode::cubic ? 3 : 1, at = (k * stride + (mode == Mode::cubic ? part : 0)) * width;
    Eigen::Vector4d v = Eigen::Vector4d::Zero();
    for (int c = 0; c < width; ++c) v[c] = values[at + c];
    return v;
  }

  Eigen::Vector4d at(double t) const {
    const int n = static_cast<int>(times.size());
    if (n == 1 || t <= times.front()) return key(0, 1);
    if (t >= times.back()) return key(n - 1, 1);
    const int k = static_cast<int>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
    const double dt = times[k + 1] - times[k], u = dt > 0 ? (t - times[k]) / dt : 0.0;
    if (mode == Mode::step) return key(k, 1);
    if (mode == Mode::cubic) {
      const double u2 = u * u, u3 = u2 * u;
      return (2 * u3 - 3 * u2 + 1) * key(k, 1) + (u3 - 2 * u2 + u) * dt * key(k, 2) +
             (-2 * u3 + 3 * u2) * key(k + 1, 1) + (u3 - u2) * dt * key(k + 1, 0);
    }
    if (width == 4) {
      const Quat a(key(k, 1)[3], key(k, 1)[0], key(k, 1)[1], key(k, 1)[2]);
      const Quat b(key(k + 1, 1)[3], key(k + 1, 1)[0], key(k + 1, 1)[1], key(k + 1, 1)[2]);
      const Quat q = a.normalized().slerp(u, b.normalized());
      return {q.x(), q.y(), q.z(), q.w()};
    }
    return (1 - u) * key(k, 1) + u * key(k + 1, 1);
  }
};

Track read_track(const tinygltf::Model& m, const tinygltf::Animation& anim, int sampler, int width,
                 const std::string& source, const std::string& what) {
  if (sampler < 0 || sampler >= static_cast<int>(anim.samplers.size()))
    fail(source, what + ": sampler " + std::to_string(sampler) + " out of range");
  const tinygltf::AnimationSampler& s = anim.samplers[sampler];
  Track t;
  t.width = width;
  if (s.interpolation == "STEP") t.mode = Track::Mode::step;
  else if (s.interpolation == "CUBICSPLINE") t.mode = Track::Mode::cubic;
  else if (!s.interpolation.empty() && s.interpolation != "LINEAR")
    fail(source, what + ": unknown interpolation '" + s.interpolation + "'");
  t.times = gltf_accessor(m, s.input, 1, source, what + " input");
  t.values = gltf_accessor(m, s.output, width, source, what + " output");
  if (t.times.empty()) fail(source, what + ": no keys");
  if (!std::is_sorted(t.times.begin(), t.times.end())) fail(source, what + ": key times are not increasing");
  const std::size_t want = t.times.size() * width * (t.mode == Track::Mode::cubic ? 3 : 1);
  if (t.values.size() != want)
    fail(source, what + ": " + std::to_string(t.values.size() / width) + " output values for " +
                     std::to_string(t.times.size()) + " keys");
  return t;
}

// The frame rate of an animation: its densest sampler's key spacing, rounded to a whole rate
// between 1 and 240 fps; 30 where no sampler has two keys apart in time.
double key_rate(const std::vector<const Track*>& tracks) {
  double best = 0;
  for (const Track* t : tracks) {
    const double span = t->times.back() - t->times.front();
    if (t->times.size() >= 2 && span > 0) best = std::max(best, (t->times.size() - 1) / span);
  }
  return best > 0 ? std::clamp(std::round(best), 1.0, 240.0) : 30.0;
}

struct NodeTracks {
  const Track* translation = nullptr;
  const Track* rotation = nullptr;
  const Track* scale = nullptr;
};

Mat4 posed_local(const Mat4& rest, const NodeTracks& nt, double t) {
  if (!nt.translation && !nt.rotation && !nt.scale) return rest;
  Vec3 T = rest.block<3, 1>(0, 3);
  const Mat3 L = rest.block<3, 3>(0, 0);
  Vec3 S(L.col(0).norm(), L.col(1).norm(), L.col(2).norm());
  if (L.determinant() < 0) S.x() = -S.x();
  Mat3 R = nearest_rotation(L * S.cwiseInverse().asDiagonal());
  if (nt.translation) T = nt.translation->at(t).head<3>();
  if (nt.rotation) {
    const Eigen::Vector4d q = nt.rotation->at(t);
    const Quat Q(q[3], q[0], q[1], q[2]);
    if (Q.norm() > 1e-12) R = Q.normalized().toRotationMatrix();
  }
  if (nt.scale) S = nt.scale->at(t).head<3>();
  Mat4 M = Mat4::Identity();
  M.block<3, 3>(0, 0) = R * S.asDiagonal();
  M.block<3, 1>(0, 3) = T;
  return M;
}

}  // namespace

std::vector<double> gltf_accessor(const tinygltf::Model& m, int index, int components, const std::string& source,
                                  const std::string& what, bool integers) {
  const std::string name = what + " (accessor " + std::to_string(index) + ")";
  if (index < 0 || index >= static_cast<int>(m.accessors.size())) fail(source, name + " out of range");
  const tinygltf::Accessor& a = m.accessors[index];
  if (tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type)) != components)
    fail(source, name + ": expected " + std::to_string(components) + " components per element");
  if (a.sparse.isSparse) fail(source, name + ": sparse accessors are not read");
  const int csize = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
  if (csize <= 0 || a.componentType == TINYGLTF_COMPONENT_TYPE_INT ||
      a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT || a.componentType == TINYGLTF_COMPONENT_TYPE_DOUBLE ||
      (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !a.normalized && !integers))
    fail(source, name + ": component type " + std::to_string(a.componentType) + " is not float or normalised");
  std::vector<double> out;
  if (a.bufferView < 0) {  // no data: zeros (glTF 2.0 §5.1)
    if (a.count > (std::size_t{1} << 24)) fail(source, name + ": " + std::to_string(a.count) + " elements, no data");
    out.assign(a.count * components, 0.0);
    return out;
  }
  if (a.bufferView >= static_cast<int>(m.bufferViews.size())) fail(source, name + ": buffer view out of range");
  const tinygltf::BufferView& v = m.bufferViews[a.bufferView];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(m.buffers.size())) fail(source, name + ": buffer out of range");
  const std::vector<unsigned char>& buf = m.buffers[v.buffer].data;
  if (v.byteOffset > buf.size() || v.byteLength > buf.size() - v.byteOffset)
    fail(source, name + ": its buffer view runs past the end of buffer " + std::to_string(v.buffer));
  const std::size_t elem = static_cast<std::size_t>(csize) * components;
  const std::size_t stride = v.byteStride ? v.byteStride : elem;
  if (a.count == 0) return out;
  if (stride < elem || a.byteOffset > v.byteLength || (a.count - 1) > (v.byteLength - a.byteOffset) / stride ||
      (a.count - 1) * stride + elem > v.byteLength - a.byteOffset)
    fail(source, name + ": " + std::to_string(a.count) + " elements run past the end of its buffer view");
  out.reserve(a.count * components);
  const unsigned char* base = buf.data() + v.byteOffset + a.byteOffset;
  for (std::size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < components; ++c) {
      const double x = component(base + i * stride + static_cast<std::size_t>(c) * csize, a.componentType, a.normalized);
      if (!std::isfinite(x)) fail(source, name + ": element " + std::to_string(i) + " is not a finite number");
      out.push_back(x);
    }
  return out;
}

Motion gltf_sample_animation(const tinygltf::Model& m, int animation, const std::vector<int>& parent,
                             const GltfRig& rig, const std::string& source) {
  const tinygltf::Animation& anim = m.animations[animation];
  const std::string label = "animation " + std::to_string(animation) + (anim.name.empty() ? "" : " '" + anim.name + "'");
  std::vector<int> chain;  // the root's ancestors (top down), then the joints
  for (int p = parent[rig.nodes[0]]; p >= 0; p = parent[p]) chain.insert(chain.begin(), p);
  const std::size_t above = chain.size();
  chain.insert(chain.end(), rig.nodes.begin(), rig.nodes.end());
  std::map<int, NodeTracks> by_node;
  for (int n : chain) by_node[n];
  std::vector<Track> store;
  store.reserve(anim.channels.size());
  std::vector<const Track*> used;
  for (std::size_t c = 0; c < anim.channels.size(); ++c) {
    const tinygltf::AnimationChannel& ch = anim.channels[c];
    auto it = by_node.find(ch.target_node);
    const bool trs = ch.target_path == "translation" || ch.target_path == "rotation" || ch.target_path == "scale";
    if (it == by_node.end() || !trs) continue;  // another node, or morph weights
    const std::string what = label + " channel " + std::to_string(c);
    store.push_back(read_track(m, anim, ch.sampler, ch.target_path == "rotation" ? 4 : 3, source, what));
    const Track* t = &store.back();
    used.push_back(t);
    (ch.target_path == "translation" ? it->second.translation : ch.target_path == "rotation" ? it->second.rotation
                                                                                            : it->second.scale) = t;
  }
  Motion motion;
  motion.channels = rig.file.skeleton.channel_count();
  const double fps = key_rate(used);
  motion.frame_time = 1.0 / fps;
  double t0 = 0, t1 = 0;
  if (!used.empty()) {
    t0 = used.front()->times.front(), t1 = used.front()->times.back();
    for (const Track* t : used) t0 = std::min(t0, t->times.front()), t1 = std::max(t1, t->times.back());
  }
  // Bounded before the cast and before the loop: a file of two keys a day apart would ask
  // for millions of frames of work from a few bytes (docs/LIMITS.md).
  const double frames = std::floor((t1 - t0) * fps + 1e-6) + 1;
  const double poses = frames * static_cast<double>(chain.size());
  if (frames > limits::kMaxFrames || poses > static_cast<double>(limits::kMaxPoses)) {
    const std::string count = frames < 1e15 ? std::to_string(static_cast<long long>(frames)) : "over 1e15";
    fail(source, label + ": " + std::to_string(t1 - t0) + " s at " + std::to_string(static_cast<int>(fps)) +
                     " fps is " + count + " frames of " + std::to_string(chain.size()) + " nodes, more than the " +
                     std::to_string(limits::kMaxFrames) + " frames or " + std::to_string(limits::kMaxPoses) +
                     " poses anyrig samples (docs/LIMITS.md)");
  }
  motion.frames = static_cast<int>(frames);
  motion.values.assign(static_cast<std::size_t>(motion.frames) * motion.channels, 0.0);
  std::vector<Mat4> rest(chain.size());
  for (std::size_t i = 0; i < chain.size(); ++i) rest[i] = gltf_rest_local(m, chain[i], source);
  const Skeleton& sk = rig.file.skeleton;
  const int n = sk.size();
  std::vector<Mat4> world(chain.size());
  std::vector<Mat3> A(n);
  for (int f = 0; f < motion.frames; ++f) {
    const double t = t0 + f / fps;
    Mat4 up = Mat4::Identity();
    for (std::size_t i = 0; i < above; ++i) up = up * posed_local(rest[i], by_node[chain[i]], t);
    double* out = motion.frame(f);
    const double* hint = f > 0 ? motion.frame(f - 1) : nullptr;
    for (int j = 0; j < n; ++j) {
      const std::size_t i = above + j;
      const Mat4& pw = sk.joints[j].parent < 0 ? up : world[above + sk.joints[j].parent];
      world[i] = pw * posed_local(rest[i], by_node[chain[i]], t);
      A[j] = nearest_rotation(world[i].block<3, 3>(0, 0)) * rig.rest_world[j].toRotationMatrix().transpose();
      const Mat3 L = sk.joints[j].parent < 0 ? A[j] : Mat3(A[sk.joints[j].parent].transpose() * A[j]);
      set_local_rotation(sk.joints[j], L, out, hint);
    }
    for (int a = 0; a < 3; ++a) out[a] = world[above](a, 3);
  }
  if (!std::all_of(motion.values.begin(), motion.values.end(), [](double v) { return std::isfinite(v); }))
    fail(source, label + ": the sampled motion is not finite");
  return motion;
}

}  // namespace anyrig
