// The version the daemon reports (`version`, state files, --version).
#pragma once

#include <string_view>

namespace imucal::daemon {

// "X.Y.Z" of this build.
std::string_view program_version() noexcept;
// The socket API's version (docs/contracts.md §4 `version`.api).
inline constexpr int kApiVersion = 1;

}  // namespace imucal::daemon
