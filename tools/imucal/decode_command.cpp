// imucal decode: runs a capture through its protocol decoder (the replay transport, as fast as
// possible) and writes the sample CSV (docs/contracts.md §2); the decoder's counters go to standard error
// as one JSON line.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/cli_args.hpp"
#include "core/run_main.hpp"
#include "command.hpp"
#include "imucal/core/error.hpp"
#include "capture/capture_format.hpp"
#include "capture/capture_player.hpp"
#include "io/sample_csv_writer.hpp"
#include "protocol/decoder_counters.hpp"
#include "protocol/function_sink.hpp"
#include "protocol/protocol_descriptor.hpp"

namespace imucal::cli {
namespace {

constexpr const char* kDecodeUsage =
    "usage: imucal decode CAPTURE [--protocol auto|NAME] [--layout NAME|FILE] [--options JSON]\n"
    "                     [-o OUT.csv | --list]\n"
    "  CAPTURE: an imucal capture (serial or HID records), candump -l log, MAVLink .tlog,\n"
    "  PX4 ULog, ROS 1 or ROS 2 (MCAP) bag, ArduPilot DataFlash .bin or .log, sample CSV or a raw\n"
    "  byte dump (mavlink, witmotion, csv lines). Samples keep the frames' own time; without\n"
    "  one, the arrival time of their record, or for a raw dump the time the bytes take at\n"
    "  the options' \"baud\" (default 115200, 10 bits a byte).\n"
    "  --list: instead of samples, one line per sensor stream the log holds (topic or message,\n"
    "  instance, records, rate, device_id), for choosing one with --options.\n";

constexpr OptionSpec kDecodeOptions[] = {OptionSpec{"--help", false, "-h"}, OptionSpec{"--protocol"},
                                   OptionSpec{"--layout"}, OptionSpec{"--options"},
                                   OptionSpec{"--output", true, "-o"},
                                   OptionSpec{"--list", false}};

// --list: the whole capture through the decoder, then its sources, one JSON object a line.
int list_sources(capture::CapturePlayer& player) {
  protocol::FunctionSink sink([](const ImuSample&) {});
  while (player.play(std::chrono::nanoseconds::zero(), sink)) {
  }
  const nlohmann::json sources = player.sources();
  if (sources.empty()) {
    std::fprintf(stderr, "imucal decode: protocol \"%s\" carries one stream; nothing to list\n",
                 std::string(player.protocol()).c_str());
  }
  for (const nlohmann::json& s : sources) std::printf("%s\n", s.dump().c_str());
  nlohmann::json report = protocol::to_json(player.decoder_counters());
  report["protocol"] = std::string(player.protocol());
  report["format"] = std::string(player.format());
  std::fprintf(stderr, "%s\n", report.dump().c_str());
  return 0;
}

}  // namespace

int run_decode(int argc, char** argv) {
  return run_main({"imucal decode", kDecodeUsage, nullptr}, [&] {
    std::string input, output;
    bool list = false;
    capture::CapturePlayerOptions options;
    options.speed = 0.0;
    const bool help = parse_command_line([&] {
      const ParsedArgs parsed(argc, argv, kDecodeOptions);
      if (parsed.has("--help")) return true;
      if (parsed.positionals().size() != 1) throw ConfigError("decode: expected one CAPTURE");
      input = std::string(parsed.positionals()[0]);
      output = std::string(parsed.value("--output").value_or("-"));
      list = parsed.has("--list");
      if (list && parsed.value("--output")) throw ConfigError("--list: writes no samples (no -o)");
      options.protocol = std::string(parsed.value("--protocol").value_or("auto"));
      options.decoder_options = decoder_options_from(parsed);
      return false;
    });
    if (help) {
      std::fputs(kDecodeUsage, stdout);
      return 0;
    }
    capture::CapturePlayer player(input, options);
    if (list) return list_sources(player);
    const protocol::ProtocolDescriptor* descriptor = protocol::find_protocol(player.protocol());
    const bool with_temperature = descriptor != nullptr && descriptor->reports_temperature;
    std::unique_ptr<io::SampleCsvWriter> writer =
        output == "-" ? std::make_unique<io::SampleCsvWriter>(stdout, "<stdout>", with_temperature)
                      : std::make_unique<io::SampleCsvWriter>(output, with_temperature);
    protocol::FunctionSink sink([&](const ImuSample& s) { writer->write(s); });
    while (player.play(std::chrono::nanoseconds::zero(), sink)) {
    }
    writer->finish();
    nlohmann::json report = protocol::to_json(player.decoder_counters());
    report["protocol"] = std::string(player.protocol());
    report["format"] = std::string(player.format());
    if (descriptor != nullptr) report["axes"] = std::string(descriptor->axes);
    if (player.truncated_records() > 0) report["truncated_records"] = player.truncated_records();
    // per component and message where the protocol tells them apart (MAVLink), per topic or
    // message instance for logs
    if (const nlohmann::json sources = player.sources(); !sources.empty()) report["sources"] = sources;
    std::fprintf(stderr, "%s\n", report.dump().c_str());
    return 0;
  });
}

}  // namespace imucal::cli
