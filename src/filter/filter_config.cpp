#include "filter/filter_config.hpp"

#include <span>
#include <string_view>

#include "core/option_reader.hpp"

namespace imucal::filter {
namespace {

template <typename Settings>
struct NumberField {
  std::string_view key;
  double Settings::*member;
  double min;
  double max;
};

using PaperField = NumberField<PaperSettings>;
using RobustField = NumberField<RobustSettings>;
using TargetField = NumberField<SettleTargets>;

// One row per setting: the key is the field's name; bounds reject values no device has.
constexpr PaperField kPaperFields[] = {
    {"rate_process_radps", &PaperSettings::rate_process_radps, 0.0, 10.0},
    {"rate_measurement_radps", &PaperSettings::rate_measurement_radps, 1e-9, 10.0},
    {"param_process", &PaperSettings::param_process, 0.0, 1.0},
    {"reference_measurement_radps", &PaperSettings::reference_measurement_radps, 1e-9,
     100.0},
    {"initial_scale_sigma", &PaperSettings::initial_scale_sigma, 1e-9, 10.0},
    {"initial_bias_sigma_radps", &PaperSettings::initial_bias_sigma_radps, 1e-9, 10.0},
};

constexpr RobustField kRobustFields[] = {
    {"rate_process_radps", &RobustSettings::rate_process_radps, 1e-9, 10.0},
    {"gyro_noise_radps", &RobustSettings::gyro_noise_radps, 0.0, 10.0},
    {"accel_noise_mps2", &RobustSettings::accel_noise_mps2, 0.0, 100.0},
    {"mag_noise_uT", &RobustSettings::mag_noise_uT, 0.0, 1000.0},
    {"tilt_floor_rad", &RobustSettings::tilt_floor_rad, 0.0, 1.0},
    {"heading_floor_rad", &RobustSettings::heading_floor_rad, 0.0, 1.0},
    {"bias_instability_radps_per_sqrt_s",
     &RobustSettings::bias_instability_radps_per_sqrt_s, 0.0, 1.0},
    {"initial_scale_sigma", &RobustSettings::initial_scale_sigma, 1e-9, 10.0},
    {"initial_bias_sigma_radps", &RobustSettings::initial_bias_sigma_radps, 1e-9, 10.0},
    {"initial_misalignment_sigma", &RobustSettings::initial_misalignment_sigma, 1e-9,
     1.0},
    {"initial_accel_bias_sigma_mps2", &RobustSettings::initial_accel_bias_sigma_mps2,
     1e-9, 100.0},
    {"initial_accel_scale_sigma", &RobustSettings::initial_accel_scale_sigma, 1e-9, 10.0},
    {"initial_accel_misalignment_sigma",
     &RobustSettings::initial_accel_misalignment_sigma, 1e-9, 1.0},
    {"initial_hard_iron_sigma_uT", &RobustSettings::initial_hard_iron_sigma_uT, 1e-9,
     1000.0},
    {"initial_soft_iron_sigma", &RobustSettings::initial_soft_iron_sigma, 1e-9, 1.0},
    {"initial_offset_thermal_slope_sigma_radps_per_degC",
     &RobustSettings::initial_offset_thermal_slope_sigma_radps_per_degC, 0.0, 0.1},
    {"gravity_mps2", &RobustSettings::gravity_mps2, 9.7, 9.9},
    {"gravity_norm_floor_mps2", &RobustSettings::gravity_norm_floor_mps2, 0.0, 1.0},
    {"static_min_s", &RobustSettings::static_min_s, 0.05, 60.0},
    {"fix_interval_s", &RobustSettings::fix_interval_s, 0.05, 600.0},
    {"mag_fix_rate_hz", &RobustSettings::mag_fix_rate_hz, 0.0, 1000.0},
    {"rate_model_error", &RobustSettings::rate_model_error, 0.0, 1.0},
    {"mag_timing_s", &RobustSettings::mag_timing_s, 0.0, 1.0},
    {"chi2_gate", &RobustSettings::chi2_gate, 1.0, 1e6},
    {"field_norm_gate", &RobustSettings::field_norm_gate, 1e-4, 1.0},
    {"dip_gate_rad", &RobustSettings::dip_gate_rad, 1e-4, 3.2},
};

// Each target between a share of noise no device reaches and its parameter's whole range.
constexpr TargetField kTargetFields[] = {
    {"gyro_scale", &SettleTargets::gyro_scale, 1e-6, 1.0},
    {"gyro_misalignment", &SettleTargets::gyro_misalignment, 1e-6, 1.0},
    {"gyro_offset_radps", &SettleTargets::gyro_offset_radps, 1e-7, 1.0},
    {"accel_offset_mps2", &SettleTargets::accel_offset_mps2, 1e-5, 10.0},
    {"accel_scale", &SettleTargets::accel_scale, 1e-6, 1.0},
    {"accel_misalignment", &SettleTargets::accel_misalignment, 1e-6, 1.0},
    {"hard_iron_uT", &SettleTargets::hard_iron_uT, 1e-3, 1000.0},
    {"soft_iron", &SettleTargets::soft_iron, 1e-6, 1.0},
};

template <typename Settings>
void read_fields(const nlohmann::json* object, const std::string& context,
                 std::span<const NumberField<Settings>> fields, Settings& settings) {
  if (object == nullptr) return;
  imucal::OptionReader reader(*object, context);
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

FilterOptions parse_filter_options(const nlohmann::json& object,
                                           const FilterOptions& base,
                                           const std::string& context) {
  FilterOptions options = base;
  imucal::OptionReader reader(object, context);
  options.method = *parse_method(reader.get_choice(
      "method", std::string(to_string(options.method)), {"robust", "paper"}));
  // a method chosen here brings its own accelerometer model, unless one is chosen here too
  if (options.method != base.method && !reader.has("accel_model"))
    options.accel_model = default_accel_model(options.method);
  options.model = *parse_model(reader.get_choice(
      "model", std::string(to_string(options.model)), {"scale", "scale_bias", "full"}));
  options.reference = *parse_reference(reader.get_choice(
      "reference", std::string(to_string(options.reference)), {"attitude", "accel"}));
  options.accel_model = *parse_accel_model(
      reader.get_choice("accel_model", std::string(to_string(options.accel_model)),
                        {"none", "bias", "scale_bias", "full"}));
  options.mag_model = *parse_mag_model(
      reader.get_choice("mag_model", std::string(to_string(options.mag_model)),
                        {"none", "hard_iron", "soft_iron"}));
  if (const auto conflict = find_model_conflict(options))
    reader.fail(conflict->key, conflict->reason);
  read_fields<PaperSettings>(reader.raw("paper"), reader.key_path("paper"), kPaperFields,
                                     options.paper);
  read_fields<RobustSettings>(reader.raw("robust"), reader.key_path("robust"),
                                      kRobustFields, options.robust);
  read_fields<SettleTargets>(reader.raw("targets"), reader.key_path("targets"), kTargetFields,
                             options.targets);
  reader.finish();
  return options;
}

nlohmann::json to_json(const FilterOptions& options) {
  return {{"method", to_string(options.method)},
          {"model", to_string(options.model)},
          {"reference", to_string(options.reference)},
          {"accel_model", to_string(options.accel_model)},
          {"mag_model", to_string(options.mag_model)},
          {"paper", write_fields<PaperSettings>(kPaperFields, options.paper)},
          {"robust", write_fields<RobustSettings>(kRobustFields, options.robust)},
          {"targets", write_fields<SettleTargets>(kTargetFields, options.targets)}};
}

}  // namespace imucal::filter
