#include "motion/gait.hpp"

#include "core/percentile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "core/limits.hpp"

namespace anyrig {

namespace {

constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

double ground_angle(const Vec3& d) { return std::atan2(d.x(), d.z()) * kDegreesPerRadian; }

// A cycle's events (GaitCycle::events) from its clip's contacts: the right foot's first lift,
// its first strike and the left foot's first lift after the cycle starts.
std::vector<double> cycle_events(const FootContacts& fc, const GaitCycle& c) {
  if (fc.planted.size() < 2) return {};
  auto first = [&](int foot, int from, bool planted) {
    for (int f = from; f < c.end; ++f)
      if (fc.planted[foot][f] == planted) return f;
    return -1;
  };
  const int right_off = first(1, c.start, false);
  const int right_on = right_off < 0 ? -1 : first(1, right_off, true);
  const int left_off = right_on < 0 ? -1 : first(0, right_on, false);
  if (right_off <= c.start || right_on <= right_off || left_off <= right_on) return {};
  const double span = c.end - c.start;
  return {(right_off - c.start) / span, (right_on - c.start) / span, (left_off - c.start) / span};
}

}  // namespace

void GaitOptions::check() const {
  if (!(contact_height > 0) || !(contact_speed > 0)) throw std::invalid_argument("contact thresholds must be positive");
  if (min_contact_frames < 1) throw std::invalid_argument("min_contact_frames must be at least 1");
  if (!(min_cycle_seconds > 0) || !(max_cycle_seconds > min_cycle_seconds))
    throw std::invalid_argument("cycle duration bounds must be positive and increasing");
}

int lowest_foot_joint(const Clip& c, const FootPoints& foot, int frame) {
  return lowest_foot_joint(foot, [&](int j) { return c.pos(frame, j).y(); });
}

namespace {

// Tip `i` of `tips` (a walk's feet or arms), checked: the limb exists and the walk has frames.
int limb_tip(const Clip& walk, const std::vector<int>& tips, int i, const char* what, const char* limbs) {
  if (i < 0 || i >= static_cast<int>(tips.size()))
    throw std::invalid_argument(std::string(what) + ": walk '" + walk.source + "' has " + std::to_string(tips.size()) +
                                " " + limbs + ", no " + limbs + " " + std::to_string(i));
  if (walk.frames < 1) throw std::invalid_argument(std::string(what) + ": walk '" + walk.source + "' has no frames");
  return tips[i];
}

}  // namespace

double foot_lift(const Clip& walk, int foot) {
  limb_tip(walk, walk.rig.layout.leg_tips, foot, "foot_lift", "feet");
  const FootPoints points = foot_points(walk.rig, foot);
  std::vector<double> h(walk.frames);
  for (int f = 0; f < walk.frames; ++f) h[f] = walk.pos(f, lowest_foot_joint(walk, points, f)).y();
  return range_98_2(std::move(h));
}

std::vector<double> hand_ahead(const Clip& walk, int arm) {
  const int tip = limb_tip(walk, walk.rig.layout.arm_tips, arm, "arm_swing", "arms");
  const int hub = walk.rig.layout.hub;
  std::vector<double> z(walk.frames);
  for (int f = 0; f < walk.frames; ++f) z[f] = walk.pos(f, tip).z() - walk.pos(f, hub).z();
  return z;
}

double arm_swing(const Clip& walk, int arm) { return range_98_2(hand_ahead(walk, arm)); }

FootContacts foot_contacts(const Clip& clip, const GaitOptions& o) {
  o.check();
  const RigLayout& L = clip.rig.layout;
  FootContacts fc;
  const int F = clip.frames;
  for (std::size_t leg = 0; leg < L.leg_tips.size(); ++leg) {
    // the foot: its ball, toe tip and ankle (foot_points)
    const FootPoints points = foot_points(clip.rig, static_cast<int>(leg));
    std::vector<double> h(F);
    std::vector<int> low_joint(F);
    for (int f = 0; f < F; ++f) {
      low_joint[f] = lowest_foot_joint(clip, points, f);
      h[f] = clip.pos(f, low_joint[f]).y();
    }
    // the floor under the foot: its lowest level within a second either side (stairs and
    // uneven ground, as in CMU subjects 03 and 35, have no single floor)
    const int w = std::max(1, static_cast<int>(std::lround(clip.fps)));
    std::vector<bool> planted(F, false);
    for (int f = 0; f < F; ++f) {
      const double floor = *std::min_element(h.begin() + std::max(0, f - w), h.begin() + std::min(F, f + w + 1));
      const int j = low_joint[f];
      const int f0 = std::max(f - 1, 0), f1 = std::min(f + 1, F - 1);
      Vec3 d = clip.pos(f1, j) - clip.pos(f0, j);
      d.y() = 0;
      const double speed = f1 > f0 ? d.norm() * clip.fps / (f1 - f0) : 0.0;
      planted[f] = h[f] - floor < o.contact_height && speed < o.contact_speed;
    }
    // close gaps shorter than a swing can be (heel strike to foot flat, or a sliver of
    // slide, splits a stance in two), then drop runs too short to be a stance
    const int max_gap = std::max(1, static_cast<int>(std::lround(o.min_swing_seconds * clip.fps)));
    for (int f = 0; f < F;) {
      if (planted[f]) {
        ++f;
        continue;
      }
      int e = f;
      while (e < F && !planted[e]) ++e;
      if (f > 0 && e < F && e - f < max_gap) std::fill(planted.begin() + f, planted.begin() + e, true);
      f = e;
    }
    std::vector<int> strikes;
    for (int f = 0; f < F;) {
      if (!planted[f]) {
        ++f;
        continue;
      }
      int e = f;
      while (e < F && planted[e]) ++e;
      if (e - f < o.min_contact_frames)
        std::fill(planted.begin() + f, planted.begin() + e, false);
      else if (f > 0)  // a contact already under way at frame 0 has no known start
        strikes.push_back(f);
      f = e;
    }
    fc.planted.push_back(std::move(planted));
    fc.strikes.push_back(std::move(strikes));
    fc.height.push_back(std::move(h));
  }
  return fc;
}

std::vector<GaitCycle> find_cycles(const Clip& clip, const GaitOptions& o) {
  const FootContacts fc = foot_contacts(clip, o);
  std::vector<GaitCycle> out;
  if (fc.strikes.size() < 2) return out;
  const int hub = clip.rig.layout.hub;  // not joint 0: a ground helper may stay put
  const auto& left = fc.strikes[0];
  const auto& right = fc.strikes[1];
  for (std::size_t k = 0; k + 1 < left.size(); ++k) {
    GaitCycle c;
    c.start = left[k];
    c.end = left[k + 1];
    c.seconds = (c.end - c.start) / clip.fps;
    if (c.seconds < o.min_cycle_seconds || c.seconds > o.max_cycle_seconds) continue;
    if (std::none_of(right.begin(), right.end(), [&](int s) { return s > c.start && s < c.end; })) continue;
    Vec3 d = clip.pos(c.end, hub) - clip.pos(c.start, hub);
    d.y() = 0;
    c.stride = d.norm();
    if (c.stride < o.min_stride) continue;
    const int mid = (c.start + c.end) / 2;
    Vec3 d1 = clip.pos(mid, hub) - clip.pos(c.start, hub), d2 = clip.pos(c.end, hub) - clip.pos(mid, hub);
    d1.y() = d2.y() = 0;
    double turn = std::abs(ground_angle(d2) - ground_angle(d1));
    if (turn > 180) turn = 360 - turn;
    c.turn_degrees = turn;
    if (turn > o.max_turn_degrees) continue;
    c.events = cycle_events(fc, c);
    out.push_back(c);
  }
  return out;
}

double cycle_source_frame(const GaitCycle& cycle, int t, int T, const std::vector<double>* phases) {
  if (!phases || phases->size() != kCycleEvents || cycle.events.size() != kCycleEvents)
    return cycle.start + t * static_cast<double>(cycle.end - cycle.start) / T;
  const double u = static_cast<double>(t) / T;
  double v = u;
  {
    // piecewise linear through (0, 0), (phases[k], events[k]), (1, 1)
    double t0 = 0, s0 = 0;
    for (int k = 0; k <= kCycleEvents; ++k) {
      const double t1 = k < kCycleEvents ? (*phases)[k] : 1.0, s1 = k < kCycleEvents ? cycle.events[k] : 1.0;
      if (u <= t1 || k == kCycleEvents) {
        v = t1 > t0 ? s0 + (u - t0) / (t1 - t0) * (s1 - s0) : s0;
        break;
      }
      t0 = t1, s0 = s1;
    }
  }
  return cycle.start + v * static_cast<double>(cycle.end - cycle.start);
}

std::vector<double> mean_events(const std::vector<GaitCycle>& cycles) {
  std::vector<double> sum(kCycleEvents, 0.0);
  int n = 0;
  for (const GaitCycle& c : cycles)
    if (c.events.size() == kCycleEvents) {
      for (int k = 0; k < kCycleEvents; ++k) sum[k] += c.events[k];
      ++n;
    }
  if (n == 0) return {};
  for (double& v : sum) v /= n;
  return sum;
}

Clip cycle_clip(const Clip& clip, const GaitCycle& cycle, int T, int index, const std::vector<double>* phases) {
  if (T < 2) throw std::invalid_argument("a cycle needs at least two frames");
  if (T > limits::kMaxCycleFrames || static_cast<std::int64_t>(T) * clip.rig.size() > limits::kMaxPoses)
    throw std::invalid_argument("a gait cycle of " + std::to_string(T) + " frames (--frames, --gait-cycles) on a rig of " +
                                std::to_string(clip.rig.size()) + " joints: more than the " +
                                std::to_string(limits::kMaxCycleFrames) + " frames or " +
                                std::to_string(limits::kMaxPoses) + " poses anyrig holds (docs/LIMITS.md)");
  Clip c;
  c.source = clip.source + "#cycle" + std::to_string(index);
  c.subject = clip.subject;
  c.rig = clip.rig;
  c.frames = T;
  c.fps = T / cycle.seconds;
  const int n = clip.rig.skeleton.size();
  c.position.resize(static_cast<std::size_t>(T) * n);
  c.rotation.resize(static_cast<std::size_t>(T) * n);
  const int hub = clip.rig.layout.hub;
  const Vec3 start = clip.pos(cycle.start, hub);
  Vec3 travel = clip.pos(cycle.end, hub) - start;
  travel.y() = 0;
  const double yaw = -ground_angle(travel);
  c.heading_degrees = clip.heading_degrees + yaw;
  const Mat3 H = axis_rotation(1, yaw);
  for (int t = 0; t < T; ++t) {
    const double s = cycle_source_frame(cycle, t, T, phases);
    for (int j = 0; j < n; ++j) {
      Vec3 p = clip.pos_at(s, j);
      p.x() -= start.x();
      p.z() -= start.z();
      c.position[static_cast<std::size_t>(t) * n + j] = H * p;
      Vec3 r = clip.rot_at(s, j);
      if (j == 0) {  // the root's world rotation turns with the heading
        const Mat3 R = H * euler_to_matrix(r.data(), canonical_order());
        const Vec3 hint = t > 0 ? c.rotation[static_cast<std::size_t>(t - 1) * n] : r;
        matrix_to_euler(R, canonical_order(), r.data(), hint.data());
      }
      c.rotation[static_cast<std::size_t>(t) * n + j] = r;
    }
  }
  return c;
}

}  // namespace anyrig

