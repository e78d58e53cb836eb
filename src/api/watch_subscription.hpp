// One client's `watch` (docs/contracts.md §4): which streams and devices it wants, and the pacing that keeps
// each (stream, device) at or below its rate with the latest value winning.
//
// Pacing: a message offered when its (stream, device) is due is sent at once and the next due
// time advances by one period (or restarts from now after a pause); one offered earlier is held,
// replacing any held one, and sent when due. So in any window of D seconds at most
// floor(D·rate_hz) + 1 messages go out per (stream, device), and the last value offered is
// always delivered.
//
// Threading: one connection's io-thread handlers only.
#pragma once

#include <chrono>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/rpc_handler.hpp"
#include "api/server_options.hpp"
#include "output_queue.hpp"

namespace imucal::api {

inline constexpr std::string_view kCalibrationStream = "calibration";
// The slowest watch: one message per 100 s. Slower rates are refused (-32602), so that the
// period always fits the clock's range.
inline constexpr double kMinWatchRate_hz = 0.01;
inline constexpr std::string_view kSampleStream = "sample";

struct WatchRequest {
  std::optional<std::string> device;  // every device when empty
  double rate_hz = 10.0;
  bool calibration = true;
  bool sample = false;
};

// Reads watch's params ({"device"?, "rate_hz"?, "streams"?}, or null). Throws RpcError:
// kUnknownDevice for a device the handler does not know, kInvalidParams for anything else.
// rate_hz is clamped to options.max_watch_rate_hz; below kMinWatchRate_hz it is refused.
WatchRequest parse_watch_params(const nlohmann::json& params, const RpcHandler& handler,
                                const ServerOptions& options);

class WatchSubscription {
 public:
  using Clock = std::chrono::steady_clock;

  void start(const WatchRequest& request);
  void stop();
  bool active() const { return active_; }
  bool wants(std::string_view stream, std::string_view device) const;
  // The rate (Hz) this subscription paces (stream, device) at; 0 when it does not want it.
  double rate_hz(std::string_view stream, std::string_view device) const {
    return wants(stream, device) ? request_.rate_hz : 0.0;
  }

  // A new message for (stream, device) at `now`: returned when it is to be sent now, else held
  // (null returned).
  SharedBytes offer(std::string_view stream, std::string_view device, SharedBytes bytes,
                    Clock::time_point now);
  // Held messages that are due at `now`, appended to `out`.
  void take_due(Clock::time_point now, std::vector<SharedBytes>& out);
  // When the earliest held message falls due; empty when nothing is held.
  std::optional<Clock::time_point> next_due() const;

 private:
  struct Slot {
    std::string stream;
    std::string device;
    Clock::time_point next_due{};
    SharedBytes held;
  };
  void advance(Slot& slot, Clock::time_point now) const;

  bool active_ = false;
  WatchRequest request_;
  Clock::duration period_{};
  std::vector<Slot> slots_;
};

}  // namespace imucal::api
