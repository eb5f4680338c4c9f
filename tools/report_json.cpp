#include "report_json.hpp"

#include <cmath>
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

}  // namespace anyrig::cli
