// imucalctl: the command-line client of imucald's socket (docs/contracts.md §1, §4).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "core/cli_args.hpp"
#include "core/run_main.hpp"
#include "imucal/core/error.hpp"
#include "imucal/client.hpp"
#include "parameter_commands.hpp"
#include "views.hpp"
#include "watch_command.hpp"
#include "web_command.hpp"

namespace {

using imucal::ConfigError;
using imucal::client::ClientError;
using imucal::client::Client;
using Json = nlohmann::json;

constexpr const char* kDefaultSocket = "/run/imucald/imucald.sock";

constexpr const char* kUsage =
    "usage: imucalctl [--socket PATH] [--json] COMMAND [ARGS]\n"
    "commands:\n"
    "  status                 daemon uptime, worker rate, per-device state, rates and counters\n"
    "  devices                configured devices: transport, path or match, protocol\n"
    "  calibration [DEVICE]   current calibration of one device, or of all\n"
    "  watch [DEVICE] [--rate HZ] [--samples]\n"
    "                         follow the calibration (and samples) live; Ctrl-C ends\n"
    "  web [DEVICE] [--listen HOST:PORT] [--root DIR]\n"
    "                         serve the live view to a browser (default 127.0.0.1:8642); Ctrl-C ends\n"
    "  reset DEVICE           restart a device's estimate from its prior\n"
    "  save [DEVICE]          write the state file(s) now\n"
    "  export DEVICE --format px4|ardupilot|json [--params FILE] [--instance N] [-o FILE]\n"
    "                         the calibration as the autopilot's parameters (QGroundControl\n"
    "                         .params, Mission Planner .param) or as JSON\n"
    "  apply DEVICE           set them on the autopilot over the daemon's link (allow_apply)\n"
    "  version                daemon and client versions\n"
    "options:\n"
    "  --socket PATH          daemon socket (default $IMUCALD_SOCKET, else /run/imucald/imucald.sock)\n"
    "  --json                 print the raw JSON result (watch: one notification per line)\n"
    "  --rate HZ              watch: notifications per second per device (default 10)\n"
    "  --samples              watch: also show the samples\n"
    "  --listen HOST:PORT     web: where to listen (an IPv4 address or localhost; port 0: any free)\n"
    "  --root DIR             web: the built view's files (default: installed, else the build tree's)\n"
    "  --format F, --params FILE, --instance N, -o FILE\n"
    "                         export: the file's kind, the current parameters (default: as the\n"
    "                         daemon read them), the autopilot's IMU, where to write\n";

const imucal::cli::OptionSpec kOptions[] = {
    {"--socket"},           {"--json", false},    {"--rate"},
    {"--samples", false},   {"--help", false, "-h"}, {"--version", false},
    {"--listen"},           {"--root"},
    {"--format"},           {"--params"},         {"--instance"},
    {"--output", true, "-o"},
};

std::string socket_path(const imucal::cli::ParsedArgs& args) {
  if (const auto given = args.value("--socket")) return std::string(*given);
  if (const char* env = std::getenv("IMUCALD_SOCKET"); env != nullptr && *env != '\0') return env;
  return kDefaultSocket;
}

void print(const std::string& text) { std::fwrite(text.data(), 1, text.size(), stdout); }

void expect_arguments(const std::vector<std::string_view>& positionals, std::size_t min,
                      std::size_t max) {
  const std::size_t given = positionals.size() - 1;
  if (given < min) throw ConfigError(std::string(positionals[0]) + ": missing DEVICE");
  if (given > max)
    throw ConfigError(std::string(positionals[0]) + ": unexpected argument '" +
                      std::string(positionals[max + 1]) + "'");
}

int run(const imucal::cli::ParsedArgs& args) {
  const auto& positionals = args.positionals();
  if (positionals.empty()) throw ConfigError("missing COMMAND");
  const std::string command(positionals[0]);
  const bool json = args.has("--json");
  if (command != "watch" && args.has("--samples")) throw ConfigError("--samples: only for watch");
  if (command != "watch" && command != "web" && args.has("--rate")) throw ConfigError("--rate: only for watch and web");
  for (const char* option : {"--listen", "--root"})
    if (command != "web" && args.has(option)) throw ConfigError(std::string(option) + ": only for web");
  for (const char* option : {"--format", "--params", "--instance", "--output"})
    if (command != "export" && args.has(option)) throw ConfigError(std::string(option) + ": only for export");

  // Everything but watch: one call, one result.
  std::string method = command;
  Json params = nullptr;
  std::string (*render)(const Json&) = nullptr;
  if (command == "status") {
    expect_arguments(positionals, 0, 0);
    render = imucal::ctl::render_status;
  } else if (command == "devices") {
    expect_arguments(positionals, 0, 0);
    render = imucal::ctl::render_devices;
  } else if (command == "calibration") {
    expect_arguments(positionals, 0, 1);
    if (positionals.size() > 1) params = Json{{"device", std::string(positionals[1])}};
    render = imucal::ctl::render_calibration;
  } else if (command == "reset") {
    expect_arguments(positionals, 1, 1);
    params = Json{{"device", std::string(positionals[1])}};
    render = imucal::ctl::render_reset;
  } else if (command == "save") {
    expect_arguments(positionals, 0, 1);
    if (positionals.size() > 1) params = Json{{"device", std::string(positionals[1])}};
    render = imucal::ctl::render_save;
  } else if (command == "version") {
    expect_arguments(positionals, 0, 0);
    render = imucal::ctl::render_version;
  } else if (command == "export") {
    expect_arguments(positionals, 1, 1);
    imucal::ctl::ExportOptions options;
    options.device = std::string(positionals[1]);
    const auto format = args.value("--format");
    if (!format) throw ConfigError("export: --format px4|ardupilot|json is required");
    options.format = std::string(*format);
    if (const auto file = args.value("--params")) options.params = std::string(*file);
    if (const auto instance = args.get_int("--instance")) {
      if (*instance < 0 || *instance > 2) throw ConfigError("--instance: 0, 1 or 2");
      options.instance = static_cast<int>(*instance);
    }
    if (const auto output = args.value("--output")) options.output = std::string(*output);
    Client client(socket_path(args));
    return imucal::ctl::run_export(client, options);
  } else if (command == "apply") {
    expect_arguments(positionals, 1, 1);
    Client client(socket_path(args));
    return imucal::ctl::run_apply(client, std::string(positionals[1]), json);
  } else if (command == "watch") {
    expect_arguments(positionals, 0, 1);
    imucal::ctl::WatchOptions options;
    if (positionals.size() > 1) options.device = std::string(positionals[1]);
    options.rate_hz = args.get_double("--rate");
    if (options.rate_hz && !(*options.rate_hz > 0.0))
      throw ConfigError("--rate: must be positive (Hz)");
    options.samples = args.has("--samples");
    options.json = json;
    Client client(socket_path(args));
    return imucal::ctl::run_watch(client, options);
  } else if (command == "web") {
    expect_arguments(positionals, 0, 1);
    imucal::ctl::WebOptions options;
    if (positionals.size() > 1) options.device = std::string(positionals[1]);
    if (const auto listen = args.value("--listen")) options.listen = std::string(*listen);
    if (const auto root = args.value("--root")) options.root = std::string(*root);
    options.rate_hz = args.get_double("--rate");
    if (options.rate_hz && !(*options.rate_hz > 0.0)) throw ConfigError("--rate: must be positive (Hz)");
    Client client(socket_path(args));
    return imucal::ctl::run_web(client, options);
  } else {
    throw ConfigError("unknown command '" + command + "'");
  }

  Client client(socket_path(args));
  const Json result = client.call(method, params);
  print(json ? result.dump() + "\n" : render(result));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Every ConfigError here is the command line's: it is followed by the hint to --help.
  return imucal::run_main({"imucalctl", "Run 'imucalctl --help' for the commands.\n", nullptr}, [&] {
    return imucal::parse_command_line([&] {
      const imucal::cli::ParsedArgs args(argc, argv, kOptions);
      if (imucal::cli::answered_help_or_version(args, kUsage, "imucalctl " IMUCAL_VERSION)) return 0;
      return run(args);
    });
  });
}
