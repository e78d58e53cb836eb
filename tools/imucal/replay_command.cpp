// imucal replay: runs a capture through the same ring, worker pipeline and filter as the
// daemon, on the capture's own clock, and prints the final calibration.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "core/cli_args.hpp"
#include "core/run_main.hpp"
#include "command.hpp"
#include "imucal/core/error.hpp"
#include "filter/filter_config.hpp"
#include "imucal/filter/filter_options.hpp"
#include "capture/capture_format.hpp"
#include "capture/capture_player.hpp"
#include "protocol/decoder_counters.hpp"
#include "protocol/sample_sink.hpp"
#include "pipeline/device_pipeline.hpp"
#include "pipeline/sample_ring.hpp"
#include "sim/truth_json.hpp"
#include "core/units.hpp"

namespace imucal::cli {
namespace {

constexpr const char* kReplayUsage =
    "usage: imucal replay INPUT [--protocol auto|csv|mavlink|tlog|witmotion|candump|hidrec]\n"
    "                     [--layout NAME|FILE] [--options JSON] [--method robust|paper]\n"
    "                     [--filter JSON] [--model scale|scale_bias|full]\n"
    "                     [--reference attitude|accel]\n"
    "                     [--accel-model none|bias|scale_bias|full]\n"
    "                     [--mag-model none|hard_iron|soft_iron]\n"
    "                     [--speed max|FACTOR] [--rate-hz HZ] [--device NAME] [--json]\n"
    "                     [--trace FILE] [--trace-rate-hz HZ] [--truth TRUTH.json] [--quiet]\n"
    "  INPUT: an imucal capture, candump -l log, MAVLink .tlog, sample CSV or a raw byte\n"
    "  dump; --protocol auto recognises it by content. --layout names the HID or CAN layout,\n"
    "  --options gives the decoder's options object (JSON). --filter gives a \"filter\" object\n"
    "  as in the daemon's configuration file; the single options above override it.\n";

constexpr double kMinTickRate_hz = 10.0;
constexpr double kMaxTickRate_hz = 2000.0;

struct ReplayArgs {
  std::string input;
  std::string protocol = "auto";
  nlohmann::json decoder_options;  // null: the capture's own
  filter::FilterOptions filter;
  double speed = 0.0;  // 0: as fast as possible
  double rate_hz = 200.0;
  std::string device = "imu0";
  bool json = false;
  bool quiet = false;
  std::string trace_path;
  double trace_rate_hz = 10.0;
  std::string truth_path;  // a simulator truth JSON to print the errors against
};

constexpr OptionSpec kReplayOptions[] = {
    OptionSpec{"--help", false, "-h"}, OptionSpec{"--protocol"}, OptionSpec{"--layout"},
    OptionSpec{"--options"}, OptionSpec{"--filter"}, OptionSpec{"--method"},
    OptionSpec{"--model"},  OptionSpec{"--reference"}, OptionSpec{"--accel-model"},
    OptionSpec{"--mag-model"}, OptionSpec{"--speed"},
    OptionSpec{"--rate-hz"}, OptionSpec{"--device"}, OptionSpec{"--json", false},
    OptionSpec{"--quiet", false}, OptionSpec{"--trace"}, OptionSpec{"--trace-rate-hz"},
    OptionSpec{"--truth"},
};

double positive(const ParsedArgs& parsed, std::string_view name, double fallback) {
  const auto value = parsed.get_double(name);
  if (!value) return fallback;
  if (!(*value > 0.0)) throw ConfigError(std::string(name) + ": must be positive");
  return *value;
}

template <typename T, typename Parse>
void choose(const ParsedArgs& parsed, std::string_view name, Parse parse, T& out,
            const char* choices) {
  if (const auto text = parsed.value(name)) {
    const auto chosen = parse(*text);
    if (!chosen)
      throw ConfigError(std::string(name) + ": expected " + choices + ", got '" +
                        std::string(*text) + "'");
    out = *chosen;
  }
}

ReplayArgs parse_args(int argc, char** argv) {
  const ParsedArgs parsed(argc, argv, kReplayOptions);
  ReplayArgs a;
  if (parsed.has("--help")) {
    std::fputs(kReplayUsage, stdout);
    std::exit(0);
  }
  if (parsed.positionals().size() != 1)
    throw ConfigError(parsed.positionals().empty() ? "replay: no INPUT given"
                                                   : "replay: more than one INPUT given");
  a.input = std::string(parsed.positionals()[0]);
  a.protocol = std::string(parsed.value("--protocol").value_or("auto"));
  a.decoder_options = decoder_options_from(parsed);
  if (const auto text = parsed.value("--filter")) {
    const nlohmann::json object = nlohmann::json::parse(*text, nullptr, false);
    if (object.is_discarded() || !object.is_object())
      throw ConfigError("--filter: expected a JSON object (the configuration's \"filter\")");
    a.filter = filter::parse_filter_options(object, a.filter, "--filter");
  }
  const filter::Method method_before = a.filter.method;
  choose(parsed, "--method", filter::parse_method, a.filter.method, "robust or paper");
  if (a.filter.method != method_before)  // the method's own accelerometer model, unless chosen below
    a.filter.accel_model = filter::default_accel_model(a.filter.method);
  choose(parsed, "--model", filter::parse_model, a.filter.model, "scale, scale_bias or full");
  choose(parsed, "--reference", filter::parse_reference, a.filter.reference, "attitude or accel");
  choose(parsed, "--accel-model", filter::parse_accel_model, a.filter.accel_model,
         "none, bias, scale_bias or full");
  choose(parsed, "--mag-model", filter::parse_mag_model, a.filter.mag_model,
         "none, hard_iron or soft_iron");
  if (const auto speed = parsed.value("--speed"); speed && *speed != "max")
    a.speed = positive(parsed, "--speed", 1.0);
  a.rate_hz = positive(parsed, "--rate-hz", a.rate_hz);
  // The daemon's range for its "rate_hz" setting (README, configuration).
  if (a.rate_hz < kMinTickRate_hz || a.rate_hz > kMaxTickRate_hz)
    throw ConfigError("--rate-hz: expected a number in [10, 2000]");
  a.device = std::string(parsed.value("--device").value_or("imu0"));
  a.json = parsed.has("--json");
  a.quiet = parsed.has("--quiet");
  a.trace_path = std::string(parsed.value("--trace").value_or(""));
  a.trace_rate_hz = positive(parsed, "--trace-rate-hz", a.trace_rate_hz);
  a.truth_path = std::string(parsed.value("--truth").value_or(""));
  return a;
}

// The reader thread's sink: offline replay must not lose samples, so it waits for room.
class RingSink final : public protocol::SampleSink {
 public:
  explicit RingSink(SampleRing& ring) : ring_(ring) {}
  void on_sample(const ImuSample& sample) override { ring_.push_wait(sample); }

