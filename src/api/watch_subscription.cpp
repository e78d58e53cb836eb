#include "watch_subscription.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace imucal::api {
namespace {

[[noreturn]] void invalid(const std::string& message) {
  throw RpcError(rpc_code::kInvalidParams, "watch: " + message);
}

}  // namespace

WatchRequest parse_watch_params(const nlohmann::json& params, const RpcHandler& handler,
                                const ServerOptions& options) {
  WatchRequest request;
  request.rate_hz = std::min(options.default_watch_rate_hz, options.max_watch_rate_hz);
  if (params.is_null()) return request;
  if (!params.is_object()) invalid("params must be an object");
  for (const auto& [key, value] : params.items()) {
    if (key == "device") {
      if (!value.is_string()) invalid("'device' must be a string");
      const auto& name = value.get_ref<const std::string&>();
      if (!handler.has_device(name))
        throw RpcError(rpc_code::kUnknownDevice, "watch: unknown device '" + name + "'");
      request.device = name;
    } else if (key == "rate_hz") {
      if (!value.is_number()) invalid("'rate_hz' must be a number (Hz)");
      const double rate_hz = value.get<double>();
      if (!(rate_hz >= kMinWatchRate_hz) || !std::isfinite(rate_hz))
        invalid("'rate_hz' must be at least 0.01 Hz (kMinWatchRate_hz: one message per 100 s)");
      request.rate_hz = std::min(rate_hz, options.max_watch_rate_hz);
    } else if (key == "streams") {
      if (!value.is_array() || value.empty())
        invalid("'streams' must be a non-empty array of \"calibration\" and \"sample\"");
      request.calibration = request.sample = false;
      for (const auto& stream : value) {
        if (stream == kCalibrationStream) {
          request.calibration = true;
        } else if (stream == kSampleStream) {
          request.sample = true;
        } else {
          invalid("unknown stream " + stream.dump(-1, ' ', false,
                                                  nlohmann::json::error_handler_t::replace) +
                  " (known: \"calibration\", \"sample\")");
        }
      }
    } else {
      invalid("unknown parameter '" + key + "'");
    }
  }
  return request;
}

void WatchSubscription::start(const WatchRequest& request) {
  active_ = true;
  request_ = request;
  period_ = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / request.rate_hz));
  slots_.clear();
}

void WatchSubscription::stop() {
  active_ = false;
  slots_.clear();
}

bool WatchSubscription::wants(std::string_view stream, std::string_view device) const {
  if (!active_) return false;
  if (request_.device && *request_.device != device) return false;
  return (stream == kCalibrationStream && request_.calibration) ||
         (stream == kSampleStream && request_.sample);
}

void WatchSubscription::advance(Slot& slot, Clock::time_point now) const {
  // Keep the cadence while messages keep coming; restart it after a pause.
  slot.next_due = now - slot.next_due < period_ ? slot.next_due + period_ : now + period_;
}

SharedBytes WatchSubscription::offer(std::string_view stream, std::string_view device,
                                     SharedBytes bytes, Clock::time_point now) {
  auto slot = std::find_if(slots_.begin(), slots_.end(), [&](const Slot& s) {
    return s.stream == stream && s.device == device;
  });
  if (slot == slots_.end()) {
    slots_.push_back(Slot{std::string(stream), std::string(device), now - period_, nullptr});
    slot = slots_.end() - 1;
  }
  if (now < slot->next_due) {
    slot->held = std::move(bytes);
    return nullptr;
  }
  slot->held.reset();
  advance(*slot, now);
  return bytes;
}

void WatchSubscription::take_due(Clock::time_point now, std::vector<SharedBytes>& out) {
  for (Slot& slot : slots_) {
    if (slot.held && now >= slot.next_due) {
      out.push_back(std::move(slot.held));
      slot.held.reset();
      advance(slot, now);
    }
  }
}

std::optional<WatchSubscription::Clock::time_point> WatchSubscription::next_due() const {
  std::optional<Clock::time_point> earliest;
  for (const Slot& slot : slots_) {
    if (slot.held && (!earliest || slot.next_due < *earliest)) earliest = slot.next_due;
  }
  return earliest;
}

}  // namespace imucal::api
