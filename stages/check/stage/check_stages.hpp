#pragma once
/// plan.check_path: the process path's tool poses checked (with IK) for the robot against the
/// map at the end of the pipeline; and the JSON of state and path checks (path_check.json,
/// report.json, `cellmap check --json`).
#include <nlohmann/json.hpp>

#include "pipeline/registry.hpp"
#include "stages/check/path_check.hpp"

namespace cellmap {

[[nodiscard]] nlohmann::json toJson(const check::StateCheck& s);
/// Joints in degrees (the unit a user reads them in), lengths in m.
[[nodiscard]] nlohmann::json toJson(const check::PosePoint& p);
[[nodiscard]] nlohmann::json toJson(const check::PathCheck& c);

void registerCheckStages(Registry& registry);

}  // namespace cellmap
