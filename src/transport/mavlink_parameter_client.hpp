// The daemon's side of the MAVLink parameter protocol with one autopilot
// (docs/autopilot_parameters.md): reads the calibration parameters it needs by name with
// PARAM_REQUEST_READ, and, when a client applies a calibration, sets them one at a time with
// PARAM_SET, each confirmed by the PARAM_VALUE that echoes it.
//
// Reads: up to kInFlight requests at a time, each waiting kAnswerWait, kAttempts times. A name
// never answered (PX4 and ArduPilot stay silent on a name they do not have) is listed as
// unanswered; the values read are kept until the link is lost.
// Sets: a PARAM_VALUE whose float equals the one sent confirms it; another value is the
// autopilot refusing it (it answers with the value it kept) and is tried again, as no answer
// is; after kAttempts it is reported rejected or unanswered, and the next one is set.
//
// Threading: the reader's io thread. Never throws after construction.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "autopilot/parameter_file.hpp"
#include "protocol/mavlink_param_messages.hpp"

namespace imucal::transport {

class MavlinkParameterClient {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr int kAttempts = 3;
  static constexpr std::chrono::milliseconds kAnswerWait{1000};
  static constexpr std::size_t kInFlight = 4;

  // Sends one message to the autopilot (the configurer frames and writes it).
  using Send = std::function<void(std::uint32_t msgid, std::uint8_t crc_extra, std::span<const std::uint8_t> payload)>;

  explicit MavlinkParameterClient(Send send) : send_(std::move(send)) {}

  // Reads `names` from the autopilot at (sysid, compid); forgets what was read before.
  // `bytewise`: the autopilot sends integers' bytes in param_value (PX4), else their value.
  void read(std::uint8_t sysid, std::uint8_t compid, const std::vector<std::string>& names, Clock::time_point now,
            bool bytewise);
  // Sets `values`, one after another. False (and nothing sent) while a set is under way.
  bool set(const autopilot::Parameters& values, Clock::time_point now);
  // The link was lost: everything under way stops; what was read is forgotten.
  void stop();

  void on_param_value(const protocol::mavlink::ParamValue& value, Clock::time_point now);
  void tick(Clock::time_point now);

  const autopilot::Parameters& values() const { return values_; }
  bool reading() const { return !to_read_.empty() || !reads_.empty(); }
  bool setting() const { return set_index_ < set_order_.size(); }
  // {"asked", "read", "unanswered": [...], "values": {...}} and, after a set, "apply":
  // {"stage": "setting"|"done", "confirmed": [...], "rejected": {NAME: value kept},
  // "unanswered": [...]}.
  nlohmann::json status() const;

 private:
  struct Pending {
    Clock::time_point deadline{};
    int attempts = 0;
  };
  void send_read(const std::string& name, Pending& pending, Clock::time_point now);
  void send_set(Clock::time_point now);
  void next_set(Clock::time_point now);

  Send send_;
  std::uint8_t sysid_ = 0, compid_ = 0;
  bool bytewise_ = false;
  // reads
  std::vector<std::string> to_read_;       // not yet asked
  std::map<std::string, Pending> reads_;   // asked, waiting
  std::vector<std::string> unanswered_;
  std::size_t asked_ = 0;
  autopilot::Parameters values_;
  // sets
  std::vector<std::pair<std::string, float>> set_order_;
  std::size_t set_index_ = 0;
  Pending set_pending_;
  bool applied_ = false;  // a set was started since the link came up
  std::vector<std::string> confirmed_, set_unanswered_;
  std::map<std::string, float> rejected_;
  float last_refused_value_ = 0.0f;
  bool last_refused_ = false;
};

}  // namespace imucal::transport
