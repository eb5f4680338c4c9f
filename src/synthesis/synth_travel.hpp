// Ground contact and travel (internal to src/synthesis): the root's height from the feet on the
// ground, and its forward travel over a gait cycle from the supporting foot staying planted,
// with the hip amplitude calibrated so that the planted stride is the drawn one.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "synthesis/synth_gait.hpp"

namespace anyrig::synth {

/// Forward travel of the root over one gait cycle, as a table over the phase: the root
/// moves so that the supporting foot stays planted. At each phase the root's forward velocity
/// is minus the velocity (relative to the root) of each foot's contact point, its lowest point,
/// averaged over the feet with their stance weights. The stride is the travel over a cycle.
struct Travel {
  std::vector<double> x;  // travel at phase i / N, i = 0..N (x[0] = 0, x[N] = stride)
  double stride() const { return x.back(); }
  double at(double p) const {  // any phase, cycles accumulate
    const double cycles = std::floor(p);
    const double u = (p - cycles) * (x.size() - 1);
    const std::size_t i = std::min(static_cast<std::size_t>(u), x.size() - 2);
    const double t = u - i;
    return cycles * stride() + x[i] + (x[i + 1] - x[i]) * t;
  }
};

/// The points of each foot (ankle, heel, toe, End Sites) within PoseOut::points, and its side.
struct Feet {
  std::vector<std::vector<int>> points;
  std::vector<int> side;
};
Feet foot_points(const Design& d);

/// How much a foot of `side` bears at pose phase p: its stance weight, never quite 0.
inline double contact_weight(int side, double p) {
  double leg_p = side > 0 ? p : p + 0.5;
  leg_p -= std::floor(leg_p);
  return stance_weight(leg_p) + 1e-6;
}

/// Height of the root above the ground in a pose at phase p in [0, 1): the feet on the ground
/// (by contact_weight) touch it, and no point goes more than `slack` below it.
double root_height(const Feet& feet, const PoseOut& pose, double p, double slack);

constexpr int kTravelPhases = 256;  ///< the travel tables' grid over a cycle

/// The legs of one design at every phase of the travel grid (heading 0), all but the hip
/// amplitude: the calibration's travel tables differ in it alone, so the rest is made once.
struct LegTable {
  std::vector<int> joints;    // the leg joints (leg_joints()), in order
  std::vector<LegFactors> f;  // phase after phase: f[i * joints.size() + k]
  Feet feet;                  // foot_points()
  std::vector<std::size_t> first;  // where each foot's points start in a phase's block (one past: the block's size)
  std::vector<int> slot;           // each point of each table joint, in joint_points() order: its place in the block, or -1
  std::vector<int> first_slot;     // table joint k's first entry in `slot`
  std::vector<double> weights;     // contact_weight of foot f at phase i: weights[f * N + i]
};

/// The joints the feet's points depend on: the root and the legs to the toes. Throws
/// std::logic_error where a foot's point would depend on any other joint.
std::vector<int> leg_joints(const Design& d);

/// Fills `t` for `d` (its storage reused from call to call: a table is about 0.6 MB).
void leg_table(const Design& d, LegTable& t);

/// thigh_flex() at each leg phase of one table: the left thigh's at phase i is the right's at
/// i + N/2 (the same x), made once. Reset for every table (the hip amplitude changes).
class ThighMemo {
 public:
  void reset() { std::fill_n(have_, kTravelPhases, false); }
  const Mat3& at(const Design& d, const LegFactors& f) {
    const int L = f.leg_phase;
    if (!have_[L] || x_[L] != f.x) {  // (x is the same number for both legs; checked all the same)
      x_[L] = f.x;
      r_[L] = thigh_flex(d, f.x);
      have_[L] = true;
    }
    return r_[L];
  }

 private:
  double x_[kTravelPhases];
  Mat3 r_[kTravelPhases];
  bool have_[kTravelPhases];
};

/// The feet's points of the pose at table phase i (gait_pose(d, i / N, 0) for the leg joints,
/// from the table) into `block`, foot after foot (LegTable::first). The same numbers as
/// gait_pose but for a planted foot (stance weight 1), whose world rotation is taken as the
/// ground's, b c (LegFactors::planted), made once for every table: through the leg it is
/// W (W^T b c), the same rotation to rounding. `world`, `pos`: scratch of d.parts.size().
void table_pose(const Design& d, const LegTable& t, int i, std::vector<Mat3>& world, std::vector<Vec3>& pos,
                Vec3* block, ThighMemo& thigh);

/// travel_table's buffers, kept from call to call (per thread: one design at a time).
struct TravelScratch {
  std::vector<Vec3> pts;
  std::vector<Mat3> world;
  std::vector<Vec3> pos;
  ThighMemo thigh;
};

/// The travel over one cycle at d's hip amplitude, from the table.
Travel travel_table(const Design& d, const LegTable& t, TravelScratch& scratch);

/// Scales the hip amplitude so that the planted stride is the drawn one; returns the travel.
Travel calibrate_stride(Design& d);

}  // namespace anyrig::synth
