#include "clip.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <stdexcept>
#include <thread>

#include "bvh.hpp"
#include "error.hpp"

namespace anyrig {

namespace {

constexpr double kUprightCos = 0.866;  // within 30 degrees of +Y counts as upright

std::vector<int> subtree_sizes(const Skeleton& s) {
  std::vector<int> size(s.size(), 1);
  for (int j = s.size() - 1; j > 0; --j) size[s.joints[j].parent] += size[j];
  return size;
}

int deepest_in_subtree(const Skeleton& s, int top) {
  int best = top, best_depth = -1;
  // depth-first storage: the subtree of `top` is the contiguous run after it
  const int base = s.depth(top);
  for (int j = top; j < s.size(); ++j) {
    if (j != top && s.depth(j) <= base) break;
    const int d = s.depth(j);
    if (d > best_depth) best_depth = d, best = j;
  }
  return best;
}

struct PoseView {
  const std::vector<Vec3>& joints;
  const std::vector<Vec3>& ends;
};

Vec3 subtree_centroid(const Skeleton& s, int top, const std::vector<Vec3>& p) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  const int base = s.depth(top);
  for (int j = top; j < s.size(); ++j) {
    if (j != top && s.depth(j) <= base) break;
    sum += p[j];
    ++n;
  }
  return sum / std::max(n, 1);
}

// Up and forward directions of a pose from the rig's layout; false if they cannot be found.
bool body_axes(const Skeleton& s, const RigLayout& L, const PoseView& pose, Vec3& up, Vec3& forward) {
  if (L.spine < 0 || L.leg_tips.empty()) return false;
  // Up: from the hub (the pelvis) up the spine to the chest, the first joint where the spine
  // branches (or its top). Neither the feet (toes reach forward) nor a centroid of the upper
  // body (hanging arms with many finger joints pull it down) will do.
  int chest = L.spine;
  while (s.joints[chest].children.size() == 1) chest = s.joints[chest].children[0];
  up = pose.joints[chest] - pose.joints[L.hub];
  if (up.norm() < 1e-9) up = subtree_centroid(s, L.spine, pose.joints) - pose.joints[L.hub];
  if (up.norm() < 1e-9) return false;
  up.normalize();
  Vec3 lateral = Vec3::Zero();
  if (L.leg_tips.size() >= 2) lateral = pose.ends[L.leg_tips[0]] - pose.ends[L.leg_tips[1]];
  lateral -= lateral.dot(up) * up;
  if (lateral.norm() > 1e-9) lateral.normalize();
  Vec3 f = Vec3::Zero();
  for (std::size_t l = 0; l < L.legs.size(); ++l) {
    const Vec3 hip = pose.joints[L.legs[l]];
    for (int j = L.leg_tips[l]; j >= 0; j = s.joints[j].parent) {
      f += pose.joints[j] - hip;
      if (j == L.legs[l]) break;
    }
    f += pose.ends[L.leg_tips[l]] - hip;
  }
  f -= f.dot(up) * up;
  f -= f.dot(lateral) * lateral;
  if (f.norm() < 1e-9) return false;
  forward = f.normalized();
  return true;
}

// Rotation taking the orthonormal pair (up, forward) to (+Y, +Z).
Mat3 frame_to_canonical(const Vec3& up, const Vec3& forward) {
  const Vec3 u = up.normalized();
  Vec3 f = forward - forward.dot(u) * u;
  f.normalize();
  const Vec3 r = u.cross(f);
  Mat3 m;
  m.row(0) = r.transpose();
  m.row(1) = u.transpose();
  m.row(2) = f.transpose();
  return m;
}

// Rotation about +Y taking the ground projection of `forward` to +Z; snapped to a multiple of
// 90 degrees when within 10 degrees of one (rigs modelled facing an axis).
Mat3 yaw_to_forward(const Vec3& forward, bool snap) {
  if (std::hypot(forward.x(), forward.z()) < 1e-9) return Mat3::Identity();
  double deg = std::atan2(forward.x(), forward.z()) * 180.0 / std::numbers::pi;
  if (snap) {
    const double q = 90.0 * std::round(deg / 90.0);
    if (std::abs(deg - q) < 10.0) deg = q;
  }
  return axis_rotation(1, -deg);
}

// The minimal rotation taking unit vector a to unit vector b.
Mat3 rotation_between(const Vec3& a, const Vec3& b) {
  return Quat::FromTwoVectors(a, b).toRotationMatrix();
}

}  // namespace

