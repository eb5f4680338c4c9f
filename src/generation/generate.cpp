#include "generation/generate.hpp"
#include "learning/walk_targets.hpp"

#include <stdexcept>

namespace anyrig {

void GenerateOptions::check() const {
  if (frames < 0) throw std::invalid_argument("--frames must be positive");
}

Motion curves_to_motion(const Rig& r, const RowMatrix& curves, int T, double fps,
                        const GenerateOptions& options) {
  const Skeleton& rig = r.skeleton;
  const Reference& ref = r.reference;
  options.check();
  if (curves.rows() != rig.size() || curves.cols() != kChannels * T)
    throw std::invalid_argument("curves_to_motion: curves do not match the rig and T");
  const int frames = options.frames > 0 ? options.frames : T;
  Motion m;
  m.frames = frames;
  m.channels = rig.channel_count();
  m.frame_time = 1.0 / fps;
  m.values.assign(static_cast<std::size_t>(frames) * m.channels, 0.0);
  auto at = [&](int j, int channel, int t) { return curves(j, target_index(channel, t, T)); };
  // Root travel per repetition of the T-frame cycle, for frames beyond T.
  Vec3 per_cycle = Vec3::Zero();
  if (T >= 2)
    for (int a : {0, 2}) per_cycle[a] = at(0, a, T - 1) - at(0, a, 0) + (at(0, a, T - 1) - at(0, a, T - 2));
  std::vector<double> prev(m.channels, 0.0);
  for (int f = 0; f < frames; ++f) {
    const int t = f % T;
    const int cycle = f / T;
    double* out = m.frame(f);
    for (int j = 0; j < rig.size(); ++j) {
      const Joint& joint = rig.joints[j];
      if (joint.channels.empty()) continue;
      // position channels: the root travels, the others keep their OFFSET
      Vec3 pos = joint.offset;
      if (j == 0) {
        for (int a = 0; a < 3; ++a) pos[a] = (at(0, a, t) - at(0, a, 0) * (a != 1)) / ref.scale;
        pos += cycle * per_cycle / ref.scale;
      }
      if (joint.rotation_channel_count() > 0) {
        const double e[3] = {at(j, 3, t), at(j, 4, t), at(j, 5, t)};
        Mat3 R = euler_to_matrix(e, canonical_order());
        if (j == 0) R = R * ref.orient;
        set_local_rotation(joint, R, out, f > 0 ? prev.data() : nullptr);
      }
      for (std::size_t c = 0; c < joint.channels.size(); ++c) {
        const ChannelType ch = joint.channels[c];
        if (is_position(ch)) out[joint.first_channel + c] = pos[channel_axis(ch)];
      }
    }
    std::copy_n(out, m.channels, prev.begin());
  }
  return m;
}

std::vector<Vec3> predicted_positions(const RowMatrix& curves, int T) {
  const int n = static_cast<int>(curves.rows());
  if (curves.cols() != kChannels * T) throw std::invalid_argument("predicted_positions: curves do not match T");
  std::vector<Vec3> p(static_cast<std::size_t>(T) * n);
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < n; ++j)
      for (int a = 0; a < 3; ++a) p[static_cast<std::size_t>(t) * n + j][a] = curves(j, target_index(a, t, T));
  return p;
}

std::vector<Vec3> walk_positions(const Model& model, const Rig& rig, const RowMatrix& curves) {
  std::vector<Vec3> positions = predicted_positions(curves, model.frames);
  from_parent_relative(rig, positions, model.frames, model.hub_path);
  return positions;
}

Motion generate_walk(const Model& model, const Rig& rig, WalkOptions options, double fps) {
  if (model.method != Method::walk) throw std::invalid_argument("generate_walk needs a model trained with the walk method");
  options.fps = fps > 0 ? fps : model.fps;
  options.cycle_seconds = model.cycle_seconds;
  options.stance = model.stance;
  const RowMatrix curves = predict_curves(model, rig);
  return solve_walk(rig, walk_positions(model, rig, curves), model.frames, options);
}

Motion generate_motion(const Model& model, const Rig& rig, const GenerateOptions& options) {
  const RowMatrix curves = predict_curves(model, rig);
  return curves_to_motion(rig, curves, model.frames, model.fps, options);
}

}  // namespace anyrig