namespace anyrig {

std::vector<Clip> walking_cycles(const std::vector<Clip>& clips, int frames, const GaitOptions& options,
                                 std::vector<std::string>* skipped, std::vector<double>* seconds) {
  std::vector<Clip> out;
  for (const Clip& c : clips) {
    const auto cycles = find_cycles(c, options);
    if (cycles.empty() && skipped) skipped->push_back(c.source);
    for (std::size_t i = 0; i < cycles.size(); ++i) {
      out.push_back(cycle_clip(c, cycles[i], frames, static_cast<int>(i)));
      if (seconds) seconds->push_back(cycles[i].seconds);
    }
  }
  return out;
}

}  // namespace anyrig

namespace anyrig {

std::vector<Clip> phase_aligned_cycles(const std::vector<Clip>& clips, int frames, const GaitOptions& options,
                                       std::vector<double>* phases, std::vector<std::string>* skipped,
                                       std::vector<double>* seconds, std::vector<GaitCycle>* cut) {
  std::vector<std::vector<GaitCycle>> per_clip;
  std::vector<GaitCycle> all;
  for (const Clip& c : clips) {
    per_clip.push_back(find_cycles(c, options));
    all.insert(all.end(), per_clip.back().begin(), per_clip.back().end());
  }
  std::vector<double> own;
  std::vector<double>& target = phases ? *phases : own;
  if (target.empty()) target = mean_events(all);
  std::vector<Clip> out;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const auto& cycles = per_clip[i];
    if (cycles.empty() && skipped) skipped->push_back(clips[i].source);
    for (std::size_t k = 0; k < cycles.size(); ++k) {
      out.push_back(cycle_clip(clips[i], cycles[k], frames, static_cast<int>(k), &target));
      if (seconds) seconds->push_back(cycles[k].seconds);
      if (cut) cut->push_back(cycles[k]);
    }
  }
  return out;
}

