// imucald: the gyroscope calibration daemon (docs/contracts.md §1).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>

#include "daemon.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/program_version.hpp"
#include "core/cli_args.hpp"
#include "imucal/core/error.hpp"
#include "core/run_main.hpp"

namespace {

constexpr const char* kUsage =
    "usage: imucald [--config FILE] [--log-level LEVEL]\n"
    "       imucald --check-config FILE\n"
    "       imucald --version | --help\n"
    "  --config FILE        configuration (default /etc/imucald/imucald.json)\n"
    "  --check-config FILE  validate FILE, print the resolved configuration, exit\n"
    "  --log-level LEVEL    trace|debug|info|warn|error|critical|off (overrides the file)\n";

constexpr const char* kDefaultConfig = "/etc/imucald/imucald.json";

constexpr imucal::cli::OptionSpec kOptions[] = {
    {"--config"}, {"--check-config"}, {"--log-level"}, {"--version", false}, {"--help", false, "-h"}};

// Logs go to stderr; under journald (JOURNAL_STREAM set) without our own timestamps.
void set_up_logging() {
  auto logger = spdlog::stderr_color_mt("imucald");
  if (std::getenv("JOURNAL_STREAM") != nullptr)
    logger->set_pattern("%l: %v");
  else
    logger->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$: %v");
  spdlog::set_default_logger(logger);
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path = kDefaultConfig;
  std::string check_config;
  std::string log_level;
  constexpr int kGoOn = -1;  // the command line asks for more than --help or --version
  const int parsed = imucal::run_main({"imucald", kUsage, nullptr}, [&] {
    return imucal::parse_command_line([&] {
      const imucal::cli::ParsedArgs args(argc, argv, kOptions);
      const std::string version = "imucald " + std::string(imucal::daemon::program_version());
      if (imucal::cli::answered_help_or_version(args, kUsage, version)) return 0;
      if (!args.positionals().empty())
        throw imucal::ConfigError("unknown argument '" + std::string(args.positionals()[0]) + "'");
      config_path = std::string(args.value("--config").value_or(kDefaultConfig));
      check_config = std::string(args.value("--check-config").value_or(""));
      log_level = std::string(args.value("--log-level").value_or(""));
      if (!log_level.empty() && spdlog::level::from_str(log_level) == spdlog::level::off &&
          log_level != "off")
        throw imucal::ConfigError("--log-level: unknown level '" + log_level + "'");
      return kGoOn;
    });
  });
  if (parsed != kGoOn) return parsed;

  if (!check_config.empty()) {
    return imucal::run_main({"imucald", {}, nullptr}, [&] {
      const auto config = imucal::daemon::load_daemon_config(check_config);
      std::printf("%s\n", imucal::daemon::to_json(config).dump(2).c_str());
      return 0;
    });
  }

  set_up_logging();
  const auto log_critical = [](std::string_view message) { spdlog::critical("{}", message); };
  return imucal::run_main({"imucald", {}, log_critical}, [&] {
    auto config = imucal::daemon::load_daemon_config(config_path);
    if (!log_level.empty()) config.log_level = log_level;
    spdlog::set_level(spdlog::level::from_str(config.log_level));
    imucal::imucald::Daemon daemon(config_path, std::move(config));
    return daemon.run();
  });
}
