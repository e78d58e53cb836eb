// The motion a simulation follows. Names on the command line: "paper", "tumble", "static".
#pragma once

#include <string_view>

namespace imucal::sim {

enum class Scenario {
  paper,       // the source paper's experiment: per-axis +/- rotations at a fixed rate, pauses between
  tumble,      // smooth random rotations about changing axes separated by static breaks
  stationary,  // at rest for the whole run ("static" on the command line)
};

// "paper", "tumble" or "static".
std::string_view to_string(Scenario scenario);

// Inverse of to_string. Throws imucal::ConfigError naming `option` for any other text.
Scenario parse_scenario(std::string_view text, std::string_view option = "SCENARIO");

}  // namespace imucal::sim
