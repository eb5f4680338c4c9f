// Ground contact and the root's travel: the root height of a pose, and the stride calibration's
// travel tables, made from the leg table (each leg joint's factors at every phase of the grid,
// made once a clip) with the gait model's own leg_rotation(), place() and joint_points().
#include "synthesis/synth_travel.hpp"

#include <limits>
#include <stdexcept>

namespace anyrig::synth {

Feet foot_points(const Design& d) {
  Feet out;
  std::vector<int> owner(d.parts.size(), -1);  // the foot a joint belongs to
  int k = 0;
  for (std::size_t j = 0; j < d.parts.size(); ++j) {
    const Part& q = d.parts[j];
    if (q.role == Role::Foot) {
      owner[j] = static_cast<int>(out.points.size());
      out.points.emplace_back();
      out.side.push_back(q.side);
    } else if (q.parent >= 0) {
      owner[j] = owner[q.parent];
    }
    for (int c = 0; c < point_count(q); ++c, ++k)
      if (owner[j] >= 0) out.points[owner[j]].push_back(k);
  }
  return out;
}

double root_height(const Feet& feet, const PoseOut& pose, double p, double slack) {
  double sum = 0, weight = 0;
  for (std::size_t f = 0; f < feet.points.size(); ++f) {
    double low = std::numeric_limits<double>::infinity();
    for (int k : feet.points[f]) low = std::min(low, pose.points[k].y());
    const double w = contact_weight(feet.side[f], p);
    sum += w * low;
    weight += w;
  }
  double all = std::numeric_limits<double>::infinity();
  for (const Vec3& v : pose.points) all = std::min(all, v.y());
  return std::max(-sum / weight, -all - slack);
}

std::vector<int> leg_joints(const Design& d) {
  const std::size_t n = d.parts.size();
  std::vector<char> on(n, 0);
  std::vector<int> joints;
  for (std::size_t j = 0; j < n; ++j) {
    const Part& q = d.parts[j];
    on[j] = is_leg_role(q.role) && (q.parent < 0 || on[q.parent]);
    if (on[j]) joints.push_back(static_cast<int>(j));
  }
  // every point of a foot must be among them: the foot's subtree entirely leg joints
  std::vector<char> in_foot(n, 0);
  for (std::size_t j = 0; j < n; ++j) {
    const Part& q = d.parts[j];
    in_foot[j] = q.role == Role::Foot || (q.parent >= 0 && in_foot[q.parent]);
    if (in_foot[j] && !on[j])
      throw std::logic_error("synth: the foot's joint '" + q.name + "' hangs below a joint that is not a leg's");
  }
  return joints;
}

namespace {

/// Where each point of each table joint goes in a phase's block of foot points.
void point_slots(const Design& d, LegTable& t) {
  t.first.assign(t.feet.points.size() + 1, 0);
  for (std::size_t f = 0; f < t.feet.points.size(); ++f) t.first[f + 1] = t.first[f] + t.feet.points[f].size();
  // the index of each point in PoseOut::points -> its place in the block
  std::vector<int> place;
  for (std::size_t f = 0; f < t.feet.points.size(); ++f)
    for (std::size_t e = 0; e < t.feet.points[f].size(); ++e) {
      const int k = t.feet.points[f][e];
      if (static_cast<int>(place.size()) <= k) place.resize(k + 1, -1);
      place[k] = static_cast<int>(t.first[f] + e);
    }
  std::vector<int> first_point(d.parts.size() + 1, 0);
  for (std::size_t j = 0; j < d.parts.size(); ++j) first_point[j + 1] = first_point[j] + point_count(d.parts[j]);
  t.slot.clear();
  t.first_slot.clear();
  for (int j : t.joints) {
    t.first_slot.push_back(static_cast<int>(t.slot.size()));
    for (int k = first_point[j]; k < first_point[j + 1]; ++k)
      t.slot.push_back(k < static_cast<int>(place.size()) ? place[k] : -1);
  }
}

/// The knee's, foot's and toes' entry in leg_table's memo of factors by leg phase, or -1.
int phase_memo(Role r) { return r == Role::Leg ? 0 : r == Role::Foot ? 1 : r == Role::Toe ? 2 : -1; }

}  // namespace

void leg_table(const Design& d, LegTable& t) {
  constexpr int N = kTravelPhases;
  t.joints = leg_joints(d);
  t.feet = foot_points(d);
  point_slots(d, t);
  t.weights.resize(t.feet.points.size() * N);
  for (std::size_t f = 0; f < t.feet.points.size(); ++f)
    for (int i = 0; i < N; ++i) t.weights[f * N + i] = contact_weight(t.feet.side[f], static_cast<double>(i) / N);
  const std::size_t K = t.joints.size();
  t.f.resize(K * N);
  // a leg's phase is the pose's (left) or half a cycle on (right): on this grid, phase i of the
  // left leg and phase i + N/2 of the right are the same number (exact halves), so each leg
  // phase's scalars are made once for both legs
  LegScalars sc[N];
  for (int i = 0; i < N; ++i) sc[i] = leg_scalars(d, static_cast<double>(i) / N);
  // The knee's, the foot's and the toes' factors depend on their leg's phase alone, but for the
  // foot's b (its side's heading, here 0 at every phase): made once for both legs, the foot's b
  // set for its side after. memo[r][L]: the entry of t.f that has role r's factors at leg phase L.
  int memo[3][N];
  std::fill_n(&memo[0][0], 3 * N, -1);
  const Mat3 foot_b[2] = {foot_heading(d, -1, 0.0), foot_heading(d, +1, 0.0)};
  for (int i = 0; i < N; ++i) {
    const GaitPhase g = gait_phase(d, static_cast<double>(i) / N);
    for (std::size_t k = 0; k < K; ++k) {
      const Part& q = d.parts[t.joints[k]];
      const int leg_i = q.side > 0 ? i : (i + N / 2) % N;
      const int r = phase_memo(q.role);
      const int at = static_cast<int>(i * K + k);
      LegFactors& f = t.f[at];
      if (r >= 0 && memo[r][leg_i] >= 0) {
        f = t.f[memo[r][leg_i]];
      } else {
        f = LegFactors{};
        leg_factors(d, q, g, 0.0, sc[leg_i], f);
        if (r >= 0) memo[r][leg_i] = at;
      }
      if (q.role == Role::UpLeg) f.leg_phase = leg_i;
      if (q.role == Role::Foot) {
        f.b = foot_b[q.side > 0];
        f.planted = f.b * f.c;
      }
    }
  }
}

void table_pose(const Design& d, const LegTable& t, int i, std::vector<Mat3>& world, std::vector<Vec3>& pos,
                Vec3* block, ThighMemo& thigh) {
  const LegFactors* f = &t.f[static_cast<std::size_t>(i) * t.joints.size()];
  const auto flex = [&](const LegFactors& g) -> const Mat3& { return thigh.at(d, g); };
  for (std::size_t k = 0; k < t.joints.size(); ++k) {
    const int j = t.joints[k];
    const Part& q = d.parts[j];
    if (q.role == Role::Foot && f[k].x == 1.0) {  // planted: on the ground whatever the leg does
      world[j] = f[k].planted;
      pos[j].noalias() = pos[q.parent] + world[q.parent] * q.offset;
    } else {
      place(q, j, leg_rotation(q.role, f[k], q.parent < 0 ? nullptr : &world[q.parent], flex), world, pos);
    }
    int e = t.first_slot[k];
    joint_points(d, q, world[j], pos[j], [&](const auto& v) {
      const int at = t.slot[e++];
      if (at >= 0) block[at] = v;
    });
  }
}

namespace {

/// The travel from the feet's points at every phase (`per` a phase, foot after foot): the
/// root's forward velocity at each phase plants the feet's lowest points, by their weights.
Travel planted_travel(const LegTable& t, const std::vector<Vec3>& pts) {
  constexpr int N = kTravelPhases;
  const std::size_t feet = t.feet.points.size(), per = t.first.back();
  std::vector<double> v(N, 0.0);  // forward velocity per unit phase
  for (int i = 0; i < N; ++i) {
    const Vec3* prev = &pts[per * ((i + N - 1) % N)];
    const Vec3* next = &pts[per * ((i + 1) % N)];
    const Vec3* here = &pts[per * i];
    double sum = 0, weight = 0;
    for (std::size_t f = 0; f < feet; ++f) {
      std::size_t c = t.first[f];
      for (std::size_t e = t.first[f]; e < t.first[f + 1]; ++e)
        if (here[e].y() < here[c].y()) c = e;
      const double w = t.weights[f * N + i];
      sum += w * -(next[c].z() - prev[c].z()) * N / 2.0;
      weight += w;
    }
    v[i] = weight > 0 ? sum / weight : 0.0;
  }
  // Keep 70% of the within-cycle speed changes that planting asks for: a pelvis speeds up and
  // slows down a little in every step, but exact planting exaggerates it where the contact
  // point rolls from heel to toe.
  double mean = 0;
  for (double x : v) mean += x / N;
  for (double& x : v) x = 0.7 * x + 0.3 * mean;
  Travel travel;
  travel.x.assign(N + 1, 0.0);
  for (int i = 0; i < N; ++i) travel.x[i + 1] = travel.x[i] + 0.5 * (v[i] + v[(i + 1) % N]) / N;
  return travel;
}

}  // namespace

Travel travel_table(const Design& d, const LegTable& t, TravelScratch& scratch) {
  constexpr int N = kTravelPhases;
  const std::size_t per = t.first.back();
  scratch.pts.resize(per * N);
  scratch.world.resize(d.parts.size());
  scratch.pos.resize(d.parts.size());
  scratch.thigh.reset();
  for (int i = 0; i < N; ++i) table_pose(d, t, i, scratch.world, scratch.pos, &scratch.pts[per * i], scratch.thigh);
  return planted_travel(t, scratch.pts);
}

Travel calibrate_stride(Design& d) {
  const double target = d.stride_ratio * d.leg_m * d.units;
  thread_local LegTable table;  // storage kept from clip to clip
  thread_local TravelScratch scratch;
  leg_table(d, table);  // hip_amp is not in it
  Travel t = travel_table(d, table, scratch);
  for (int it = 0; it < 3; ++it) {
    if (!(t.stride() > 0)) break;
    const double amp = std::clamp(d.hip_amp * target / t.stride(), 12.0, 32.0);
    if (amp == d.hip_amp) break;  // the same table again (a clamped amplitude): no change left
    d.hip_amp = amp;
    t = travel_table(d, table, scratch);
  }
  return t;
}

}  // namespace anyrig::synth
