// JSON shapes that more than one command's report writes.
#pragma once
#include <nlohmann/json.hpp>

#include <string>

#include "evaluation/evaluate.hpp"
#include "rig/rig.hpp"

namespace anyrig::cli {

/// A number, or null where it is not finite (a diverged fit's score).
nlohmann::json finite_or_null(double v);

/// The names a Scores is written under. `evaluate` (the train and evaluate reports):
/// {"dtw_translation", "dtw_rotation", "joints", "by_depth": {depth: the same three}};
/// `reproduce` (the reproduction's tables): {"translation", "rotation", "joints"}.
enum class ScoresKeys { evaluate, reproduce };

/// DTW scores as JSON; a score that is not finite is written as null.
nlohmann::json scores_json(const Scores& s, ScoresKeys keys = ScoresKeys::evaluate);

/// A rig's body map (docs/BODYMAP.md): one entry per joint, {"name", "role", "side" ("left",
/// "right" or "centre"), "reason", "end_site_counts"}, and "follows" (the body joint) for an IK
/// helper that follows one.
nlohmann::json body_map_json(const Rig& rig);

/// One line saying what the body map found: the hub, the legs, arms and head, and how many
/// joints are extras (the first few named).
std::string body_map_summary(const Rig& rig);

}  // namespace anyrig::cli
