#include "rig_edit.hpp"

#include <stdexcept>
#include <utility>
#include <vector>

namespace anyrig::testing {

namespace {

// A rig taken apart: each joint with its channel values over every frame, and its children;
// edited, then put back together depth-first.
struct Node {
  Joint joint;
  std::vector<std::vector<double>> values;  ///< [channel][frame]
  std::vector<int> kids;                    ///< node indices
  bool removed = false;
};

struct Tree {
  std::vector<Node> nodes;
  int frames = 0;
  double frame_time = 1.0 / 30.0;

  explicit Tree(const BvhFile& f) : frames(f.motion.frames), frame_time(f.motion.frame_time) {
    const Skeleton& s = f.skeleton;
    nodes.resize(s.size());
    for (int j = 0; j < s.size(); ++j) {
      Node& n = nodes[j];
      n.joint = s.joints[j];
      n.kids = s.joints[j].children;
      n.values.assign(n.joint.channels.size(), std::vector<double>(frames));
      for (std::size_t c = 0; c < n.joint.channels.size(); ++c)
        for (int t = 0; t < frames; ++t) n.values[c][t] = f.motion.frame(t)[n.joint.first_channel + c];
    }
  }

  int find(const std::string& name) const {
    for (std::size_t j = 0; j < nodes.size(); ++j)
      if (!nodes[j].removed && nodes[j].joint.name == name) return static_cast<int>(j);
    throw std::invalid_argument("rig_edit: no joint named '" + name + "'");
  }

  // The value a channel holds when it does not move the joint: zero rotation, the OFFSET.
  std::vector<double> rest_values(const Joint& j, ChannelType c) const {
    return std::vector<double>(frames, is_position(c) ? j.offset[channel_axis(c)] : 0.0);
  }

