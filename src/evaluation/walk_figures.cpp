#include "evaluation/walk_figures.hpp"

#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "evaluation/plot.hpp"
#include "learning/features.hpp"
#include "motion/gait.hpp"
#include "rig/limbs.hpp"

namespace anyrig {

RowMatrix phase_curves(const Clip& c, int T) {
  const int n = c.rig.size();
  RowMatrix m = RowMatrix::Zero(n, kChannels * T);
  for (int t = 0; t < T; ++t) {
    const double s = static_cast<double>(t) * c.frames / T;
    for (int j = 0; j < n; ++j) {
      const Vec3 p = c.pos_at(s, j);
      for (int a = 0; a < 3; ++a) m(j, target_index(a, t, T)) = p[a];
    }
  }
  return m;
}

std::vector<std::vector<double>> foot_heights(const Clip& c, int first, int count, const QualityOptions& options) {
  const RigLayout& L = c.rig.layout;
  std::vector<std::vector<double>> h(L.leg_tips.size());
  for (std::size_t l = 0; l < L.leg_tips.size(); ++l) {
    const FootPoints points = foot_points(c.rig, static_cast<int>(l));
    for (int f = first; f < std::min(c.frames, first + count); ++f)
      h[l].push_back(options.body_cm * c.pos(f, lowest_foot_joint(c, points, f)).y());
  }
  return h;
}

std::vector<std::vector<double>> hand_travel(const Clip& c, const QualityOptions& options) {
  std::vector<std::vector<double>> z;
  for (std::size_t a = 0; a < c.rig.layout.arm_tips.size(); ++a) {
    z.push_back(hand_ahead(c, static_cast<int>(a)));
    for (double& v : z.back()) v *= options.body_cm;
  }
  return z;
}

namespace {

// The left and right limbs' series, generated (solid) and real (dashed), each over its own
// time at its own rate.
void add_limbs(SeriesFigure& figure, const char* limb, const std::vector<std::vector<double>>& generated, double gen_fps,
               const std::vector<std::vector<double>>& real, double real_fps) {
  const char* side[] = {"left", "right"};
  for (std::size_t l = 0; l < generated.size() && l < real.size() && l < 2; ++l)
    for (const bool dashed : {false, true}) {
      const std::vector<double>& y = dashed ? real[l] : generated[l];
      SeriesFigure::Series s{std::string(dashed ? "real, " : "generated, ") + side[l] + " " + limb, {}, y,
                             static_cast<int>(l), dashed};
      for (std::size_t i = 0; i < y.size(); ++i) s.x.push_back(i / (dashed ? real_fps : gen_fps));
      figure.series.push_back(std::move(s));
    }
}

}  // namespace

std::vector<std::string> write_walk_figures(const WalkFigures& w, const Clip& truth,
                                            const std::vector<GaitCycle>& cycles, const Clip& one, const Clip& two) {
  if (cycles.empty()) throw InputError(truth.source, 0, "no straight walking cycle to draw");
  std::error_code ec;
  std::filesystem::create_directories(w.dir, ec);
  if (ec) throw InputError(w.dir, 0, "cannot make the folder: " + ec.message());
  const Clip real = cycle_clip(truth, cycles.front(), cycles.front().end - cycles.front().start, 0);
  PoseFigure pf;
  pf.title = "generated and real walk, one gait cycle, side view: " + w.stem;
  pf.subtitle = w.subtitle;
  for (const Joint& j : truth.rig.skeleton.joints) pf.parents.push_back(j.parent);
  pf.frames = 30;
  pf.truth = phase_curves(real, pf.frames);
  pf.predicted = phase_curves(one, pf.frames);
  pf.show = {0, 6, 12, 18, 24};
  pf.centre = truth.rig.layout.hub;
  pf.fps = pf.frames / (real.frames / truth.fps);
  const std::string strip = w.dir + "/" + w.stem + "_strip.png";
  write_pose_figure(strip, pf);
  SeriesFigure sf;
  sf.title = "foot height over time: " + w.stem;
  sf.subtitle = w.subtitle + "; solid: generated (feet planted), dashed: the real walk";
  sf.xlabel = "time (s)";
  sf.ylabel = "lowest point of the foot (cm, " + std::to_string(static_cast<int>(w.quality.body_cm)) + " cm body)";
  const auto gen = foot_heights(two, 0, two.frames, w.quality);
  const auto tru = foot_heights(truth, cycles.front().start, two.frames, w.quality);
  add_limbs(sf, "foot", gen, two.fps, tru, truth.fps);
  const std::string feet = w.dir + "/" + w.stem + "_feet.png";
  write_series_figure(feet, sf);
  if (truth.rig.layout.arm_tips.size() != 2) return {strip, feet};
  SeriesFigure af;
  af.title = "hand travel along the walk, one gait cycle: " + w.stem;
  af.subtitle = w.subtitle + "; solid: generated, dashed: the real walk's first cycle";
  af.xlabel = "time (s)";
  af.ylabel = "hand ahead of the hub (cm, " + std::to_string(static_cast<int>(w.quality.body_cm)) + " cm body)";
  const auto gen_hands = hand_travel(one, w.quality), real_hands = hand_travel(real, w.quality);
  add_limbs(af, "hand", gen_hands, one.fps, real_hands, real.fps);
  const std::string arms = w.dir + "/" + w.stem + "_arms.png";
  write_series_figure(arms, af);
  return {strip, feet, arms};
}

}  // namespace anyrig
