// The daemon as a MAVLink companion component (docs/device_configuration.md): it sends a
// HEARTBEAT every second, and once it has heard an autopilot's HEARTBEAT asks it for one IMU
// message at the configured rate with COMMAND_LONG MAV_CMD_SET_MESSAGE_INTERVAL.
//
// The messages it asks for, in order: HIGHRES_IMU (float, with the magnetometer), then
// SCALED_IMU / SCALED_IMU2 / SCALED_IMU3 for the chosen IMU, then RAW_IMU, each only where the
// decoder's `messages` option allows it. Every IMU message of the common set carries the
// magnetometer, so there is no separate magnetometer message to ask for.
//
// Each request waits for the COMMAND_ACK of command 511, 0.5 s the first time and twice as long
// at each of kAttempts attempts (the confirmation field counts them). ACCEPTED: the decoder
// then takes samples from that message only. DENIED or FAILED: the next message. UNSUPPORTED,
// or no answer at all: the deprecated REQUEST_DATA_STREAM (MAV_DATA_STREAM_RAW_SENSORS), which
// autopilots that predate the command answer with the stream itself.
//
// Then it watches the rate that arrives, by the samples' own clock. Below kLowRateFraction of
// the rate asked for, kSettle after the answer, it asks again (kRequestRounds times in all);
// after that it keeps listening and reports "rate_too_low". A new connection, or the
// autopilot's HEARTBEAT back after kHeartbeatLost of silence (a reboot forgets the intervals),
// starts over.
//
// A PX4 or ArduPilot autopilot is also asked for its calibration parameters of the chosen IMU
// (MavlinkParameterClient), which `export` and `apply` compose the calibration with
// (docs/autopilot_parameters.md). apply() sets new ones: only when a client asks, and only
// where `devices[].allow_apply` is true, which the daemon checks before calling it.
#pragma once

#include <array>
#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "autopilot/calibration_parameters.hpp"
#include "core/rate_limited_log.hpp"
#include "protocol/mavlink_decoder.hpp"
#include "protocol/mavlink_encoder.hpp"
#include "protocol/mavlink_link_messages.hpp"
#include "transport/device_configurer.hpp"
#include "transport/mavlink_parameter_client.hpp"

namespace imucal::transport {

class MavlinkConfigurer final : public DeviceConfigurer {
 public:
  static constexpr int kAttempts = 4;                                // per message asked for
  static constexpr std::chrono::milliseconds kFirstAckWait{500};     // doubled per attempt
  static constexpr int kRequestRounds = 3;
  static constexpr std::chrono::seconds kHeartbeatLost{5};
  static constexpr std::chrono::milliseconds kTick{250};

  MavlinkConfigurer(asio::io_context& io, const DeviceConfig& device,
                    protocol::MavlinkDecoder& decoder, const protocol::MavlinkOptions& options,
                    Write write);
  ~MavlinkConfigurer() override;

  void connected() override;
  void disconnected() override;
  void on_link_message(const protocol::LinkMessage& message) noexcept override;
  nlohmann::json status() const override;
  std::optional<InputProblem> problem() const override;

  // The autopilot heard, where it is PX4 or ArduPilot; its system id (for parameter files).
  std::optional<autopilot::Autopilot> autopilot_kind() const;
  std::uint8_t autopilot_sysid() const { return autopilot_ ? autopilot_->sysid : 0; }
  int imu_instance() const { return imu_instance_; }
  // The calibration parameters read from it; reading_parameters() while some are still asked.
  const autopilot::Parameters& parameters() const { return params_.values(); }
  bool reading_parameters() const { return params_.reading(); }
  // Sets `values` on the autopilot; what stands in the way otherwise ("" when started).
  std::string apply(const autopilot::Parameters& values);

 private:
  enum class Stage {
    stopped,                // not connected
    waiting_for_autopilot,  // no autopilot HEARTBEAT heard yet
    requesting,             // SET_MESSAGE_INTERVAL sent, waiting for its COMMAND_ACK
    accepted,               // the autopilot accepted; watching the rate
    data_stream_requested,  // REQUEST_DATA_STREAM sent; watching the rate
    not_streaming,          // every way of asking tried; listening only
  };
  static const char* to_string(Stage stage);

  struct Autopilot {
    std::uint8_t sysid = 0;
    std::uint8_t compid = 0;
    std::uint8_t autopilot = 0;  // MAV_AUTOPILOT
    std::uint8_t type = 0;       // MAV_TYPE
    std::uint8_t version = 2;    // MAVLink version it speaks
    std::uint64_t heartbeats = 0;
    Clock::time_point last_heartbeat{};
    bool lost = false;
  };

  void schedule_tick();
  void tick(Clock::time_point now);
  void on_heartbeat(const protocol::LinkMessage& message, const protocol::mavlink::Heartbeat& h);
  void on_command_ack(const protocol::LinkMessage& message, const protocol::mavlink::CommandAck& ack);
  // The calibration parameters of the chosen IMU, from a PX4 or ArduPilot autopilot: once it is
  // heard, and again when it is back after a silence.
  void read_parameters(Clock::time_point now);
  void start_requests(Clock::time_point now);
  void send_interval_request(Clock::time_point now);
  void next_message(Clock::time_point now, const std::string& why);
  void request_data_stream(Clock::time_point now);
  void watch_rate(Clock::time_point now);
  void send_heartbeat();
  void send(std::uint32_t msgid, std::uint8_t crc_extra, std::span<const std::uint8_t> payload);
  std::string autopilot_name() const;
  std::optional<std::uint8_t> own_sysid() const;

  void on_param_value(const protocol::LinkMessage& message);

  asio::steady_timer timer_;
  std::string device_name_;
  ConfigureSettings settings_;
  protocol::MavlinkDecoder& decoder_;
  std::optional<std::uint8_t> only_sysid_;   // the decoder's sysid/compid filter, if any
  std::optional<std::uint8_t> only_compid_;
  std::vector<std::uint32_t> messages_;      // to ask for, in order
  Write write_;
  protocol::MavlinkEncoder encoder_;
  std::vector<std::uint8_t> frame_;  // the frame being sent
  int imu_instance_ = 0;              // the decoder's `imu`: whose parameters are read
  MavlinkParameterClient params_;

  Stage stage_ = Stage::stopped;
  std::optional<Autopilot> autopilot_;
  std::size_t message_index_ = 0;
  int attempt_ = 0;
  int round_ = 0;  // requests of the current message since the last answer
  Clock::time_point deadline_{};   // of the COMMAND_ACK awaited, or of the settling
  Clock::time_point next_heartbeat_{};
  Clock::time_point connected_at_{};
  std::string last_answer_;        // "MAV_RESULT_ACCEPTED", "no answer", ...
  std::string not_streaming_why_;

  // counters for status
  std::uint64_t heartbeats_sent_ = 0;
  std::uint64_t commands_sent_ = 0;
  std::uint64_t data_stream_requests_ = 0;
  std::uint64_t ack_timeouts_ = 0;
  std::uint64_t bytes_written_ = 0;
  std::uint64_t write_failures_ = 0;
  std::uint64_t request_cycles_ = 0;  // connections and autopilot restarts asked for a stream
  std::map<std::string, std::uint64_t> acks_;  // by MAV_RESULT name

  imucal::RateLimitedLog answer_log_;
  imucal::RateLimitedLog rate_log_;
};

}  // namespace imucal::transport