std::vector<double> stance_schedule(const std::vector<Clip>& clips, int T, const GaitOptions& options,
                                    const std::vector<double>* phases) {
  if (T < 2) throw std::invalid_argument("a stance schedule needs at least two frames");
  std::vector<double> share(2 * static_cast<std::size_t>(T), 0.0);
  int count = 0;
  for (const Clip& c : clips) {
    const std::vector<GaitCycle> cycles = find_cycles(c, options);
    if (cycles.empty()) continue;
    const FootContacts fc = foot_contacts(c, options);
    for (const GaitCycle& cy : cycles) {
      for (int t = 0; t < T; ++t) {
        const double s = cycle_source_frame(cy, t, T, phases);
        const int f = std::clamp(static_cast<int>(std::lround(s)), 0, c.frames - 1);
        for (int l = 0; l < 2; ++l)
          if (fc.planted[l][f]) share[static_cast<std::size_t>(l) * T + t] += 1;
      }
      ++count;
    }
  }
  if (count == 0) return {};
  for (double& v : share) v /= count;
  return share;
}

}  // namespace anyrig

namespace anyrig {

namespace {

std::vector<double> stride_signal(const Clip& c) {
  const RigLayout& L = c.rig.layout;
  std::vector<double> s(c.frames, 0.0);
  if (L.leg_tips.size() < 2) return s;
  for (int f = 0; f < c.frames; ++f) s[f] = c.pos(f, L.leg_tips[0]).z() - c.pos(f, L.leg_tips[1]).z();
  return s;
}

}  // namespace

int xcorr_lag(const Clip& reference, const Clip& clip, int T) {
  if (T < 2 || reference.frames < T || clip.frames < T)
    throw std::invalid_argument("xcorr_lag: both clips need at least " + std::to_string(T) + " frames");
  const std::vector<double> r = stride_signal(reference), c = stride_signal(clip);
  auto centred = [](const double* x, int n, std::vector<double>& out) {
    double m = 0;
    for (int i = 0; i < n; ++i) m += x[i];
    m /= n;
    out.assign(n, 0.0);
    double ss = 0;
    for (int i = 0; i < n; ++i) out[i] = x[i] - m, ss += out[i] * out[i];
    return std::sqrt(ss);
  };
  std::vector<double> a, b;
  const double na = centred(r.data(), T, a);
  int best = 0;
  double best_score = -2;
  for (int lag = 0; lag + T <= clip.frames; ++lag) {
    const double nb = centred(c.data() + lag, T, b);
    double dot = 0;
    for (int i = 0; i < T; ++i) dot += a[i] * b[i];
    const double score = na > 0 && nb > 0 ? dot / (na * nb) : -1;
    if (score > best_score) best_score = score, best = lag;
  }
  return best;
}

int xcorr_frames(const std::vector<Clip>& clips, double fps) {
  int shortest = 1 << 30;
  for (const Clip& c : clips) shortest = std::min(shortest, c.frames);
  const int T = shortest - static_cast<int>(std::lround(kXcorrLagSeconds * fps));
  if (T < 2)
    throw InputError("--align xcorr: the shortest clip (" + std::to_string(shortest) +
                     " frames) leaves no room for a lag; give --frames");
  return T;
}

std::vector<Clip> xcorr_aligned(const std::vector<Clip>& clips, const Clip& reference, int T) {
  std::vector<Clip> out;
  out.reserve(clips.size());
  for (const Clip& c : clips) {
    const int lag = xcorr_lag(reference, c, T);
    const int n = c.rig.skeleton.size();
    Clip w = c;
    w.frames = T;
    w.position.assign(c.position.begin() + static_cast<std::size_t>(lag) * n, c.position.begin() + static_cast<std::size_t>(lag + T) * n);
    w.rotation.assign(c.rotation.begin() + static_cast<std::size_t>(lag) * n, c.rotation.begin() + static_cast<std::size_t>(lag + T) * n);
    const int hub = c.rig.layout.hub;
    const Vec3 start = w.position[hub];
    for (Vec3& p : w.position) p.x() -= start.x(), p.z() -= start.z();
    out.push_back(std::move(w));
  }
  return out;
}

}  // namespace anyrig