void ClipOptions::check() const {
  if (!(fps > 0)) throw std::invalid_argument("fps must be positive");
  if (!(heading_seconds > 0)) throw std::invalid_argument("heading window must be positive");
}

int resample_step(double frame_time, double fps) {
  Motion m;
  m.frame_time = frame_time;
  const double ratio = m.fps() / fps;
  const double step = std::round(ratio);
  return step >= 1 && std::abs(ratio - step) < 1e-3 * ratio ? static_cast<int>(step) : 0;
}

Motion resample(const Skeleton& skeleton, const Motion& motion, double fps) {
  Motion out;
  out.channels = motion.channels;
  out.frame_time = 1.0 / fps;
  if (motion.frames == 0) return out;
  const double src = motion.fps();
  if (const int s = resample_step(motion.frame_time, fps); s > 0) {
    out.frames = (motion.frames + s - 1) / s;
    out.values.resize(static_cast<std::size_t>(out.frames) * out.channels);
    for (int f = 0; f < out.frames; ++f)
      std::copy_n(motion.frame(f * s), out.channels, out.frame(f));
    return out;
  }
  const double duration = (motion.frames - 1) / src;
  out.frames = static_cast<int>(std::floor(duration * fps + 1e-9)) + 1;
  out.values.resize(static_cast<std::size_t>(out.frames) * out.channels);
  for (int f = 0; f < out.frames; ++f) {
    const double s = f * src / fps;
    const int i0 = std::min(static_cast<int>(std::floor(s)), motion.frames - 1);
    const int i1 = std::min(i0 + 1, motion.frames - 1);
    const double t = s - i0;
    const double* a = motion.frame(i0);
    const double* b = motion.frame(i1);
    double* o = out.frame(f);
    for (int c = 0; c < out.channels; ++c) o[c] = a[c] + t * (b[c] - a[c]);  // positions; rotations overwritten
    for (const Joint& joint : skeleton.joints) {
      const std::vector<int> axes = joint.rotation_axes();
      if (axes.empty()) continue;
      const Mat3 r = slerp(local_rotation(joint, a), local_rotation(joint, b), t);
      double hint[3], angles[3];
      int n = 0;
      for (std::size_t c = 0; c < joint.channels.size(); ++c)
        if (is_rotation(joint.channels[c])) hint[n++] = o[joint.first_channel + c];
      matrix_to_euler(r, axes, angles, hint);
      n = 0;
      for (std::size_t c = 0; c < joint.channels.size(); ++c)
        if (is_rotation(joint.channels[c])) o[joint.first_channel + c] = angles[n++];
    }
  }
  return out;
}

RigLayout find_layout(const Skeleton& s) {
  RigLayout L;
  if (s.size() == 0) return L;
  const std::vector<int> size = subtree_sizes(s);
  // Walk down single-child chains (a "Reference" node above the hips, say) to the hub.
  int hub = 0;
  int best = 0;
  for (int j = 0;;) {
    const auto& ch = s.joints[j].children;
    if (ch.size() > s.joints[best].children.size()) best = j;
    if (ch.size() >= 3) { hub = j; break; }
    if (ch.empty()) { hub = best; break; }
    j = *std::max_element(ch.begin(), ch.end(), [&](int a, int b) { return size[a] < size[b]; });
  }
  L.hub = hub;
  std::vector<int> ch = s.joints[hub].children;
  if (ch.empty()) return L;
  std::stable_sort(ch.begin(), ch.end(), [&](int a, int b) { return size[a] > size[b]; });
  L.spine = ch[0];
  std::vector<int> rest(ch.begin() + 1, ch.end());
  if (rest.size() == 1 && s.joints[rest[0]].children.size() >= 2) {
    // a pelvis joint between the hub and the legs
    rest = s.joints[rest[0]].children;
  }
  // legs: the two remaining branches with the deepest chains
  std::stable_sort(rest.begin(), rest.end(), [&](int a, int b) {
    return s.depth(deepest_in_subtree(s, a)) > s.depth(deepest_in_subtree(s, b));
  });
  for (std::size_t i = 0; i < rest.size() && i < 2; ++i) {
    L.legs.push_back(rest[i]);
    L.leg_tips.push_back(deepest_in_subtree(s, rest[i]));
  }
  // keep the left leg first where names tell, else the one at +X in the rest pose
  if (L.legs.size() == 2) {
    auto lefty = [&](int j) {
      std::string n = s.joints[j].name;
      std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
      const std::string& raw = s.joints[j].name;
      return n.find("left") != std::string::npos || n.rfind("l_", 0) == 0 ||
             (raw.size() > 1 && raw[0] == 'L' && std::isupper(static_cast<unsigned char>(raw[1])));
    };
    if (!lefty(L.legs[0]) && lefty(L.legs[1])) {
      std::swap(L.legs[0], L.legs[1]);
      std::swap(L.leg_tips[0], L.leg_tips[1]);
    }
  }
  return L;
}

