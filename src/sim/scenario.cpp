#include "sim/scenario.hpp"

#include <string>

#include "imucal/core/error.hpp"

namespace imucal::sim {

std::string_view to_string(Scenario scenario) {
  switch (scenario) {
    case Scenario::paper:
      return "paper";
    case Scenario::tumble:
      return "tumble";
    case Scenario::stationary:
      return "static";
  }
  return "paper";
}

Scenario parse_scenario(std::string_view text, std::string_view option) {
  for (Scenario s : {Scenario::paper, Scenario::tumble, Scenario::stationary}) {
    if (text == to_string(s)) return s;
  }
  throw ConfigError(std::string(option) + ": unknown scenario '" + std::string(text) +
                    "' (expected paper, tumble or static)");
}

}  // namespace imucal::sim
