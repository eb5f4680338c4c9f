#include "motion/resample.hpp"

#include <algorithm>
#include <cmath>

#include "core/interpolate.hpp"
#include "rig/kinematics.hpp"

namespace anyrig {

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
