// imucald: the gyroscope calibration daemon (docs/contracts.md §1).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>

#include "daemon.hpp"
#include "imucal/daemon/daemon_config.hpp"
#include "imucal/daemon/program_version.hpp"
#include "imucal/core/error.hpp"

namespace {

constexpr const char* kUsage =
    "usage: imucald [--config FILE] [--log-level LEVEL]\n"
    "       imucald --check-config FILE\n"
    "       imucald --version | --help\n"
    "  --config FILE        configuration (default /etc/imucald/imucald.json)\n"
    "  --check-config FILE  validate FILE, print the resolved configuration, exit\n"
    "  --log-level LEVEL    trace|debug|info|warn|error|critical|off (overrides the file)\n";

constexpr const char* kDefaultConfig = "/etc/imucald/imucald.json";

struct Arguments {
  std::string config = kDefaultConfig;
  std::string check_config;
  std::string log_level;
};

// Logs go to stderr; under journald (JOURNAL_STREAM set) without our own timestamps.
void set_up_logging() {
  auto logger = spdlog::stderr_color_mt("imucald");
  if (std::getenv("JOURNAL_STREAM") != nullptr)
    logger->set_pattern("%l: %v");
  else
    logger->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$: %v");
  spdlog::set_default_logger(logger);
}

int usage_error(const std::string& message) {
  std::fprintf(stderr, "imucald: %s\n%s", message.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Arguments args;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) return nullptr;
      (void)name;
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--version") {
      std::printf("imucald %s\n", std::string(imucal::daemon::program_version()).c_str());
      return 0;
    } else if (arg == "--config" || arg == "--check-config" || arg == "--log-level") {
      const char* v = value(arg.c_str());
      if (v == nullptr) return usage_error(arg + ": needs a value");
      (arg == "--config" ? args.config : arg == "--check-config" ? args.check_config : args.log_level) = v;
    } else {
      return usage_error("unknown argument '" + arg + "'");
    }
  }
  if (!args.log_level.empty() &&
      spdlog::level::from_str(args.log_level) == spdlog::level::off && args.log_level != "off")
    return usage_error("--log-level: unknown level '" + args.log_level + "'");

  if (!args.check_config.empty()) {
    try {
      const auto config = imucal::daemon::load_daemon_config(args.check_config);
      std::printf("%s\n", imucal::daemon::to_json(config).dump(2).c_str());
      return 0;
    } catch (const imucal::ConfigError& e) {
      std::fprintf(stderr, "imucald: %s\n", e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "imucald: %s: %s\n", args.check_config.c_str(), e.what());
      return 1;
    }
  }

  set_up_logging();
  try {
    auto config = imucal::daemon::load_daemon_config(args.config);
    if (!args.log_level.empty()) config.log_level = args.log_level;
    spdlog::set_level(spdlog::level::from_str(config.log_level));
    imucal::imucald::Daemon daemon(args.config, std::move(config));
    return daemon.run();
  } catch (const imucal::ConfigError& e) {
    spdlog::critical("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}