  void write(BvhFile& f) const {
    Skeleton s;
    std::vector<const Node*> order;
    std::vector<int> parent_of;
    std::vector<std::pair<int, int>> stack{{0, -1}};  // node, new parent index
    while (!stack.empty()) {
      const auto [node, parent] = stack.back();
      stack.pop_back();
      const int index = static_cast<int>(order.size());
      order.push_back(&nodes[node]);
      parent_of.push_back(parent);
      for (auto it = nodes[node].kids.rbegin(); it != nodes[node].kids.rend(); ++it)
        if (!nodes[*it].removed) stack.push_back({*it, index});
    }
    int channel = 0;
    for (std::size_t k = 0; k < order.size(); ++k) {
      Joint j = order[k]->joint;
      j.parent = parent_of[k];
      j.children.clear();
      j.first_channel = channel;
      channel += static_cast<int>(j.channels.size());
      if (j.parent >= 0) s.joints[j.parent].children.push_back(static_cast<int>(k));
      s.joints.push_back(std::move(j));
    }
    Motion m;
    m.frames = frames;
    m.channels = channel;
    m.frame_time = frame_time;
    m.values.assign(static_cast<std::size_t>(frames) * channel, 0.0);
    for (std::size_t k = 0; k < order.size(); ++k)
      for (std::size_t c = 0; c < order[k]->values.size(); ++c)
        for (int t = 0; t < frames; ++t) m.frame(t)[s.joints[k].first_channel + c] = order[k]->values[c][t];
    s.index_topology();
    f.skeleton = std::move(s);
    f.motion = std::move(m);
  }
};

std::vector<ChannelType> channel_list(int channels) {
  using C = ChannelType;
  if (channels == 0) return {};
  if (channels == 3) return {C::Zrotation, C::Xrotation, C::Yrotation};
  if (channels == 6) return {C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation};
  throw std::invalid_argument("rig_edit: 0, 3 or 6 channels, not " + std::to_string(channels));
}

}  // namespace

void add_chain(BvhFile& file, const std::string& parent, const std::string& name, int joints, const Vec3& bone,
               int channels) {
  Tree t(file);
  int at = t.find(parent);
  const std::vector<ChannelType> list = channel_list(channels);
  for (int k = 1; k <= joints; ++k) {
    Node n;
    n.joint.name = name + std::to_string(k);
    n.joint.offset = bone;
    n.joint.channels = list;
    for (ChannelType c : list) n.values.push_back(t.rest_values(n.joint, c));
    if (k == joints) n.joint.has_end_site = true, n.joint.end_site = bone;
    t.nodes.push_back(std::move(n));
    const int index = static_cast<int>(t.nodes.size()) - 1;
    t.nodes[at].kids.push_back(index);
    t.nodes[at].joint.has_end_site = false;  // BVH gives a joint with children no End Site
    at = index;
  }
  t.write(file);
}

void cut_bone(BvhFile& file, const std::string& joint, const std::string& name, double t) {
  Tree tree(file);
  const int j = tree.find(joint);
  if (j == 0) throw std::invalid_argument("rig_edit: the root's bone cannot be cut");
  if (!(t > 0 && t < 1)) throw std::invalid_argument("rig_edit: a cut between 0 and 1");
  int parent = -1;
  for (std::size_t p = 0; p < tree.nodes.size(); ++p)
    for (int& k : tree.nodes[p].kids)
      if (k == j) parent = static_cast<int>(p);
  Node n;
  n.joint.name = name;
  n.joint.offset = t * tree.nodes[j].joint.offset;
  n.joint.channels = channel_list(3);
  for (ChannelType c : n.joint.channels) n.values.push_back(tree.rest_values(n.joint, c));
  n.kids = {j};
  tree.nodes[j].joint.offset *= 1 - t;
  for (std::size_t c = 0; c < tree.nodes[j].joint.channels.size(); ++c)  // a position channel keeps the new OFFSET
    if (is_position(tree.nodes[j].joint.channels[c]))
      for (double& v : tree.nodes[j].values[c]) v *= 1 - t;
  tree.nodes.push_back(std::move(n));
  for (int& k : tree.nodes[parent].kids)
    if (k == j) k = static_cast<int>(tree.nodes.size()) - 1;
  tree.write(file);
}

void remove_subtree(BvhFile& file, const std::string& joint) {
  Tree t(file);
  const int j = t.find(joint);
  if (j == 0) throw std::invalid_argument("rig_edit: the root cannot be removed");
  std::vector<int> stack{j};
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    t.nodes[k].removed = true;
    for (int c : t.nodes[k].kids) stack.push_back(c);
  }
  for (Node& n : t.nodes) {
    if (n.removed) continue;
    bool any = false, had = false;
    for (int c : n.kids) any |= !t.nodes[c].removed, had |= c == j;
    if (had && !any) n.joint.has_end_site = true, n.joint.end_site = t.nodes[j].joint.offset;
  }
  t.write(file);
}

void rename_with_prefix(BvhFile& file, const std::string& prefix) {
  for (Joint& j : file.skeleton.joints) j.name = prefix + j.name;
}

void set_channels(BvhFile& file, int channels) {
  if (channels != 3 && channels != 6) throw std::invalid_argument("rig_edit: 3 or 6 channels, not " + std::to_string(channels));
  Tree t(file);
  for (std::size_t k = 0; k < t.nodes.size(); ++k) {
    Node& n = t.nodes[k];
    if (n.removed) continue;
    std::vector<ChannelType> list;
    std::vector<std::vector<double>> values;
    if (channels == 6 || k == 0)
      for (ChannelType c : {ChannelType::Xposition, ChannelType::Yposition, ChannelType::Zposition}) {
        list.push_back(c);
        std::vector<double> v = t.rest_values(n.joint, c);
        for (std::size_t i = 0; i < n.joint.channels.size(); ++i)
          if (n.joint.channels[i] == c) v = n.values[i];
        values.push_back(std::move(v));
      }
    const bool had_rotation = n.joint.rotation_channel_count() > 0;
    for (std::size_t i = 0; i < n.joint.channels.size(); ++i)
      if (is_rotation(n.joint.channels[i])) list.push_back(n.joint.channels[i]), values.push_back(n.values[i]);
    if (!had_rotation)
      for (ChannelType c : channel_list(3)) list.push_back(c), values.push_back(t.rest_values(n.joint, c));
    n.joint.channels = std::move(list);
    n.values = std::move(values);
  }
  t.write(file);
}

}  // namespace anyrig::testing
