#include "imucal/daemon/filter_config.hpp"

#include <span>
#include <string_view>

#include "imucal/protocol/option_reader.hpp"

namespace imucal::daemon {
namespace {

template <typename Settings>
struct NumberField {
  std::string_view key;
  double Settings::*member;
  double min;
  double max;
};

using PaperField = NumberField<filter::PaperSettings>;
using RobustField = NumberField<filter::RobustSettings>;

// One row per setting: the key is the field's name; bounds reject values no device has.
constexpr PaperField kPaperFields[] = {
    {"rate_process_radps", &filter::PaperSettings::rate_process_radps, 0.0, 10.0},
    {"rate_measurement_radps", &filter::PaperSettings::rate_measurement_radps, 1e-9, 10.0},
    {"param_process", &filter::PaperSettings::param_process, 0.0, 1.0},
    {"reference_measurement_radps", &filter::PaperSettings::reference_measurement_radps, 1e-9,
     100.0},
    {"initial_scale_sigma", &filter::PaperSettings::initial_scale_sigma, 1e-9, 10.0},
    {"initial_bias_sigma_radps", &filter::PaperSettings::initial_bias_sigma_radps, 1e-9, 10.0},
};

constexpr RobustField kRobustFields[] = {
    {"rate_process_radps", &filter::RobustSettings::rate_process_radps, 1e-9, 10.0},
    {"gyro_noise_radps", &filter::RobustSettings::gyro_noise_radps, 0.0, 10.0},
    {"accel_noise_mps2", &filter::RobustSettings::accel_noise_mps2, 0.0, 100.0},
    {"mag_noise_uT", &filter::RobustSettings::mag_noise_uT, 0.0, 1000.0},
    {"tilt_floor_rad", &filter::RobustSettings::tilt_floor_rad, 0.0, 1.0},
    {"heading_floor_rad", &filter::RobustSettings::heading_floor_rad, 0.0, 1.0},
    {"bias_instability_radps_per_sqrt_s",
     &filter::RobustSettings::bias_instability_radps_per_sqrt_s, 0.0, 1.0},
    {"initial_scale_sigma", &filter::RobustSettings::initial_scale_sigma, 1e-9, 10.0},
    {"initial_bias_sigma_radps", &filter::RobustSettings::initial_bias_sigma_radps, 1e-9, 10.0},
    {"initial_misalignment_sigma", &filter::RobustSettings::initial_misalignment_sigma, 1e-9,
     1.0},
    {"initial_accel_bias_sigma_mps2", &filter::RobustSettings::initial_accel_bias_sigma_mps2,
     1e-9, 100.0},
    {"initial_accel_scale_sigma", &filter::RobustSettings::initial_accel_scale_sigma, 1e-9, 10.0},
    {"initial_hard_iron_sigma_uT", &filter::RobustSettings::initial_hard_iron_sigma_uT, 1e-9,
     1000.0},
    {"gravity_mps2", &filter::RobustSettings::gravity_mps2, 9.7, 9.9},
    {"static_min_s", &filter::RobustSettings::static_min_s, 0.05, 60.0},
    {"fix_interval_s", &filter::RobustSettings::fix_interval_s, 0.05, 600.0},
    {"mag_fix_rate_hz", &filter::RobustSettings::mag_fix_rate_hz, 0.0, 1000.0},
    {"rate_model_error", &filter::RobustSettings::rate_model_error, 0.0, 1.0},
    {"mag_timing_s", &filter::RobustSettings::mag_timing_s, 0.0, 1.0},
    {"chi2_gate", &filter::RobustSettings::chi2_gate, 1.0, 1e6},
    {"field_norm_gate", &filter::RobustSettings::field_norm_gate, 1e-4, 1.0},
    {"dip_gate_rad", &filter::RobustSettings::dip_gate_rad, 1e-4, 3.2},
};

template <typename Settings>
void read_fields(const nlohmann::json* object, const std::string& context,
                 std::span<const NumberField<Settings>> fields, Settings& settings) {
  if (object == nullptr) return;
  protocol::OptionReader reader(*object, context);
  for (const auto& f : fields)
    settings.*f.member = reader.get_number(f.key, settings.*f.member, f.min, f.max);
  reader.finish();
}

template <typename Settings>
nlohmann::json write_fields(std::span<const NumberField<Settings>> fields,
                            const Settings& settings) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& f : fields) out[std::string(f.key)] = settings.*f.member;
  return out;
}

}  // namespace

filter::FilterOptions parse_filter_options(const nlohmann::json& object,
                                           const filter::FilterOptions& base,
                                           const std::string& context) {
  filter::FilterOptions options = base;
  protocol::OptionReader reader(object, context);
  options.method = *filter::parse_method(reader.get_choice(
      "method", std::string(filter::to_string(options.method)), {"robust", "paper"}));
  options.model = *filter::parse_model(reader.get_choice(
      "model", std::string(filter::to_string(options.model)), {"scale", "scale_bias", "full"}));
  options.reference = *filter::parse_reference(reader.get_choice(
      "reference", std::string(filter::to_string(options.reference)), {"attitude", "accel"}));
  options.accel_model = *filter::parse_accel_model(
      reader.get_choice("accel_model", std::string(filter::to_string(options.accel_model)),
                        {"none", "bias", "scale_bias", "full"}));
  options.mag_model = *filter::parse_mag_model(
      reader.get_choice("mag_model", std::string(filter::to_string(options.mag_model)),
                        {"none", "hard_iron", "soft_iron"}));
  if (options.method == filter::Method::paper && options.model == filter::GyroModel::full)
    reader.fail("model", "the paper method estimates \"scale\" or \"scale_bias\" only");
  if (const auto conflict = filter::find_model_conflict(options))
    reader.fail(conflict->key, conflict->reason);
  read_fields<filter::PaperSettings>(reader.raw("paper"), reader.key_path("paper"), kPaperFields,
                                     options.paper);
  read_fields<filter::RobustSettings>(reader.raw("robust"), reader.key_path("robust"),
                                      kRobustFields, options.robust);
  reader.finish();
  return options;
}

nlohmann::json to_json(const filter::FilterOptions& options) {
  return {{"method", filter::to_string(options.method)},
          {"model", filter::to_string(options.model)},
          {"reference", filter::to_string(options.reference)},
          {"accel_model", filter::to_string(options.accel_model)},
          {"mag_model", filter::to_string(options.mag_model)},
          {"paper", write_fields<filter::PaperSettings>(kPaperFields, options.paper)},
          {"robust", write_fields<filter::RobustSettings>(kRobustFields, options.robust)}};
}

}  // namespace imucal::daemon