 private:
  SampleRing& ring_;
};

class TraceWriter {
 public:
  TraceWriter(const std::string& path, double rate_hz) : period_s_(1.0 / rate_hz) {
    if (path.empty()) return;
    file_ = std::fopen(path.c_str(), "w");
    if (!file_) throw InputError(path + ": cannot open for writing");
    std::fputs(
        "time_s,scale_x,scale_y,scale_z,scale_sigma_x,scale_sigma_y,scale_sigma_z,"
        "bias_x_radps,bias_y_radps,bias_z_radps,bias_sigma_x_radps,bias_sigma_y_radps,"
        "bias_sigma_z_radps,converged\n",
        file_);
  }
  ~TraceWriter() {
    if (file_) std::fclose(file_);
  }
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  // writes a row when a period has passed since the last one, or always when final
  void maybe_write(double time_s, const filter::Calibrator& calibrator, bool final_row = false) {
    if (!file_ || (time_s < next_s_ && !final_row)) return;
    next_s_ = time_s + period_s_;
    const auto c = calibrator.calibration();
    const auto s = c.scale();
    std::fprintf(file_, "%.6f,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%d\n",
                 time_s, s.x(), s.y(), s.z(), c.scale_sigma.x(), c.scale_sigma.y(),
                 c.scale_sigma.z(), c.bias_radps.x(), c.bias_radps.y(), c.bias_radps.z(),
                 c.bias_sigma_radps.x(), c.bias_sigma_radps.y(), c.bias_sigma_radps.z(),
                 c.converged ? 1 : 0);
  }

