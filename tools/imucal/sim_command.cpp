// imucal sim: writes a simulated capture (docs/contracts.md §2 sample CSV) and its ground truth.
#include <array>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <string_view>

#include "core/cli_args.hpp"
#include "core/run_main.hpp"
#include "command.hpp"
#include "imucal/core/error.hpp"
#include "core/imu_sample.hpp"
#include "io/sample_csv_writer.hpp"
#include "sim/imu_simulator.hpp"
#include "sim/scenario.hpp"
#include "sim/sim_config.hpp"
#include "sim/truth_json.hpp"
#include "wire_capture_writer.hpp"

namespace imucal::cli {

namespace {

constexpr std::string_view kSimUsage = R"(usage: imucal sim SCENARIO [options] [-o OUT] [--truth OUT.json]
                  [--protocol csv|mavlink|tlog|witmotion|candump|hid [--layout NAME|FILE]]

Writes a simulated IMU capture as a sample CSV (stdout when -o is missing or "-") and,
with --truth, the ground truth as JSON. Nav frame: x magnetic north, y west, z up.
With --protocol, the capture is the device's wire format instead, quantised as the device
would send it: an imucal capture file (csv lines, mavlink, witmotion, hid with --layout), a
MAVLink .tlog (tlog) or a candump -l log (candump with --layout, e.g. bosch-mm7). Sensors the
format cannot carry are left out.

Scenarios:
  paper    the paper's experiment: 18 rotations of 10 s (+/- pairs about x, y, z), pauses between
  tumble   smooth random rotations (10-20 s, peak 2-4 rad/s) between static breaks (3-6 s)
  static   at rest, level (or --random-attitude)

Options (defaults in brackets):
  -o, --output FILE                 sample CSV [stdout]
  --truth FILE                      ground-truth JSON
  --seed N                          random seed [1]
  --rate-hz HZ                      gyro and accel rate [200]
  --duration-s S                    run length [paper 400, tumble 300, static 60]
  --scale SX,SY,SZ                  gyro scale factors [1,1,1]
  --bias-radps BX,BY,BZ             gyro bias at t = 0, rad/s [0,0,0]
  --misalignment-rad SIGMA          sigma of the off-diagonal misalignment terms [0]
  --gyro-noise-radps SIGMA          gyro white noise per sample [0.005]
  --accel-noise-mps2 SIGMA          accel white noise per sample [0.02]
  --mag-noise-uT SIGMA              mag white noise per sample [0.2]
  --bias-rw-radps-per-sqrt-s SIGMA  gyro bias random walk [0]
  --accel-bias-mps2 BX,BY,BZ        accelerometer offsets, m/s^2 [0,0,0]
  --accel-scale SX,SY,SZ            accelerometer scale factors [1,1,1]
  --hard-iron-uT HX,HY,HZ           magnetometer hard-iron offsets, uT [0,0,0]
  --soft-iron SIGMA                 sigma of each entry of the symmetric soft-iron deviation
                                    from the identity [0]
  --field-uT F                      Earth field intensity [50]
  --dip-deg I                       field inclination, positive down [60]
  --mag-rate-hz HZ                  magnetometer rate, <= --rate-hz [= --rate-hz]
  --jitter-s SIGMA                  sample-instant jitter, clipped to 0.4/rate [0]
  --disturbances N                  magnetic-disturbance episodes of 2-5 s, 5-20 uT [0]
  --lever-arm-m X,Y,Z               IMU offset from the rotation centre, body frame
                                    [tumble 0.06,-0.04,0.09; others 0,0,0]
  --rotation-rate-radps W           paper: rotation rate [0.5]
  --paper-axes AXES                 paper: the axes turned about, of x, y and z; the others'
                                    turns are rests [xyz]
  --temperature-degC T0             report the sensor's temperature, starting at T0 [none]
  --temperature-rise-degC DT        warming: T = T0 + DT (1 - exp(-t/tau)) [0]
  --temperature-time-constant-s TAU the warming's time constant [120]
  --bias-per-degC-radps KX,KY,KZ    gyro offset's change per degC, rad/s/degC [0,0,0]
  --random-attitude                 static: a fixed random attitude instead of level
  --protocol P                      wire format: csv, mavlink, tlog, witmotion, candump, hid
  --layout NAME|FILE                candump, hid: the CAN or HID layout
  --mavlink-message M               highres_imu, scaled_imu or raw_imu [highres_imu]
  -h, --help                        this text
)";

constexpr std::array kSimOptions{
    OptionSpec{"--output", true, "-o"},
    OptionSpec{"--truth"},
    OptionSpec{"--seed"},
    OptionSpec{"--rate-hz"},
    OptionSpec{"--duration-s"},
    OptionSpec{"--scale"},
    OptionSpec{"--bias-radps"},
    OptionSpec{"--misalignment-rad"},
    OptionSpec{"--gyro-noise-radps"},
    OptionSpec{"--accel-noise-mps2"},
    OptionSpec{"--mag-noise-uT"},
    OptionSpec{"--bias-rw-radps-per-sqrt-s"},
    OptionSpec{"--accel-bias-mps2"},
    OptionSpec{"--accel-scale"},
    OptionSpec{"--hard-iron-uT"},
    OptionSpec{"--soft-iron"},
    OptionSpec{"--field-uT"},
    OptionSpec{"--dip-deg"},
    OptionSpec{"--mag-rate-hz"},
    OptionSpec{"--jitter-s"},
    OptionSpec{"--disturbances"},
    OptionSpec{"--lever-arm-m"},
    OptionSpec{"--rotation-rate-radps"},
    OptionSpec{"--paper-axes"},
    OptionSpec{"--random-attitude", false},
    OptionSpec{"--temperature-degC"},
    OptionSpec{"--temperature-rise-degC"},
    OptionSpec{"--temperature-time-constant-s"},
    OptionSpec{"--bias-per-degC-radps"},
    OptionSpec{"--protocol"},
    OptionSpec{"--layout"},
    OptionSpec{"--mavlink-message"},
    OptionSpec{"--help", false, "-h"},
};

void set_if(double& field, std::optional<double> value) {
  if (value) field = *value;
}

// "xy", "z", "xyz": each axis at most once
std::array<bool, 3> parse_axes(std::string_view text) {
  std::array<bool, 3> axes{false, false, false};
  for (char c : text) {
    const std::size_t i = c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : 3;
    if (i == 3 || axes[i])
      throw ConfigError("--paper-axes: expected each of x, y and z at most once, got '" + std::string(text) + "'");
    axes[i] = true;
  }
  return axes;
}

sim::SimConfig config_from(const ParsedArgs& args) {
  if (args.positionals().size() != 1) {
    throw ConfigError(args.positionals().empty()
                          ? "SCENARIO: missing (paper, tumble or static; see --help)"
                          : "SCENARIO: exactly one expected, got '" +
                                std::string(args.positionals()[1]) + "' as well");
  }
  sim::SimConfig c = sim::kDefaultSimConfig;
  c.scenario = sim::parse_scenario(args.positionals()[0]);
  if (const auto seed = args.get_uint("--seed")) c.seed = *seed;
  set_if(c.rate_hz, args.get_double("--rate-hz"));
  if (const auto d = args.get_double("--duration-s")) c.duration_s = *d;
  if (const auto s = args.get_vec3("--scale")) c.scale = *s;
  if (const auto b = args.get_vec3("--bias-radps")) c.bias_radps = *b;
  set_if(c.misalignment_rad, args.get_double("--misalignment-rad"));
  set_if(c.gyro_noise_radps, args.get_double("--gyro-noise-radps"));
  set_if(c.accel_noise_mps2, args.get_double("--accel-noise-mps2"));
  set_if(c.mag_noise_uT, args.get_double("--mag-noise-uT"));
  set_if(c.bias_rw_radps_per_sqrt_s, args.get_double("--bias-rw-radps-per-sqrt-s"));
  if (const auto b = args.get_vec3("--accel-bias-mps2")) c.accel_bias_mps2 = *b;
  if (const auto s = args.get_vec3("--accel-scale")) c.accel_scale = *s;
  if (const auto h = args.get_vec3("--hard-iron-uT")) c.hard_iron_uT = *h;
  set_if(c.soft_iron, args.get_double("--soft-iron"));
  set_if(c.field_uT, args.get_double("--field-uT"));
  set_if(c.dip_deg, args.get_double("--dip-deg"));
  if (const auto m = args.get_double("--mag-rate-hz")) c.mag_rate_hz = *m;
  set_if(c.jitter_s, args.get_double("--jitter-s"));
  if (const auto n = args.get_int("--disturbances")) {
    if (*n < 0 || *n > 1000) {
      throw ConfigError("--disturbances: must be in [0, 1000], got " + std::to_string(*n));
    }
    c.disturbances = static_cast<int>(*n);
  }
  if (const auto r = args.get_vec3("--lever-arm-m")) c.lever_arm_m = *r;
  set_if(c.rotation_rate_radps, args.get_double("--rotation-rate-radps"));
  if (const auto axes = args.value("--paper-axes")) c.paper_axes = parse_axes(*axes);
  c.random_attitude = args.has("--random-attitude");
  if (const auto t = args.get_double("--temperature-degC")) c.temperature_degC = *t;
  set_if(c.temperature_rise_degC, args.get_double("--temperature-rise-degC"));
  set_if(c.temperature_time_constant_s, args.get_double("--temperature-time-constant-s"));
  if (const auto k = args.get_vec3("--bias-per-degC-radps")) c.bias_per_degC_radps = *k;
  sim::validate(c);
  return c;
}

int simulate(const sim::SimConfig& config, const std::string& output,
             const std::optional<std::string_view>& truth_path,
             const std::optional<WireCaptureOptions>& wire) {
  sim::ImuSimulator simulator(config);
  const bool to_stdout = output.empty() || output == "-";
  if (wire) {
    const auto writer = make_wire_capture_writer(*wire, to_stdout ? "/dev/stdout" : output);
    ImuSample sample;
    while (simulator.next(sample)) writer->write(sample);
    writer->finish();
    if (truth_path) sim::write_truth_json(simulator.truth(), std::string(*truth_path));
    return 0;
  }
  std::optional<io::SampleCsvWriter> writer;
  const bool with_temperature = config.temperature_degC.has_value();
  if (to_stdout) {
    writer.emplace(stdout, "<stdout>", with_temperature);
  } else {
    writer.emplace(output, with_temperature);
  }
  ImuSample sample;
  while (simulator.next(sample)) writer->write(sample);
  writer->finish();
  if (truth_path) sim::write_truth_json(simulator.truth(), std::string(*truth_path));
  return 0;
}

}  // namespace

int run_sim(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--") break;
    if (arg == "--help" || arg == "-h") {
      std::fputs(kSimUsage.data(), stdout);
      return 0;
    }
  }
  // A bad option is named without the (long) usage, which --help prints.
  return run_main({"imucal sim", {}, nullptr}, [&] {
    const ParsedArgs args(argc, argv, kSimOptions);
    const sim::SimConfig config = config_from(args);
    std::optional<WireCaptureOptions> wire;
    if (const auto protocol = args.value("--protocol")) {
      wire.emplace();
      wire->protocol = std::string(*protocol);
      wire->layout = std::string(args.value("--layout").value_or(""));
      wire->mavlink_message = std::string(args.value("--mavlink-message").value_or("highres_imu"));
    } else if (args.has("--layout") || args.has("--mavlink-message")) {
      throw ConfigError(std::string(args.has("--layout") ? "--layout" : "--mavlink-message") +
                        ": only with --protocol");
    }
    return simulate(config, std::string(args.value("--output").value_or("-")),
                    args.value("--truth"), wire);
  });
}

}  // namespace imucal::cli
