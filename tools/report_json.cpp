#include "report_json.hpp"

#include <cmath>
#include <map>
#include <string>

namespace anyrig::cli {

using json = nlohmann::json;

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json scores_json(const Scores& s, ScoresKeys keys) {
  const bool evaluate = keys == ScoresKeys::evaluate;
  const char* translation = evaluate ? "dtw_translation" : "translation";
  const char* rotation = evaluate ? "dtw_rotation" : "rotation";
  const auto three = [&](const auto& x) {  // a Scores or one of its depth groups
    return json{{translation, finite_or_null(x.dtw_translation)},
                {rotation, finite_or_null(x.dtw_rotation)},
                {"joints", x.joints}};
  };
  json j = three(s);
  if (evaluate) {
    json d = json::object();
    for (const auto& [depth, g] : s.by_depth) d[std::to_string(depth)] = three(g);
    j["by_depth"] = d;
  }
  return j;
}

namespace {

const char* side_name(int side) { return side > 0 ? "left" : side < 0 ? "right" : "centre"; }

}  // namespace

nlohmann::json body_map_json(const Rig& rig) {
  nlohmann::json out = nlohmann::json::array();
  for (int j = 0; j < rig.size(); ++j) {
    const JointRole& r = rig.layout.roles.at(j);
    out.push_back({{"name", rig.skeleton.joints[j].name}, {"role", role_name(r.role)}, {"side", side_name(r.side)},
                   {"reason", r.reason}, {"end_site_counts", r.end_site_counts}, {"marks_end", r.marks_end}});
    if (r.follows >= 0) out.back()["follows"] = rig.skeleton.joints[r.follows].name;
  }
  return out;
}

std::string body_map_summary(const Rig& rig) {
  const Skeleton& s = rig.skeleton;
  const RigLayout& L = rig.layout;
  std::map<BodyRole, int> count;
  std::string extras;
  int named = 0;
  for (int j = 0; j < rig.size(); ++j) {
    const BodyRole role = L.roles.at(j).role;
    ++count[role];
    if (role == BodyRole::extra && named++ < 4) extras += (extras.empty() ? "" : ", ") + s.joints[j].name;
  }
  if (named > 4) extras += ", ...";
  auto limbs = [&](const std::vector<int>& first, const std::vector<int>& tips) {
    std::string t;
    for (std::size_t k = 0; k < first.size(); ++k)
      t += (k ? ", " : "") + s.joints[first[k]].name + ".." + s.joints[tips[k]].name;
    return t.empty() ? std::string("none") : t;
  };
  std::string line = "body map: hub " + s.joints[L.hub].name + "; legs " + limbs(L.legs, L.leg_tips) + "; arms " +
                     limbs(L.arms, L.arm_tips) + "; head " + (L.head >= 0 ? s.joints[L.head].name : "none") + "; " +
                     std::to_string(count[BodyRole::extra]) + " extra(s)";
  if (!extras.empty()) line += " (" + extras + ")";
  if (count[BodyRole::segment] > 0) line += "; " + std::to_string(count[BodyRole::segment]) + " segment(s)";
  return line;
}

}  // namespace anyrig::cli
