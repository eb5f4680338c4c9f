#include "motion/clip.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <stdexcept>

#include "core/error.hpp"
#include "core/interpolate.hpp"
#include "core/limits.hpp"
#include "core/parallel.hpp"
#include "motion/resample.hpp"
#include "rig/gltf.hpp"

namespace anyrig {

void ClipOptions::check() const {
  if (!(fps > 0) || !(fps <= limits::kMaxFps))
    throw std::invalid_argument("--fps must be positive and at most " + std::to_string(static_cast<int>(limits::kMaxFps)) +
                                " (docs/LIMITS.md)");
  if (!(heading_seconds > 0) || !(heading_seconds <= limits::kMaxCycleSeconds))
    throw std::invalid_argument("heading window must be positive and at most a minute");
}


std::string subject_of(const std::string& path) {
  const std::string stem = std::filesystem::path(path).stem().string();
  const auto us = stem.find('_');
  if (us != std::string::npos && us > 0 &&
      std::all_of(stem.begin(), stem.begin() + us, [](unsigned char c) { return std::isdigit(c); }))
    return stem.substr(0, us);
  return stem;
}

std::vector<std::string> subjects_of(const std::vector<Clip>& clips) {
  std::vector<std::string> subjects;
  for (const Clip& c : clips) subjects.push_back(c.subject);
  std::sort(subjects.begin(), subjects.end());
  subjects.erase(std::unique(subjects.begin(), subjects.end()), subjects.end());
  return subjects;
}

namespace {

// prepare_clip's normalisation, after the poses: `clip` has its skeleton, reference, frames,
// raw world positions and every non-root joint's rotation target; `ends` the raw End Sites,
// `root_rot` the root's world rotation, frame by frame.
void normalise_clip(Clip& clip, std::vector<Vec3>& ends, const std::vector<Mat3>& root_rot,
                    const ClipOptions& options) {
  const Skeleton& s = clip.rig.skeleton;
  const RigLayout& L = clip.rig.layout;
  const int n = s.size();
  const int frames = clip.frames;
  // The body's up, every 10th frame (in frame order).
  Vec3 up_sum = Vec3::Zero();
  {
    std::vector<Vec3> pj(n), pe(n);
    for (int f = 0; f < frames; f += 10) {
      const std::size_t at = static_cast<std::size_t>(f) * n;
      std::copy_n(clip.position.begin() + at, n, pj.begin());
      std::copy_n(ends.begin() + at, n, pe.begin());
      Vec3 up, fw;
      if (body_axes(s, L, pj, pe, up, fw)) up_sum += up;
    }
  }
  // The world frame of the motion: Y up, unless the body's own up says otherwise; then the
  // world axis nearest to it where within 30 degrees (a Z-up file's ground stays level: a
  // walker's forward lean is no tilt of the world), else the body's mean up itself.
  Mat3 M = Mat3::Identity();
  if (up_sum.norm() > 1e-9 && up_sum.normalized().dot(Vec3::UnitY()) < kUprightCos) {
    const Vec3 up = up_sum.normalized();
    int a = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(up[k]) > std::abs(up[a])) a = k;
    Vec3 axis = Vec3::Zero();
    axis[a] = up[a] > 0 ? 1.0 : -1.0;
    M = rotation_between(up.dot(axis) >= kUprightCos ? axis : up, Vec3::UnitY());
  }
  const double sc = clip.rig.reference.scale;
  for (auto& p : clip.position) p = sc * (M * p);
  for (auto& p : ends) p = sc * (M * p);
  // Canonical heading: the root's ground displacement over the first cycle points +Z.
  Mat3 H = Mat3::Identity();
  clip.heading_degrees = 0.0;
  if (options.heading) {
    const int fh = std::min(frames - 1, std::max(1, static_cast<int>(std::lround(options.heading_seconds * options.fps))));
    Vec3 d = clip.position[static_cast<std::size_t>(fh) * n + L.hub] - clip.position[L.hub];
    d.y() = 0;
    if (d.norm() < 0.05) {  // barely moving: face the body's own forward instead
      Vec3 up, fw;
      std::vector<Vec3> j0(clip.position.begin(), clip.position.begin() + n), e0(ends.begin(), ends.begin() + n);
      if (body_axes(s, L, j0, e0, up, fw)) d = fw;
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
  const Vec3 shift(-clip.position[L.hub].x(), -lo, -clip.position[L.hub].z());
  for (auto& p : clip.position) p += shift;
  // The root's rotation target, in the canonical order, unwrapped over time: relative to the
  // upright reference, the body in normalised space is (H M R_root orient^T) applied to the
  // reference pose (orient * rest).
  const Mat3 HM = H * M;
  for (int f = 0; f < frames; ++f) {
    const Mat3 r = HM * root_rot[f] * clip.rig.reference.orient.transpose();
    Vec3& out = clip.rotation[static_cast<std::size_t>(f) * n];
    const Vec3* prev = f > 0 ? &clip.rotation[static_cast<std::size_t>(f - 1) * n] : nullptr;
    matrix_to_euler(r, canonical_order(), out.data(), prev ? prev->data() : nullptr);
  }
}

}  // namespace

Vec3 Clip::pos_at(double s, int joint) const {
  const Bracket b = bracket(s, frames);
  return lerp(pos(b.i0, joint), pos(b.i1, joint), b.t);
}

Vec3 Clip::rot_at(double s, int joint) const {
  const Bracket b = bracket(s, frames);
  return lerp(rot(b.i0, joint), rot(b.i1, joint), b.t);
}

void check_clip_frames(const std::string& source, int frames) {
  if (frames < 2)
    throw InputError(source, 0, "the clip has " + std::to_string(frames) + " frame(s) of motion; training needs a walk");
}

Clip prepare_clip(const BvhFile& file, const ClipOptions& options) {
  options.check();
  return prepare_clip(make_rig(file.skeleton, &file.motion, file.source, options.reference, options.body_map.get()), file.motion, file.source,
                      options);
}

Clip prepare_clip(Rig rig, const Motion& motion, const std::string& source, const ClipOptions& options) {
  options.check();
  Clip clip;
  clip.source = source;
  clip.subject = subject_of(source);
  clip.rig = std::move(rig);
  clip.fps = options.fps;
  check_clip_frames(source, motion.frames);
  check_resample(source, motion, clip.rig.size(), options.fps);
  const Skeleton& s = clip.rig.skeleton;
  const Motion m = resample(s, motion, options.fps);
  const int n = s.size();
  clip.frames = m.frames;
  clip.position.resize(static_cast<std::size_t>(m.frames) * n);
  clip.rotation.resize(static_cast<std::size_t>(m.frames) * n);
  std::vector<Vec3> ends(static_cast<std::size_t>(m.frames) * n);
  std::vector<Mat3> root_rot(m.frames);
  Pose pose;
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(s, m.frame(f), pose);
    std::copy(pose.position.begin(), pose.position.end(), clip.position.begin() + static_cast<std::size_t>(f) * n);
    std::copy(pose.end_site.begin(), pose.end_site.end(), ends.begin() + static_cast<std::size_t>(f) * n);
    root_rot[f] = pose.rotation[0];
    // every joint's rotation relative to its parent is a target as it stands (the root's
    // waits for the normalisation)
    for (int j = 1; j < n; ++j) {
      Vec3& out = clip.rotation[static_cast<std::size_t>(f) * n + j];
      const Vec3* prev = f > 0 ? &clip.rotation[static_cast<std::size_t>(f - 1) * n + j] : nullptr;
      matrix_to_euler(pose.local[j], canonical_order(), out.data(), prev ? prev->data() : nullptr);
    }
  }
  normalise_clip(clip, ends, root_rot, options);
  return clip;
}

void prepare_posed_clip(Clip& clip, std::vector<Vec3>& ends, const std::vector<Mat3>& root_rot,
                        const ClipOptions& options) {
  normalise_clip(clip, ends, root_rot, options);
}

namespace {

// One file for load_clips: read, within the joint limit, prepared.
Clip load_clip(const std::string& path, const ClipOptions& options) {
  const BvhFile file = read_rig_file(path);
  if (file.skeleton.size() > limits::kMaxClipJoints)
    throw InputError(path, 0, "a rig of " + std::to_string(file.skeleton.size()) + " joints: anyrig trains on and scores rigs of at most " +
                                  std::to_string(limits::kMaxClipJoints) + " (docs/LIMITS.md)");
  return prepare_clip(file, options);
}

}  // namespace

LoadedClips load_clips(const std::vector<std::string>& paths, const ClipOptions& options, BadFiles bad,
                       const std::function<void(const std::string&)>& progress) {
  options.check();
  std::vector<Clip> clips(paths.size());
  std::vector<std::string> errors(paths.size());
  std::vector<char> ok(paths.size(), 1);
  parallel_for(static_cast<std::int64_t>(paths.size()), thread_count(), [&](std::int64_t i, int) {
    if (bad == BadFiles::stop) {
      clips[i] = load_clip(paths[i], options);
      return;
    }
    try {
      clips[i] = load_clip(paths[i], options);
    } catch (const InputError& e) {
      ok[i] = 0;
      errors[i] = e.what();
    }
  });
  LoadedClips out;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (ok[i]) out.clips.push_back(std::move(clips[i]));
    else out.skipped.push_back(std::move(errors[i]));
  }
  if (progress) {
    progress("read " + std::to_string(out.clips.size()) + " clip(s)");
    for (const std::string& e : out.skipped) progress("skipped " + e);
  }
  return out;
}

std::vector<Clip> load_clips(const std::vector<std::string>& paths, const ClipOptions& options,
                             const std::function<void(const std::string&)>& progress) {
  return load_clips(paths, options, BadFiles::stop, progress).clips;
}

}  // namespace anyrig
