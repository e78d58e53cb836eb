#include "daemon/program_version.hpp"

namespace imucal::daemon {

std::string_view program_version() noexcept { return IMUCAL_VERSION; }

}  // namespace imucal::daemon