Reference reference_pose(const Skeleton& skeleton, const Motion* motion, const std::string& source) {
  if (skeleton.size() < 2)
    throw InputError(source, 0, "the rig has " + std::to_string(skeleton.size()) +
                                    " joint(s); anyrig needs a skeleton of at least two");
  const RigLayout L = find_layout(skeleton);
  Pose rest = forward_kinematics(skeleton, nullptr);
  Reference ref;
  Vec3 up, forward;
  const bool found = body_axes(skeleton, L, {rest.position, rest.end_site}, up, forward);
  Pose chosen = rest;
  if (!found || up.dot(Vec3::UnitY()) >= kUprightCos) {
    ref.source = "rest";
    ref.orient = found ? yaw_to_forward(forward, true) : Mat3::Identity();
  } else {
    Vec3 up1, forward1;
    Pose first;
    bool first_ok = false;
    if (motion && motion->frames > 0) {
      first = forward_kinematics(skeleton, motion->frame(0));
      first_ok = body_axes(skeleton, L, {first.position, first.end_site}, up1, forward1) &&
                 up1.dot(Vec3::UnitY()) >= kUprightCos;
    }
    if (first_ok) {
      ref.source = "first-frame";
      const Vec3 root = first.position[0];
      for (auto& p : first.position) p -= root;
      for (auto& p : first.end_site) p -= root;
      chosen = first;
      ref.orient = yaw_to_forward(forward1, false);
    } else {
      ref.source = "rest-reoriented";
      ref.orient = frame_to_canonical(up, forward);
    }
  }
  const int n = skeleton.size();
  ref.joints.resize(n);
  ref.end_sites.resize(n);
  double lo = 1e300, hi = -1e300;
  for (int j = 0; j < n; ++j) {
    ref.joints[j] = ref.orient * chosen.position[j];
    ref.end_sites[j] = ref.orient * chosen.end_site[j];
    lo = std::min({lo, ref.joints[j].y(), ref.end_sites[j].y()});
    hi = std::max({hi, ref.joints[j].y(), ref.end_sites[j].y()});
  }
  ref.height = hi - lo;
  if (!(ref.height > 1e-9) || !std::isfinite(ref.height))
    throw InputError(source, 0, "the rig's reference pose has zero height");
  ref.scale = 1.0 / ref.height;
  ref.shift = Vec3(-ref.scale * ref.joints[0].x(), -ref.scale * lo, -ref.scale * ref.joints[0].z());
  for (int j = 0; j < n; ++j) {
    ref.joints[j] = ref.scale * ref.joints[j] + ref.shift;
    ref.end_sites[j] = ref.scale * ref.end_sites[j] + ref.shift;
  }
  return ref;
}

std::string subject_of(const std::string& path) {
  const std::string stem = std::filesystem::path(path).stem().string();
  const auto us = stem.find('_');
  if (us != std::string::npos && us > 0 &&
      std::all_of(stem.begin(), stem.begin() + us, [](unsigned char c) { return std::isdigit(c); }))
    return stem.substr(0, us);
  return stem;
}

