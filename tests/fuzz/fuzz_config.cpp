// libFuzzer target: the daemon's configuration loader (docs/contracts.md §5). The bytes are the file, read
// by load_daemon_config through a memfd, so the JSON parsing and its error handling are the
// daemon's own. Only ConfigError may escape; anything else (another exception, a crash, a
// sanitizer report) is a finding. A configuration that loads is written out with to_json,
// which must load again (parse_daemon_config) to the same configuration: the same to_json.
#include <sys/mman.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/daemon_config.hpp"
#include "imucal/core/error.hpp"

namespace {

int config_fd() {
  static const int fd = memfd_create("imucald-fuzz-config", 0);
  if (fd < 0) {
    std::perror("memfd_create");
    std::abort();
  }
  return fd;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const int fd = config_fd();
  if (ftruncate(fd, 0) != 0 ||
      pwrite(fd, data, size, 0) != static_cast<ssize_t>(size)) {
    std::perror("memfd write");
    std::abort();
  }
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  imucal::daemon::DaemonConfig config;
  try {
    config = imucal::daemon::load_daemon_config(path);
  } catch (const imucal::ConfigError& e) {
    // IMUCAL_FUZZ_VERBOSE=1: say why, when triaging a corpus (fuzz_config -runs=0 DIR).
    static const bool verbose = std::getenv("IMUCAL_FUZZ_VERBOSE") != nullptr;
    if (verbose) std::fprintf(stderr, "ConfigError: %s\n", e.what());
    return 0;
  }
  const nlohmann::json written = imucal::daemon::to_json(config);
  nlohmann::json again;
  try {
    again = imucal::daemon::to_json(imucal::daemon::parse_daemon_config(written, "to_json"));
  } catch (const imucal::ConfigError& e) {
    std::fprintf(stderr, "fuzz_config: to_json output does not load again: %s\n%s\n", e.what(),
                 written.dump().c_str());
    std::abort();
  }
  if (again != written) {
    std::fprintf(stderr, "fuzz_config: to_json does not round-trip\n  first:  %s\n  second: %s\n",
                 written.dump().c_str(), again.dump().c_str());
    std::abort();
  }
  return 0;
}
