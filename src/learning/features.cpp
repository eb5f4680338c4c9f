#include "learning/features.hpp"

#include <sstream>
#include <stdexcept>

#include "core/error.hpp"

namespace anyrig {

FeatureSet FeatureSet::parse(const std::string& list) {
  FeatureSet f{false, false, false, false, false};
  std::stringstream ss(list);
  std::string word;
  int n = 0;
  while (std::getline(ss, word, ',')) {
    if (word == "position") f.position = true;
    else if (word == "offset") f.offset = true;
    else if (word == "depth") f.depth = true;
    else if (word == "children") f.children = true;
    else if (word == "curve") f.curve = true;
    else if (word == "all") f.position = f.offset = f.depth = f.children = true;
    else
      throw std::invalid_argument("unknown feature '" + word +
                                  "' (expected position, offset, depth, children, curve or all)");
    ++n;
  }
  if (n == 0 || (f.rig_count() == 0 && !f.curve))
    throw std::invalid_argument("the feature list is empty");
  return f;
}

std::string FeatureSet::to_string() const {
  std::string s;
  auto add = [&](bool on, const char* w) {
    if (!on) return;
    if (!s.empty()) s += ',';
    s += w;
  };
  add(position, "position");
  add(offset, "offset");
  add(depth, "depth");
  add(children, "children");
  add(curve, "curve");
  return s;
}

int FeatureSet::rig_count() const {
  return (position ? 3 : 0) + (offset ? 3 : 0) + (depth ? 1 : 0) + (children ? 1 : 0);
}

RowMatrix rig_features(const Rig& rig, const FeatureSet& set) {
  const Skeleton& s = rig.skeleton;
  const Reference& ref = rig.reference;
  RowMatrix x(s.size(), set.rig_count());
  // With the canonical reference, depth counts from the hub (a ground helper or scene node
  // above the hips, as on Bandai Namco, LaFAN1 and Reallusion rigs, does not shift it).
  const int hub = ref.source == "canonical" ? rig.layout.hub : -1;
  const int base = hub >= 0 ? s.depth(hub) : 0;
  for (int j = 0; j < s.size(); ++j) {
    int c = 0;
    const Vec3& p = ref.joints[j];
    if (set.position) x(j, c++) = p.x(), x(j, c++) = p.y(), x(j, c++) = p.z();
    if (set.offset) {
      const int parent = rig.layout.body_parent(s, j);  // a segment's bone is its body parent's
      // with the canonical reference the hub is the root of the body: no offset above it
      const bool body_root = hub >= 0 && s.depth(j) <= base;
      const Vec3 o = parent < 0 || body_root ? Vec3::Zero() : Vec3(p - ref.joints[parent]);
      x(j, c++) = o.x(), x(j, c++) = o.y(), x(j, c++) = o.z();
    }
    if (set.depth) x(j, c++) = std::max(0, s.depth(j) - rig.layout.segments_above(s, j) - base);
    if (set.children) x(j, c++) = static_cast<double>(body_children(s, rig.layout, j));
  }
  return x;
}

std::vector<int> body_joints(const Rig& rig) {
  std::vector<int> out;
  for (int j = 0; j < rig.size(); ++j)
    if (rig.layout.body(j)) out.push_back(j);
  return out;
}

RowMatrix select_rows(const RowMatrix& m, const std::vector<int>& joints) {
  if (static_cast<Eigen::Index>(joints.size()) == m.rows()) return m;  // every joint, in order
  RowMatrix out(static_cast<Eigen::Index>(joints.size()), m.cols());
  for (std::size_t r = 0; r < joints.size(); ++r) out.row(static_cast<Eigen::Index>(r)) = m.row(joints[r]);
  return out;
}

RowMatrix clip_targets(const Clip& clip, int T) {
  if (clip.frames < T)
    throw InputError(clip.source, 0, "the clip has " + std::to_string(clip.frames) +
                                         " frames at 30 fps, fewer than the " + std::to_string(T) + " needed");
  const int n = clip.rig.skeleton.size();
  RowMatrix y(n, kChannels * T);
  for (int j = 0; j < n; ++j)
    for (int t = 0; t < T; ++t) {
      const Vec3& p = clip.pos(t, j);
      const Vec3& r = clip.rot(t, j);
      for (int a = 0; a < 3; ++a) {
        y(j, target_index(a, t, T)) = p[a];
        y(j, target_index(3 + a, t, T)) = r[a];
      }
    }
  return y;
}

JointTable build_joint_table(const std::vector<Clip>& clips, const FeatureSet& set, int T) {
  JointTable table;
  table.frames = T;
  table.features = set;
  int rows = 0;
  std::vector<std::vector<int>> body(clips.size());
  for (std::size_t ci = 0; ci < clips.size(); ++ci) {
    body[ci] = body_joints(clips[ci].rig);
    rows += static_cast<int>(body[ci].size());
  }
  table.rig.resize(rows, set.rig_count());
  table.targets.resize(rows, kChannels * T);
  if (set.curve) table.curve.resize(rows, 3 * T);
  int r = 0;
  for (std::size_t ci = 0; ci < clips.size(); ++ci) {
    const Clip& c = clips[ci];
    const int n = static_cast<int>(body[ci].size());
    table.rig.middleRows(r, n) = select_rows(rig_features(c.rig, set), body[ci]);
    table.targets.middleRows(r, n) = select_rows(clip_targets(c, T), body[ci]);
    if (set.curve) table.curve.middleRows(r, n) = table.targets.block(r, 0, n, 3 * T);
    for (int j : body[ci]) {
      table.clip.push_back(static_cast<int>(ci));
      table.joint.push_back(j);
      table.depth.push_back(c.rig.skeleton.depth(j));
    }
    r += n;
  }
  return table;
}

Standardiser Standardiser::fit(const RowMatrix& x) {
  Standardiser s;
  const double rows = std::max<Eigen::Index>(x.rows(), 1);
  s.mean = x.colwise().sum() / rows;
  s.sd.resize(x.cols());
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    const double v = (x.col(c).array() - s.mean(c)).square().sum() / rows;
    s.sd(c) = v > 1e-24 ? std::sqrt(v) : 1.0;
  }
  return s;
}

RowMatrix Standardiser::apply(const RowMatrix& x) const {
  RowMatrix out = x;
  for (Eigen::Index r = 0; r < x.rows(); ++r) out.row(r) = (x.row(r) - mean).cwiseQuotient(sd);
  return out;
}

}  // namespace anyrig