 private:
  std::FILE* file_ = nullptr;
  double period_s_;
  double next_s_ = -1e300;
};

void print_table(const filter::Calibration& c, const sim::SimTruth* truth) {
  std::printf("device %s  method %s  model %s  reference %s\n", c.device.c_str(),
              std::string(filter::to_string(c.method)).c_str(),
              std::string(filter::to_string(c.model)).c_str(),
              std::string(filter::to_string(c.reference)).c_str());
  if (truth)
    std::printf("%-4s %10s %9s %9s %10s | %12s %9s %12s %10s | %s\n", "axis", "scale", "±σ", "truth",
                "error", "bias rad/s", "±σ", "truth", "error", "observable");
  else
    std::printf("%-4s %10s %9s | %12s %9s | %s\n", "axis", "scale", "±σ", "bias rad/s", "±σ",
                "observable");
  const char* axes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    if (truth)
      std::printf("%-4s %10.6f %9.1e %9.6f %+10.2e | %12.6f %9.1e %12.6f %+10.2e | %s\n", axes[i],
                  c.matrix(i, i), c.scale_sigma[i], truth->scale[i],
                  c.matrix(i, i) - truth->scale[i], c.bias_radps[i], c.bias_sigma_radps[i],
                  truth->bias_radps[i], c.bias_radps[i] - truth->bias_radps[i],
                  c.observable[i] ? "yes" : "no");
    else
      std::printf("%-4s %10.6f %9.1e | %12.6f %9.1e | %s\n", axes[i], c.matrix(i, i),
                  c.scale_sigma[i], c.bias_radps[i], c.bias_sigma_radps[i],
                  c.observable[i] ? "yes" : "no");
  }
  if (c.model == filter::GyroModel::full) {
    std::printf("H =\n");
    for (int r = 0; r < 3; ++r)
      std::printf("  [%10.6f %10.6f %10.6f]\n", c.matrix(r, 0), c.matrix(r, 1), c.matrix(r, 2));
  }
  if (c.accel_model != filter::AccelModel::none) {
    std::printf("accel (%s)\n", std::string(filter::to_string(c.accel_model)).c_str());
    if (truth)
      std::printf("%-4s %12s %9s %9s %10s | %10s %9s %9s %10s | %s\n", "axis", "offset m/s²",
                  "±σ", "truth", "error", "scale", "±σ", "truth", "error", "observable");
    else
      std::printf("%-4s %12s %9s | %10s %9s | %s\n", "axis", "offset m/s²", "±σ", "scale",
                  "±σ", "observable");
    const filter::AccelCalibration& a = c.accel;
    for (int i = 0; i < 3; ++i) {
      const char* observable = a.observable[static_cast<std::size_t>(i)] ? "yes" : "no";
      if (truth)
        std::printf("%-4s %12.5f %9.1e %9.5f %+10.2e | %10.6f %9.1e %9.6f %+10.2e | %s\n",
                    axes[i], a.bias_mps2[i], a.bias_sigma_mps2[i], truth->accel_bias_mps2[i],
                    a.bias_mps2[i] - truth->accel_bias_mps2[i], a.matrix(i, i), a.scale_sigma[i],
                    truth->accel_scale[i], a.matrix(i, i) - truth->accel_scale[i], observable);
      else
        std::printf("%-4s %12.5f %9.1e | %10.6f %9.1e | %s\n", axes[i], a.bias_mps2[i],
                    a.bias_sigma_mps2[i], a.matrix(i, i), a.scale_sigma[i], observable);
    }
  }
  if (c.mag_model != filter::MagModel::none) {
    const filter::MagCalibration& m = c.mag;
    std::printf("mag (%s)  field %.2f µT\n", std::string(filter::to_string(c.mag_model)).c_str(),
                m.field_uT);
    if (truth)
      std::printf("%-4s %12s %9s %9s %10s | %s\n", "axis", "hard iron µT", "±σ", "truth",
                  "error", "observable");
    else
      std::printf("%-4s %12s %9s | %s\n", "axis", "hard iron µT", "±σ", "observable");
    for (int i = 0; i < 3; ++i) {
      const char* observable = m.observable[static_cast<std::size_t>(i)] ? "yes" : "no";
      if (truth)
        std::printf("%-4s %12.3f %9.1e %9.3f %+10.2e | %s\n", axes[i], m.hard_iron_uT[i],
                    m.hard_iron_sigma_uT[i], truth->hard_iron_uT[i],
                    m.hard_iron_uT[i] - truth->hard_iron_uT[i], observable);
      else
        std::printf("%-4s %12.3f %9.1e | %s\n", axes[i], m.hard_iron_uT[i],
                    m.hard_iron_sigma_uT[i], observable);
    }
    if (c.mag_model == filter::MagModel::soft_iron) {
      std::printf("Sm (determinant 1) ±σ =\n");
      for (int r = 0; r < 3; ++r)
        std::printf("  [%10.6f ±%7.1e %10.6f ±%7.1e %10.6f ±%7.1e]\n", m.soft_iron(r, 0),
                    m.soft_iron_sigma(r, 0), m.soft_iron(r, 1), m.soft_iron_sigma(r, 1), m.soft_iron(r, 2),
                    m.soft_iron_sigma(r, 2));
    }
  }
  std::printf("converged %s  samples %llu  updates %llu  time %.1f s\n",
              c.converged ? "yes" : "no", static_cast<unsigned long long>(c.samples),
              static_cast<unsigned long long>(c.updates), c.time_s);
  // what the capture lacked (docs/guidance.md §4)
  for (std::size_t i = 0; i < c.needs.size(); ++i)
    std::printf("%s %s\n", i == 0 ? "needs:" : "      ", c.needs[i].text.c_str());
}

}  // namespace

