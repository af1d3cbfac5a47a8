#pragma once
/// The registration.* stages: SensorCloud in, SensorCloud out, each pass moved (points and sensor
/// poses) by the rigid correction that aligns it to the others.
#include <nlohmann/json.hpp>

#include "pipeline/registry.hpp"
#include "stages/registration/pass_registration.hpp"

namespace cellmap {

/// One pass's correction and quality for report.json.
[[nodiscard]] nlohmann::json toJson(const PassCorrection& correction);

void registerRegistrationStages(Registry& registry);

}  // namespace cellmap