Clip prepare_clip(const BvhFile& file, const ClipOptions& options) {
  options.check();
  Clip clip;
  clip.source = file.source;
  clip.subject = subject_of(file.source);
  clip.skeleton = file.skeleton;
  clip.fps = options.fps;
  clip.reference = reference_pose(file.skeleton, &file.motion, file.source);
  if (file.motion.frames < 2)
    throw InputError(file.source, 0, "the clip has " + std::to_string(file.motion.frames) +
                                         " frame(s) of motion; training needs a walk");
  const Motion m = resample(file.skeleton, file.motion, options.fps);
  const Skeleton& s = clip.skeleton;
  const int n = s.size();
  clip.frames = m.frames;
  clip.position.resize(static_cast<std::size_t>(m.frames) * n);
  clip.rotation.resize(static_cast<std::size_t>(m.frames) * n);
  std::vector<Vec3> ends(static_cast<std::size_t>(m.frames) * n);
  std::vector<Mat3> root_rot(m.frames);
  Pose pose;
  const RigLayout L = find_layout(s);
  Vec3 up_sum = Vec3::Zero();
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(s, m.frame(f), pose);
    std::copy(pose.position.begin(), pose.position.end(), clip.position.begin() + static_cast<std::size_t>(f) * n);
    std::copy(pose.end_site.begin(), pose.end_site.end(), ends.begin() + static_cast<std::size_t>(f) * n);
    root_rot[f] = pose.rotation[0];
    // every joint's rotation relative to its parent is a target as it stands (the root's
    // waits for the normalisation below)
    for (int j = 1; j < n; ++j) {
      Vec3& out = clip.rotation[static_cast<std::size_t>(f) * n + j];
      const Vec3* prev = f > 0 ? &clip.rotation[static_cast<std::size_t>(f - 1) * n + j] : nullptr;
      matrix_to_euler(pose.local[j], canonical_order(), out.data(), prev ? prev->data() : nullptr);
    }
    Vec3 up, fw;
    if (f % 10 == 0 && body_axes(s, L, {pose.position, pose.end_site}, up, fw)) up_sum += up;
  }
  // The world frame of the motion: Y up, unless the body's own up says otherwise.
  Mat3 M = Mat3::Identity();
  if (up_sum.norm() > 1e-9 && up_sum.normalized().dot(Vec3::UnitY()) < kUprightCos)
    M = rotation_between(up_sum.normalized(), Vec3::UnitY());
  const double sc = clip.reference.scale;
  for (auto& p : clip.position) p = sc * (M * p);
  for (auto& p : ends) p = sc * (M * p);
  // Canonical heading: the root's ground displacement over the first cycle points +Z.
  Mat3 H = Mat3::Identity();
  if (options.heading) {
    const int fh = std::min(m.frames - 1, std::max(1, static_cast<int>(std::lround(options.heading_seconds * options.fps))));
    Vec3 d = clip.position[static_cast<std::size_t>(fh) * n] - clip.position[0];
    d.y() = 0;
    if (d.norm() < 0.05) {  // barely moving: face the body's own forward instead
      Vec3 up, fw;
      std::vector<Vec3> j0(clip.position.begin(), clip.position.begin() + n), e0(ends.begin(), ends.begin() + n);
      if (body_axes(s, L, {j0, e0}, up, fw)) d = fw;
    }
    if (std::hypot(d.x(), d.z()) > 1e-12) {
      clip.heading_degrees = -std::atan2(d.x(), d.z()) * 180.0 / std::numbers::pi;
      H = axis_rotation(1, clip.heading_degrees);
    }
    for (auto& p : clip.position) p = H * p;
    for (auto& p : ends) p = H * p;
  }
  double lo = 1e300;
  for (const auto& p : clip.position) lo = std::min(lo, p.y());
  for (const auto& p : ends) lo = std::min(lo, p.y());
  const Vec3 shift(-clip.position[0].x(), -lo, -clip.position[0].z());
  for (auto& p : clip.position) p += shift;
  // The root's rotation target, in the canonical order, unwrapped over time: relative to the
  // upright reference, the body in normalised space is (H M R_root orient^T) applied to the
  // reference pose (orient * rest).
  const Mat3 HM = H * M;
  for (int f = 0; f < m.frames; ++f) {
    const Mat3 r = HM * root_rot[f] * clip.reference.orient.transpose();
    Vec3& out = clip.rotation[static_cast<std::size_t>(f) * n];
    const Vec3* prev = f > 0 ? &clip.rotation[static_cast<std::size_t>(f - 1) * n] : nullptr;
    matrix_to_euler(r, canonical_order(), out.data(), prev ? prev->data() : nullptr);
  }
  return clip;
}

std::vector<Clip> load_clips(const std::vector<std::string>& paths, const ClipOptions& options,
                             const std::function<void(const std::string&)>& progress) {
  options.check();
  std::vector<Clip> clips(paths.size());
  std::vector<std::exception_ptr> errors(paths.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  auto work = [&] {
    for (std::size_t i; (i = next++) < paths.size();) {
      try {
        clips[i] = prepare_clip(read_bvh(paths[i]), options);
      } catch (...) {
        errors[i] = std::current_exception();
      }
      ++done;
    }
  };
  const unsigned threads = std::max(1u, std::min(2u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (std::size_t i = 0; i < paths.size(); ++i)
    if (errors[i]) std::rethrow_exception(errors[i]);
  if (progress)
    progress("read " + std::to_string(paths.size()) + " clip(s)");
  return clips;
}

}  // namespace anyrig
