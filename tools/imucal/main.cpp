// imucal: the offline multi-tool (replay, sim, plot, …).
#include <cstdio>
#include <cstring>
#include <string_view>

#include "command.hpp"

namespace {

constexpr const char* kUsage =
    "usage: imucal COMMAND [ARGS]\n"
    "commands:\n"
    "  replay   run a capture through the calibration pipeline and print the result\n"
    "  sim      simulate an IMU experiment (sample CSV and truth JSON)\n"
    "  plot     plot a replay trace against the truth\n"
    "  decode   decode a capture into the sample CSV\n"
    "  emulate  play a capture into a pseudo-terminal: a mock serial device\n"
    "  capture  record a serial port or hidraw node into a capture file\n"
    "  version  print the version\n"
    "Run 'imucal COMMAND --help' for a command's options.\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string_view command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (command == "version" || command == "--version") {
    std::printf("imucal %s\n", IMUCAL_VERSION);
    return 0;
  }
  if (command == "replay") return imucal::cli::run_replay(argc - 1, argv + 1);
  if (command == "sim") return imucal::cli::run_sim(argc - 1, argv + 1);
  if (command == "plot") return imucal::cli::run_plot(argc - 1, argv + 1);
  if (command == "decode") return imucal::cli::run_decode(argc - 1, argv + 1);
  if (command == "emulate") return imucal::cli::run_emulate(argc - 1, argv + 1);
  if (command == "capture") return imucal::cli::run_capture(argc - 1, argv + 1);
  std::fprintf(stderr, "imucal: unknown command '%s'\n%s", argv[1], kUsage);
  return 2;
}
