#include "learning/walk_targets.hpp"

#include <stdexcept>

namespace anyrig {

std::vector<Clip> walk_cycles(const std::vector<Clip>& clips, int frames, const GaitOptions& options,
                              std::vector<std::string>* skipped, std::vector<double>* seconds,
                              std::vector<Vec3>* hub_path) {
  std::vector<Clip> cycles = walking_cycles(clips, frames, options, skipped, seconds);
  to_walk_targets(cycles, hub_path);
  return cycles;
}

void to_walk_targets(std::vector<Clip>& cycles, std::vector<Vec3>* hub_path) {
  const int frames = cycles.empty() ? 0 : cycles.front().frames;
  std::vector<Vec3> sum(frames, Vec3::Zero()), one;
  for (Clip& c : cycles) {
    if (c.frames != frames) throw std::invalid_argument("to_walk_targets: cycles of one length");
    to_parent_relative(c.rig, c.position, c.frames, &one);
    for (int t = 0; t < frames; ++t) sum[t] += one[t];
  }
  if (hub_path) {
    *hub_path = sum;
    for (Vec3& p : *hub_path) p /= std::max<std::size_t>(cycles.size(), 1);
  }
}

void to_parent_relative(const Rig& rig, std::vector<Vec3>& P, int frames, std::vector<Vec3>* hub_path) {
  const int n = rig.size();
  if (P.size() != static_cast<std::size_t>(frames) * n) throw std::invalid_argument("to_parent_relative: frames x joints");
  const Skeleton& s = rig.skeleton;
  const int hub = rig.layout.hub;
  if (hub_path) hub_path->resize(frames);
  for (int f = 0; f < frames; ++f) {
    Vec3* row = P.data() + static_cast<std::size_t>(f) * n;
    for (int j = n - 1; j >= 0; --j) {  // children before parents: parents still absolute
      if (j == hub) continue;
      const int p = s.joints[j].parent;
      row[j] -= s.in_subtree(hub, j) ? row[p] : row[hub];
    }
    if (hub_path) (*hub_path)[f] = row[hub];
    row[hub] = Vec3::Zero();
  }
}

void from_parent_relative(const Rig& rig, std::vector<Vec3>& P, int frames, const std::vector<Vec3>& hub_path) {
  const int n = rig.size();
  if (P.size() != static_cast<std::size_t>(frames) * n || hub_path.size() != static_cast<std::size_t>(frames))
    throw std::invalid_argument("from_parent_relative: frames x joints and one hub position a frame");
  const Skeleton& s = rig.skeleton;
  const int hub = rig.layout.hub;
  for (int f = 0; f < frames; ++f) {
    Vec3* row = P.data() + static_cast<std::size_t>(f) * n;
    row[hub] = hub_path[f];
    for (int j = 0; j < n; ++j)  // parents before children
      if (j != hub && s.in_subtree(hub, j)) row[j] += row[s.joints[j].parent];
    for (int j = 0; j < n; ++j)
      if (!s.in_subtree(hub, j)) row[j] += row[hub];
  }
}

}  // namespace anyrig
