// Joint and Skeleton helpers: channel names, rotation orders, depth, paths, look-up by name.
#include "rig/skeleton.hpp"

#include <stdexcept>
#include <utility>

namespace anyrig {

const char* channel_name(ChannelType c) {
  switch (c) {
    case ChannelType::Xposition: return "Xposition";
    case ChannelType::Yposition: return "Yposition";
    case ChannelType::Zposition: return "Zposition";
    case ChannelType::Xrotation: return "Xrotation";
    case ChannelType::Yrotation: return "Yrotation";
    case ChannelType::Zrotation: return "Zrotation";
  }
  return "?";
}

bool Joint::has_position_channels() const {
  for (ChannelType c : channels)
    if (is_position(c)) return true;
  return false;
}

int Joint::rotation_channel_count() const {
  int n = 0;
  for (ChannelType c : channels)
    if (is_rotation(c)) ++n;
  return n;
}

std::vector<int> Joint::rotation_axes() const {
  std::vector<int> axes;
  for (ChannelType c : channels)
    if (is_rotation(c)) axes.push_back(channel_axis(c));
  return axes;
}

std::string Joint::rotation_order() const {
  std::string order;
  for (ChannelType c : channels)
    if (is_rotation(c)) order.push_back(static_cast<char>('X' + channel_axis(c)));
  return order;
}

int Skeleton::channel_count() const {
  int n = 0;
  for (const Joint& j : joints) n += static_cast<int>(j.channels.size());
  return n;
}

static void check_index(const Skeleton& s, int j, const char* what) {
  if (j < 0 || j >= s.size())
    throw std::out_of_range(std::string("Skeleton::") + what + ": joint index " + std::to_string(j) +
                            " out of range (" + std::to_string(s.size()) + " joints)");
}

bool Skeleton::in_subtree(int top, int j) const {
  if (j >= 0) check_index(*this, j, "in_subtree");  // j = -1 (no joint) is below nothing
  if (topology_indexed()) return j >= 0 && top >= 0 && top <= j && j < end_[top];
  // Bounded by the joint count, as depth() is.
  for (int steps = 0; j >= 0 && steps <= size(); j = joints[j].parent, ++steps)
    if (j == top) return true;
  return false;
}

int Skeleton::depth(int j) const {
  check_index(*this, j, "depth");
  if (topology_indexed()) return depth_[j];
  int d = 0;
  // Bounded by the joint count so that a malformed parent chain cannot loop forever.
  for (int p = joints[j].parent; p >= 0 && d <= size(); p = joints[p].parent) ++d;
  return d;
}

int Skeleton::subtree_end(int j) const {
  check_index(*this, j, "subtree_end");
  if (topology_indexed()) return end_[j];
  const int base = depth(j);
  int e = j + 1;
  while (e < size() && depth(e) > base) ++e;
  return e;
}

void Skeleton::index_topology() {
  depth_.clear();
  end_.clear();
  const int n = size();
  if (n == 0 || joints[0].parent != -1) return;
  // Depth-first storage: each joint's parent is on the path from the root to the joint
  // before it. `path` is that path; a joint whose parent is not on it is out of order.
  std::vector<int> depth(n, 0), end(n, 0), path{0};
  for (int j = 1; j < n; ++j) {
    const int p = joints[j].parent;
    if (p < 0 || p >= j) return;
    while (!path.empty() && path.back() != p) {
      end[path.back()] = j;
      path.pop_back();
    }
    if (path.empty()) return;
    depth[j] = depth[p] + 1;
    path.push_back(j);
  }
  for (int j : path) end[j] = n;
  depth_ = std::move(depth);
  end_ = std::move(end);
}

std::string Skeleton::path(int j) const {
  check_index(*this, j, "path");
  std::vector<int> chain;
  for (int p = j; p >= 0 && static_cast<int>(chain.size()) <= size(); p = joints[p].parent)
    chain.push_back(p);
  std::string out;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    if (!out.empty()) out.push_back('/');
    out += joints[*it].name;
  }
  return out;
}

int Skeleton::find(const std::string& name) const {
  for (int i = 0; i < size(); ++i)
    if (joints[i].name == name) return i;
  return -1;
}

}  // namespace anyrig