int run_replay(int argc, char** argv) {
  return run_main({"imucal replay", kReplayUsage, nullptr}, [&] {
    const ReplayArgs args = parse_command_line([&] { return parse_args(argc, argv); });
    std::optional<sim::SimTruth> truth;
    if (!args.truth_path.empty()) truth = sim::read_truth_json(args.truth_path);
    capture::CapturePlayerOptions player_options;
    player_options.protocol = args.protocol;
    player_options.decoder_options = args.decoder_options;
    player_options.speed = args.speed;
    // A malformed sample CSV row is an error here, reported with its file and line.
    player_options.strict = true;
    capture::CapturePlayer player(args.input, player_options);
    DevicePipeline pipeline(args.filter, args.rate_hz);
    TraceWriter trace(args.trace_path, args.trace_rate_hz);
    SampleRing ring(8192);
    const bool progress_bar = !args.quiet && isatty(STDERR_FILENO);

    std::atomic<bool> reader_done{false};
    std::atomic<double> progress{0.0};
    std::exception_ptr reader_error;
    // The reader thread only decodes and pushes, exactly like a live transport.
    std::thread reader_thread([&] {
      try {
        RingSink sink(ring);
        const auto wall_start = std::chrono::steady_clock::now();
        for (;;) {
          const auto elapsed = args.speed > 0.0 ? std::chrono::steady_clock::now() - wall_start
                                                : std::chrono::steady_clock::duration::zero();
          const auto next = player.play(
              std::chrono::duration_cast<std::chrono::nanoseconds>(elapsed), sink);
          progress.store(player.progress(), std::memory_order_relaxed);
          if (!next) break;
          if (args.speed > 0.0 && *next > elapsed)
            std::this_thread::sleep_until(
                wall_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(*next));
        }
      } catch (...) {
        reader_error = std::current_exception();
      }
      reader_done.store(true, std::memory_order_release);
    });

    int last_percent = -1;
    auto consume = [&](const ImuSample& s) {
      if (pipeline.push(s)) trace.maybe_write(pipeline.last_tick().time_s, pipeline.calibrator());
    };
    for (;;) {
      const bool done = reader_done.load(std::memory_order_acquire);
      const std::size_t n = ring.drain(consume);
      if (done && n == 0) break;
      if (n == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
      if (progress_bar) {
        const int percent =
            static_cast<int>(progress.load(std::memory_order_relaxed) * 100.0);
        if (percent != last_percent) {
          last_percent = percent;
          std::fprintf(stderr, "\r[%-50.*s] %3d%%", percent / 2,
                       "##################################################", percent);
        }
      }
    }
    reader_thread.join();
    if (progress_bar) std::fputs("\n", stderr);
    if (reader_error) std::rethrow_exception(reader_error);
    pipeline.finish();
    trace.maybe_write(pipeline.last_tick().time_s, pipeline.calibrator(), true);

    auto calibration = pipeline.calibration();
    calibration.device = args.device;
    const auto& counters = pipeline.resampler_counters();
    const auto& timeline = pipeline.timeline_counters();
    if (!args.quiet)
      std::fprintf(stderr,
                   "imucal replay: %llu samples, %llu ticks, %llu gaps, %llu non-monotonic, %llu time outliers, "
                   "%llu clock restarts\n",
                   static_cast<unsigned long long>(counters.samples),
                   static_cast<unsigned long long>(counters.ticks),
                   static_cast<unsigned long long>(counters.gaps),
                   static_cast<unsigned long long>(counters.non_monotonic),
                   static_cast<unsigned long long>(timeline.time_outliers),
                   static_cast<unsigned long long>(timeline.clock_restarts));
    if (!args.quiet)
      std::fprintf(stderr, "imucal replay: filter %s\n",
                   filter::to_json(pipeline.calibrator().counters()).dump().c_str());
    if (!args.quiet && player.format() != "sample CSV") {
      nlohmann::json report = protocol::to_json(player.decoder_counters());
      report["protocol"] = std::string(player.protocol());
      std::fprintf(stderr, "imucal replay: decoder %s\n", report.dump().c_str());
    }
    if (!args.quiet && player.truncated_records() > 0)
      std::fprintf(stderr, "imucal replay: %s: last record cut off (ignored)\n",
                   args.input.c_str());
    // Several streams and no option to choose: which one is the user's to say.
    if (const std::string_view choice = player.choice_needed(); !choice.empty()) {
      std::fprintf(stderr, "imucal replay: %s: %s\n", args.input.c_str(), std::string(choice).c_str());
      return 2;
    }
    // Input that cannot be calibrated is an error, not the prior printed as a result.
    auto problem = pipeline.input().problem(counters.ticks, true, player.protocol());
    if (!problem && args.filter.method == filter::Method::paper)
      problem = pipeline.input().paper_start_problem();
    if (problem) {
      std::fprintf(stderr, "imucal replay: %s: cannot calibrate (%s): %s\n", args.input.c_str(),
                   std::string(problem->code).c_str(), problem->message.c_str());
      return 1;
    }
    if (args.json) {
      std::printf("%s\n", filter::to_json_text(calibration).c_str());
    } else {
      print_table(calibration, truth ? &*truth : nullptr);
    }
    return 0;
  });
}

}  // namespace imucal::cli
