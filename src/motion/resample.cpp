#include "motion/resample.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/interpolate.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"
#include "rig/kinematics.hpp"

namespace anyrig {

namespace {
constexpr double kMaxStep = 1 << 30;
}  // namespace

int resample_step(double frame_time, double fps) {
  Motion m;
  m.frame_time = frame_time;
  const double ratio = m.fps() / fps;
  const double step = std::round(ratio);
  // A step beyond any frame count keeps the first frame alone, as interpolating does.
  if (!(step <= kMaxStep)) return 0;
  return step >= 1 && std::abs(ratio - step) < 1e-3 * ratio ? static_cast<int>(step) : 0;
}

double resampled_count(int frames, double frame_time, double fps) {
  if (frames <= 0) return 0;
  if (const int s = resample_step(frame_time, fps); s > 0) return static_cast<double>((static_cast<long long>(frames) + s - 1) / s);
  Motion m;
  m.frame_time = frame_time;
  return std::floor((frames - 1) / m.fps() * fps + 1e-9) + 1;
}

void check_resample(const std::string& source, const Motion& motion, int joints, double fps) {
  const double frames = resampled_count(motion.frames, motion.frame_time, fps);
  const auto refuse = [&](const std::string& what) {
    char rate[64];
    std::snprintf(rate, sizeof rate, "%d frames at %.6g fps resampled to %.6g fps", motion.frames, motion.fps(), fps);
    throw InputError(source, 0, std::string(rate) + " " + what + " (docs/LIMITS.md)");
  };
  if (!(frames <= limits::kMaxFrames))
    refuse("gives more than the " + std::to_string(limits::kMaxFrames) + " frames anyrig holds");
  if (motion.channels > 0 && frames > static_cast<double>(limits::kMaxMotionValues / motion.channels))
    refuse("gives " + std::to_string(static_cast<long long>(frames)) + " frames x " + std::to_string(motion.channels) +
           " channels, more than the " + std::to_string(limits::kMaxMotionValues) + " values anyrig holds");
  if (joints > 0 && frames > static_cast<double>(limits::kMaxPoses / joints))
    refuse("gives " + std::to_string(static_cast<long long>(frames)) + " frames x " + std::to_string(joints) +
           " joints, more than the " + std::to_string(limits::kMaxPoses) + " poses anyrig holds");
}

Motion resample(const Skeleton& skeleton, const Motion& motion, double fps) {
  Motion out;
  out.channels = motion.channels;
  out.frame_time = 1.0 / fps;
  if (motion.frames == 0) return out;
  const double src = motion.fps();
  if (const int s = resample_step(motion.frame_time, fps); s > 0) {
    out.frames = static_cast<int>((static_cast<long long>(motion.frames) + s - 1) / s);
    out.values.resize(static_cast<std::size_t>(out.frames) * out.channels);
    for (int f = 0; f < out.frames; ++f)
      std::copy_n(motion.frame(f * s), out.channels, out.frame(f));
    return out;
  }
  const double duration = (motion.frames - 1) / src;
  const double count = std::floor(duration * fps + 1e-9) + 1;
  if (!(count <= limits::kMaxFrames)) check_resample("motion", motion, 0, fps);  // throws
  out.frames = static_cast<int>(count);
  out.values.resize(static_cast<std::size_t>(out.frames) * out.channels);
  for (int f = 0; f < out.frames; ++f) {
    const Bracket at = bracket(f * src / fps, motion.frames);
    const double t = at.t;
    const double* a = motion.frame(at.i0);
    const double* b = motion.frame(at.i1);
    double* o = out.frame(f);
    for (int c = 0; c < out.channels; ++c) o[c] = lerp(a[c], b[c], t);  // positions; rotations overwritten
    for (const Joint& joint : skeleton.joints) {
      if (joint.rotation_channel_count() == 0) continue;
      const Mat3 r = slerp(local_rotation(joint, a), local_rotation(joint, b), t);
      set_local_rotation(joint, r, o, o);  // nearest to the linear blend written above
    }
  }
  return out;
}


int resampled_frames(int frames, double frame_time, double fps) {
  // resample() itself, on a motion of no channels: only the frame count is computed.
  Motion m;
  m.frames = frames;
  m.channels = 0;
  m.frame_time = frame_time;
  return resample(Skeleton{}, m, fps).frames;
}

}  // namespace anyrig
