#include "guidance_view.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>

#include "core/units.hpp"
#include "json_fields.hpp"

namespace imucal::ctl {
namespace {

using Json = nlohmann::json;

constexpr int kBarCells = 10;

struct KindLabel {
  const char* key;
  const char* label;
};
// In the order a person works through them: the gyro first.
constexpr std::array<KindLabel, 8> kKinds{{
    {"gyro_scale", "gyro scale"},
    {"gyro_misalignment", "gyro misalignment"},
    {"gyro_offset", "gyro offset"},
    {"accel_offset", "accel offset"},
    {"accel_scale", "accel scale"},
    {"accel_misalignment", "accel misalignment"},
    {"hard_iron", "hard iron"},
    {"soft_iron", "soft iron"},
}};

// "██████░░░░  62 %"
std::string bar(const std::optional<double>& share) {
  if (!share) return std::string(kMissing);
  const double p = std::clamp(*share, 0.0, 1.0);
  const int full = static_cast<int>(std::lround(p * kBarCells));
  std::string out;
  for (int i = 0; i < kBarCells; ++i) out += i < full ? "█" : "░";
  return out + fmt::format(" {:3.0f} %", p * 100.0);
}

std::string degrees(const Json& coverage, std::size_t axis) {
  const auto rad = element(coverage, "rotation_rad", axis, units::kDegPerRad);
  return rad ? fmt::format("{:.0f}°", *rad) : kMissing;
}

std::string coverage_line(const Json& c) {
  const Json& cov = member(c, "coverage");
  if (!cov.is_object()) return "";
  std::string out = fmt::format("turned x {}, y {}, z {}; {} static pose(s)", degrees(cov, 0), degrees(cov, 1),
                                degrees(cov, 2), integer(cov, "static_poses"));
  if (const auto sphere = number(cov, "field_sphere")) out += fmt::format("; field sphere {:.0f} %", *sphere * 100.0);
  if (const auto rest = number(cov, "since_rest_s"); rest && *rest >= 5.0)
    out += fmt::format("; last rest {:.0f} s ago", *rest);
  return out;
}

}  // namespace

std::string calibration_guidance(const Json& c, const std::string& indent) {
  const Json& progress = member(c, "progress");
  if (!progress.is_object()) return "";
  std::string out;
  std::size_t width = 0;
  for (const auto& k : kKinds)
    if (progress.contains(k.key)) width = std::max(width, std::string(k.label).size());
  for (const auto& k : kKinds) {
    if (!progress.contains(k.key)) continue;
    std::string line = indent + fmt::format("{:<{}}", k.label, width);
    for (std::size_t i = 0; i < 3; ++i) line += fmt::format("  {} {}", "xyz"[i], bar(element(progress, k.key, i)));
    out += line + "\n";
  }
  if (const std::string cov = coverage_line(c); !cov.empty()) out += indent + cov + "\n";
  const Json& needs = member(c, "needs");
  if (needs.is_array() && !needs.empty()) {
    bool first = true;
    for (const Json& need : needs) {
      out += indent + (first ? "next: " : "      ") + text(need, "text") + "\n";
      first = false;
    }
    if (const auto eta = number(c, "eta_s")) out += indent + fmt::format("settles in about {:.0f} s\n", *eta);
  } else if (needs.is_array()) {
    out += indent + "calibrated: every parameter has reached its target\n";
  }
  return out;
}

std::string guidance_fields(const Json& c) {
  const Json& needs = member(c, "needs");
  if (!needs.is_array()) return "";
  std::string codes;
  for (const Json& need : needs) codes += (codes.empty() ? "" : ",") + text(need, "code");
  std::string out = " needs=" + (codes.empty() ? std::string("none") : codes);
  if (const auto eta = number(c, "eta_s")) out += fmt::format(" eta_s={:.0f}", *eta);
  return out;
}

}  // namespace imucal::ctl
