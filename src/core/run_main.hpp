// The one failure policy of imucal's three programs (imucal, imucalctl, imucald): what a
// program's body throws becomes one message and an exit code.
//
//   0  the body returned 0 (a body may return any code of its own)
//   1  an input or the system failed: InputError, std::system_error, any other std::exception
//   2  the user must change something: ConfigError (a bad option, key or value),
//      AmbiguousInputError (say which protocol), UsageError (the usage text follows)
//
// The message goes to `report`, by default "PROGRAM: MESSAGE" on stderr.
#pragma once

#include <functional>
#include <string_view>

#include "imucal/core/error.hpp"

namespace imucal {

struct MainReporting {
  std::string_view program;  // "imucal replay"
  std::string_view usage;    // printed after a UsageError's message; may be empty
  // Where messages go instead of stderr (the daemon logs them); null: stderr.
  std::function<void(std::string_view message)> report;
};

int run_main(const MainReporting& reporting, const std::function<int()>& body);

// Runs `parse`; a ConfigError it throws becomes a UsageError (the command line is at fault).
template <typename Parse>
auto parse_command_line(Parse&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const UsageError&) {
    throw;
  } catch (const ConfigError& e) {
    throw UsageError(e.what());
  }
}

}  // namespace imucal
