// The guidance of a calibration object (docs/guidance.md) for people: a progress bar per
// parameter kind and axis, the coverage, the needs and the time to settle. Total, like views.hpp.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace imucal::ctl {

// Several lines, each starting with `indent`; empty when the object has no guidance.
std::string calibration_guidance(const nlohmann::json& calibration, const std::string& indent);
// " needs=rotate_z,place_face eta_s=40" for the one-line form (empty needs: " needs=none").
std::string guidance_fields(const nlohmann::json& calibration);

}  // namespace imucal::ctl
