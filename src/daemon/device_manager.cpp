#include "daemon/device_manager.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include <stdexcept>
#include <system_error>

#include "autopilot/calibration_parameters.hpp"
#include "daemon/state_file.hpp"
#include "imucal/core/error.hpp"
#include "protocol/decoder_counters.hpp"
#include "transport/mavlink_configurer.hpp"

namespace imucal::daemon {

DeviceManager::DeviceManager(asio::io_context& io, Worker& worker, const DaemonConfig& config,
                             StateWriter::WriteFunction write)
    : io_(io),
      worker_(worker),
      config_(config),
      writer_(std::make_unique<StateWriter>(
          io, [this](const StateWriter::Result& r) { on_background_save(r); }, std::move(write))) {}

DeviceManager::~DeviceManager() {
  for (auto& d : devices_) {
    if (d->reader) d->reader->stop();
    worker_.remove(d->config.name);
  }
}

std::unique_ptr<DeviceManager::Device> DeviceManager::make_device(const DeviceConfig& config) {
  auto device = std::make_unique<Device>();
  device->config = config;
  const LoadedState state = load_state_file(state_file_path(config_.state_dir, config.name), config,
                                            config_.prior_inflation);
  if (state.outcome == LoadedState::Outcome::loaded) spdlog::info("device {}: {}", config.name, state.message);
  if (state.outcome == LoadedState::Outcome::set_aside) spdlog::warn("device {}: {}", config.name, state.message);
  device->channel = std::make_shared<DeviceChannel>(config, worker_.rate_hz(), state.prior);
  device->latest = device->channel->snapshot();
  try {
    device->reader = transport::make_reader(io_, config, device->channel->ring());
  } catch (const ConfigError& e) {
    throw ConfigError("devices." + config.name + ": " + e.what());
  }
  return device;
}

void DeviceManager::build() {
  std::error_code ec;
  std::filesystem::create_directories(config_.state_dir, ec);
  if (ec) spdlog::warn("state_dir {}: {}; state files cannot be written", config_.state_dir, ec.message());
  if (const std::size_t n = remove_interrupted_saves(config_.state_dir))
    spdlog::info("state_dir {}: removed {} file(s) of interrupted saves", config_.state_dir, n);
  for (const auto& config : config_.devices) devices_.push_back(make_device(config));
}

void DeviceManager::start() {
  for (auto& d : devices_) {
    worker_.add(d->channel);
    d->reader->start();
  }
}

void DeviceManager::stop_device(Device& device, bool save_state) {
  device.reader->stop();
  worker_.remove(device.config.name);
  // The worker no longer runs it: this thread may finish what is in its ring and publish.
  device.channel->process(std::chrono::steady_clock::now(), true);
  if (device.channel->take_snapshot()) device.latest = device.channel->snapshot();
  if (!save_state) return;
  std::string ignored;
  save_device(device, ignored);
}

namespace {
double unix_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
}  // namespace

bool DeviceManager::file_is_current(const Device& device) const {
  if (device.save.writes == 0 || !device.save.error.empty()) return false;
  const bool current = device.save.saved_sequence == device.latest.sequence;
  const bool recent = std::chrono::steady_clock::now() - device.save.written < kMinSaveInterval;
  std::error_code ec;
  const bool present =
      std::filesystem::is_regular_file(state_file_path(config_.state_dir, device.config.name), ec);
  return present && (current || recent);
}

void DeviceManager::record_save(Device& device, std::uint64_t sequence, const std::string& error) {
  if (error.empty()) {
    device.save.saved_unix_s = unix_now_s();
    device.save.error.clear();
    ++device.save.writes;
    device.save.saved_sequence = sequence;
    device.save.written = std::chrono::steady_clock::now();
    return;
  }
  device.save.failed_unix_s = unix_now_s();
  device.save.error = error;
  spdlog::error("device {}: {}", device.config.name, error);
}

bool DeviceManager::save_device(Device& device, std::string& error, SaveWhen when) {
  // A background write still under way must land first, or it could overwrite a newer state.
  writer_->wait_idle();
  if (when == SaveWhen::coalesced && file_is_current(device)) return true;
  try {
    save_state_file(state_file_path(config_.state_dir, device.config.name), device.config,
                    device.latest.calibration);
    record_save(device, device.latest.sequence, {});
    return true;
  } catch (const std::exception& e) {
    error = e.what();
    record_save(device, device.latest.sequence, error);
    return false;
  }
}

void DeviceManager::queue_save(Device& device) {
  if (device.save.queued_sequence == device.latest.sequence + 1) return;
  device.save.queued_sequence = device.latest.sequence + 1;  // + 1: 0 means "nothing queued"
  writer_->submit({state_file_path(config_.state_dir, device.config.name), device.config,
                   device.latest.calibration, device.latest.sequence});
}

void DeviceManager::save_in_background() {
  std::error_code ec;
  std::filesystem::create_directories(config_.state_dir, ec);
  for (auto& d : devices_)
    if (!file_is_current(*d)) queue_save(*d);
}

void DeviceManager::on_background_save(const StateWriter::Result& result) {
  for (auto& d : devices_) {
    if (d->config.name != result.device) continue;
    if (d->save.queued_sequence == result.sequence + 1) d->save.queued_sequence = 0;
    record_save(*d, result.sequence, result.error);
  }
  settle_pending_saves(result);
}

namespace {
// What save() throws and a save_later reports when a device failed.
std::string save_failure_message(const std::string& failures, std::size_t files_saved) {
  return "state not saved: " + failures +
         (files_saved == 0 ? "" : " (" + std::to_string(files_saved) + " other file(s) saved)");
}
}  // namespace

DeviceManager::SaveOutcome DeviceManager::outcome_of(const PendingSave& pending) {
  SaveOutcome outcome;
  std::string failures;
  for (const auto& file : pending.files) {
    if (file.error.empty())
      outcome.files.push_back(file.path);
    else
      failures += (failures.empty() ? "" : "; ") + file.error;
  }
  if (!failures.empty()) outcome.error = save_failure_message(failures, outcome.files.size());
  return outcome;
}

void DeviceManager::settle_pending_saves(const StateWriter::Result& result) {
  std::vector<PendingSave> settled;
  std::erase_if(pending_saves_, [&](PendingSave& pending) {
    bool all_done = true;
    for (auto& file : pending.files) {
      // a write of this snapshot or a newer one (a newer snapshot replaces a queued one)
      if (!file.done && file.device == result.device && result.sequence >= file.sequence) {
        file.done = true;
        file.error = result.error;
      }
      all_done = all_done && file.done;
    }
    if (all_done) settled.push_back(std::move(pending));
    return all_done;
  });
  // answered once the list is consistent again: an answer may start another save
  for (const auto& pending : settled) pending.done(outcome_of(pending));
}

void DeviceManager::save_later(std::optional<std::string_view> name, SaveDone done) {
  if (name && !has(*name)) throw std::out_of_range("unknown device \"" + std::string(*name) + "\"");
  std::error_code ec;
  std::filesystem::create_directories(config_.state_dir, ec);
  PendingSave pending{{}, std::move(done)};
  bool writing = false;
  for (auto& d : devices_) {
    if (name && d->config.name != *name) continue;
    PendingSave::File file{d->config.name, state_file_path(config_.state_dir, d->config.name).string(),
                           d->latest.sequence, file_is_current(*d), {}};
    if (!file.done) {
      queue_save(*d);
      writing = true;
    }
    pending.files.push_back(std::move(file));
  }
  if (!writing) {
    pending.done(outcome_of(pending));
    return;
  }
  pending_saves_.push_back(std::move(pending));
}

void DeviceManager::apply(const DaemonConfig& config) {
  // Build the new devices first: a bad one fails the reload before anything is disturbed.
  std::vector<std::unique_ptr<Device>> added;
  config_.state_dir = config.state_dir;
  config_.prior_inflation = config.prior_inflation;
  for (const auto& wanted : config.devices) {
    const auto it = std::find_if(devices_.begin(), devices_.end(),
                                 [&](const auto& d) { return d->config.name == wanted.name; });
    if (it != devices_.end() && to_json((*it)->config) == to_json(wanted)) continue;
    if (it != devices_.end()) stop_device(**it, true);  // changed: its state becomes the new prior
    added.push_back(make_device(wanted));
  }
  std::vector<std::unique_ptr<Device>> kept;
  for (auto& d : devices_) {
    const bool wanted = std::any_of(config.devices.begin(), config.devices.end(), [&](const auto& w) {
      return w.name == d->config.name && to_json(w) == to_json(d->config);
    });
    if (wanted) {
      kept.push_back(std::move(d));
    } else {
      const bool changed = std::any_of(config.devices.begin(), config.devices.end(),
                                       [&](const auto& w) { return w.name == d->config.name; });
      if (!changed) {
        spdlog::info("device {}: removed from the configuration", d->config.name);
        stop_device(*d, true);
      }
    }
  }
  for (auto& d : added) {
    spdlog::info("device {}: started", d->config.name);
    worker_.add(d->channel);
    d->reader->start();
    kept.push_back(std::move(d));
  }
  // keep the configuration's order
  std::vector<std::unique_ptr<Device>> ordered;
  for (const auto& w : config.devices)
    for (auto& d : kept)
      if (d && d->config.name == w.name) ordered.push_back(std::move(d));
  devices_ = std::move(ordered);
  config_.devices = config.devices;
}

void DeviceManager::stop_readers() {
  for (auto& d : devices_) d->reader->stop();
}

void DeviceManager::poll(const SnapshotObserver& observer) {
  for (auto& d : devices_) {
    if (!d->end_signalled && d->reader->ended()) {
      d->channel->mark_input_ended();
      d->end_signalled = true;
    }
    if (d->channel->take_snapshot()) {
      d->latest = d->channel->snapshot();
      if (observer) observer(d->config, d->latest);
    }
    d->channel->request_snapshot();
  }
}

DeviceManager::Device& DeviceManager::find(std::string_view name) {
  for (auto& d : devices_)
    if (d->config.name == name) return *d;
  throw std::out_of_range("unknown device \"" + std::string(name) + "\"");
}

const DeviceManager::Device& DeviceManager::find(std::string_view name) const {
  for (const auto& d : devices_)
    if (d->config.name == name) return *d;
  throw std::out_of_range("unknown device \"" + std::string(name) + "\"");
}

bool DeviceManager::has(std::string_view name) const {
  return std::any_of(devices_.begin(), devices_.end(), [&](const auto& d) { return d->config.name == name; });
}

const DeviceSnapshot& DeviceManager::snapshot(std::string_view name) const { return find(name).latest; }

filter::Calibration DeviceManager::calibration(std::string_view name) const {
  return find(name).latest.calibration;
}

std::vector<std::string> DeviceManager::names() const {
  std::vector<std::string> out;
  for (const auto& d : devices_) out.push_back(d->config.name);
  return out;
}

void DeviceManager::reset(std::string_view name) {
  Device& d = find(name);
  d.channel->request_reset(d.channel->initial_prior());
  spdlog::info("device {}: estimate reset to its prior", d.config.name);
}

nlohmann::json DeviceManager::apply(std::string_view name) {
  Device& d = find(name);
  const std::string& n = d.config.name;
  if (!d.config.allow_apply) {
    throw InputError(n + ": apply is off for this device; the configuration allows it with devices[].allow_apply");
  }
  auto* mavlink = dynamic_cast<transport::MavlinkConfigurer*>(d.reader->configurer());
  if (mavlink == nullptr) throw InputError(n + ": no MAVLink link the daemon talks over");
  const std::optional<autopilot::Autopilot> kind = mavlink->autopilot_kind();
  if (!kind) throw InputError(n + ": no PX4 or ArduPilot autopilot heard on the link");
  if (mavlink->reading_parameters()) throw InputError(n + ": the autopilot's parameters are still being read");
  const autopilot::ParameterExport composed =
      autopilot::compose_parameters(*kind, d.latest.calibration, mavlink->parameters(), mavlink->imu_instance());
  if (const std::string why = mavlink->apply(composed.values); !why.empty()) throw InputError(n + ": " + why);
  return {{"device", n},
          {"autopilot", std::string(autopilot::to_string(*kind))},
          {"instance", mavlink->imu_instance()},
          {"parameters", composed.values},
          {"notes", composed.notes}};
}

std::vector<std::string> DeviceManager::save(std::optional<std::string_view> name, SaveWhen when) {
  std::vector<std::string> files;
  std::error_code ec;
  std::filesystem::create_directories(config_.state_dir, ec);
  std::string failures;
  bool found = false;
  for (auto& d : devices_) {
    if (name && d->config.name != *name) continue;
    found = true;
    std::string error;
    if (save_device(*d, error, when))
      files.push_back(state_file_path(config_.state_dir, d->config.name).string());
    else
      failures += (failures.empty() ? "" : "; ") + error;
  }
  if (name && !found) throw std::out_of_range("unknown device \"" + std::string(*name) + "\"");
  if (!failures.empty()) throw InputError(save_failure_message(failures, files.size()));
  return files;
}

namespace {
// `status`'s view of a device's state file: null where there was no save, or no failure
nlohmann::json state_file_json(const std::filesystem::path& path, const DeviceManager::SaveRecord& save) {
  const auto time_or_null = [](double unix_s) { return unix_s > 0.0 ? nlohmann::json(unix_s) : nlohmann::json(); };
  return {{"path", path.string()},
          {"saved_unix_s", time_or_null(save.saved_unix_s)},
          {"failed_unix_s", time_or_null(save.failed_unix_s)},
          {"error", save.error.empty() ? nlohmann::json() : nlohmann::json(save.error)},
          {"writes", save.writes}};
}
}  // namespace

DeviceManager::Summary DeviceManager::summary() const {
  Summary summary;
  summary.devices = devices_.size();
  for (const auto& d : devices_) {
    if (d->reader->state() == transport::ReaderState::connected) ++summary.connected;
    if (d->latest.calibration.converged) ++summary.converged;
  }
  return summary;
}

nlohmann::json DeviceManager::status_json() const {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& d : devices_) {
    const auto& counters = d->reader->decoder_counters();
    const auto& s = d->latest;
    nlohmann::json entry = {
        {"name", d->config.name},
        {"transport", to_string(d->config.transport)},
        {"protocol", d->config.protocol},
        {"state", transport::to_string(d->reader->state())},
        {"reconnects", d->reader->reconnects()},
        {"state_file", state_file_json(state_file_path(config_.state_dir, d->config.name), d->save)},
        {"counters",
         {{"bytes", counters.bytes},
          {"frames", counters.frames},
          {"decode_errors", counters.checksum_errors + counters.oversize + counters.malformed +
                                counters.sequence_errors},
          {"resyncs", counters.resyncs},
          {"unknown_messages", counters.unknown_messages},
          {"samples", counters.samples},
          {"dropped", d->channel->ring().dropped()},
          {"gaps", s.resampler.gaps},
          {"non_monotonic", s.resampler.non_monotonic},
          {"time_outliers", s.timeline.time_outliers},
          {"clock_restarts", s.timeline.clock_restarts}}},
        {"decoder", protocol::to_json(counters)},
        {"decoder_sources", d->reader->decoder_sources()},
        {"rates_hz", {{"gyro", s.rates_hz[0]}, {"accel", s.rates_hz[1]}, {"mag", s.rates_hz[2]}}},
        {"samples", s.samples},
        {"converged", s.calibration.converged},
        {"filter", filter::to_json(s.filter)}};
    if (!d->reader->last_error().empty()) entry["last_error"] = d->reader->last_error();
    const nlohmann::json details = d->reader->details();  // items() must not outlive it
    for (const auto& [key, value] : details.items()) entry[key] = value;
    if (d->reader->ended()) entry["input_ended"] = s.input_ended;
    std::optional<InputProblem> problem = s.problem;
    if (const transport::DeviceConfigurer* configurer = d->reader->configurer()) {
      entry["configure"] = configurer->status();
      // the configurer knows why a rate is low: it asked, and saw the answer
      const std::optional<InputProblem> asked = configurer->problem();
      if (asked && (!problem || problem->code == asked->code)) problem = asked;
    }
    if (const std::string choice = d->reader->choice_needed(); !choice.empty())
      problem = InputProblem{"choice_needed", choice};
    if (problem) {
      entry["problem"] = std::string(problem->code);
      entry["problem_text"] = problem->message;
    }
    out.push_back(entry);
  }
  return out;
}

nlohmann::json DeviceManager::devices_json() const {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& d : devices_) out.push_back(device_summary(d->config));
  return out;
}

}  // namespace imucal::daemon
