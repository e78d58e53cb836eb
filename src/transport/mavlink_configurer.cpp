#include "transport/mavlink_configurer.hpp"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>


namespace imucal::transport {

namespace mav = protocol::mavlink;

namespace {

std::string id_pair(std::uint8_t sysid, std::uint8_t compid) {
  return std::to_string(sysid) + "/" + std::to_string(compid);
}

}  // namespace

MavlinkConfigurer::MavlinkConfigurer(asio::io_context& io, const DeviceConfig& device,
                                     protocol::MavlinkDecoder& decoder,
                                     const protocol::MavlinkOptions& options, Write write)
    : timer_(io),
      device_name_(device.name),
      settings_(device.configure),
      decoder_(decoder),
      only_sysid_(options.sysid),
      only_compid_(options.compid),
      write_(std::move(write)),
      imu_instance_(options.imu),
      params_([this](std::uint32_t msgid, std::uint8_t crc_extra, std::span<const std::uint8_t> payload) {
        send(msgid, crc_extra, payload);
      }) {
  if (options.use_highres_imu) messages_.push_back(mav::kMsgHighresImu);
  if (options.use_scaled_imu) {
    static constexpr std::array<std::uint32_t, 3> kScaled = {mav::kMsgScaledImu, mav::kMsgScaledImu2,
                                                             mav::kMsgScaledImu3};
    if (options.imu >= 0 && options.imu < 3) messages_.push_back(kScaled[static_cast<std::size_t>(options.imu)]);
  }
  if (options.use_raw_imu) messages_.push_back(mav::kMsgRawImu);
  encoder_.options().compid = settings_.mavlink_compid;
}

MavlinkConfigurer::~MavlinkConfigurer() { timer_.cancel(); }

const char* MavlinkConfigurer::to_string(Stage stage) {
  switch (stage) {
    case Stage::stopped: return "stopped";
    case Stage::waiting_for_autopilot: return "waiting_for_autopilot";
    case Stage::requesting: return "requesting";
    case Stage::accepted: return "accepted";
    case Stage::data_stream_requested: return "data_stream_requested";
    case Stage::not_streaming: return "not_streaming";
  }
  return "stopped";
}

std::optional<std::uint8_t> MavlinkConfigurer::own_sysid() const {
  if (settings_.mavlink_sysid) return settings_.mavlink_sysid;
  if (autopilot_) return autopilot_->sysid;  // a component of the same vehicle
  return std::nullopt;
}

std::string MavlinkConfigurer::autopilot_name() const {
  if (!autopilot_) return "no autopilot";
  const std::string kind = autopilot_->autopilot == mav::kAutopilotPx4 ? "PX4"
                           : autopilot_->autopilot == mav::kAutopilotArdupilot
                               ? "ArduPilot"
                               : "MAV_AUTOPILOT " + std::to_string(autopilot_->autopilot);
  return "autopilot " + id_pair(autopilot_->sysid, autopilot_->compid) + " (" + kind + ")";
}

void MavlinkConfigurer::connected() {
  const Clock::time_point now = Clock::now();
  stage_ = Stage::waiting_for_autopilot;
  autopilot_.reset();
  decoder_.take_only(0);
  restart_rate(now);
  connected_at_ = now;
  next_heartbeat_ = now;
  last_answer_.clear();
  not_streaming_why_.clear();
  answer_log_.clear();
  rate_log_.clear();
  tick(now);
}

void MavlinkConfigurer::disconnected() {
  params_.stop();
  stage_ = Stage::stopped;
  timer_.cancel();
  decoder_.take_only(0);
}

void MavlinkConfigurer::schedule_tick() {
  timer_.expires_after(kTick);
  timer_.async_wait([this](const asio_error_code& ec) {
    if (ec || stage_ == Stage::stopped) return;
    tick(Clock::now());
  });
}

void MavlinkConfigurer::tick(Clock::time_point now) {
  if (now >= next_heartbeat_) {
    send_heartbeat();
    next_heartbeat_ = now + std::chrono::seconds(1);
  }
  read_rate(now);
  params_.tick(now);
  if (autopilot_ && !autopilot_->lost && now - autopilot_->last_heartbeat > kHeartbeatLost) {
    autopilot_->lost = true;
    spdlog::warn("device {}: no HEARTBEAT from {} for {} s; asking again when it is back",
                 device_name_, autopilot_name(), kHeartbeatLost.count());
  }
  switch (stage_) {
    case Stage::requesting:
      if (now < deadline_) break;
      if (attempt_ < kAttempts) {
        send_interval_request(now);
      } else {
        ++ack_timeouts_;
        last_answer_ = "no COMMAND_ACK";
        answer_log_.warn("device " + device_name_ + ": " + autopilot_name() +
                         " did not answer SET_MESSAGE_INTERVAL for " +
                         mav::message_name(messages_[message_index_]) + " in " +
                         std::to_string(kAttempts) + " attempts; trying REQUEST_DATA_STREAM");
        request_data_stream(now);
      }
      break;
    case Stage::accepted:
    case Stage::data_stream_requested: watch_rate(now); break;
    case Stage::not_streaming:
      if (now >= deadline_ && autopilot_ && !autopilot_->lost) start_requests(now);
      break;
    case Stage::waiting_for_autopilot:
    case Stage::stopped: break;
  }
  schedule_tick();
}

void MavlinkConfigurer::on_link_message(const protocol::LinkMessage& message) noexcept {
  if (stage_ == Stage::stopped) return;
  try {
    if (message.id == mav::kMsgHeartbeat) {
      if (const auto h = mav::parse_heartbeat(message.payload)) on_heartbeat(message, *h);
    } else if (message.id == mav::kMsgCommandAck) {
      if (const auto ack = mav::parse_command_ack(message.payload)) on_command_ack(message, *ack);
    } else if (message.id == mav::kMsgParamValue) {
      on_param_value(message);
    }
  } catch (...) {
    // only a failed allocation of a log line can get here; the next message tries again
  }
}

void MavlinkConfigurer::on_heartbeat(const protocol::LinkMessage& m, const mav::Heartbeat& h) {
  const std::optional<std::uint8_t> own = own_sysid();
  if (own && m.source_system == *own && m.source_component == settings_.mavlink_compid) return;
  // ground stations and other companions are not asked
  if (h.type == mav::kTypeGcs || h.autopilot == mav::kAutopilotInvalid) return;
  if (only_sysid_ && m.source_system != *only_sysid_) return;
  if (only_compid_ && m.source_component != *only_compid_) return;
  const Clock::time_point now = Clock::now();
  if (autopilot_ && (autopilot_->sysid != m.source_system || autopilot_->compid != m.source_component))
    return;  // the first autopilot heard is the one asked
  const bool first = !autopilot_;
  const bool back = autopilot_ && autopilot_->lost;
  if (first) {
    autopilot_ = Autopilot{};
    autopilot_->sysid = m.source_system;
    autopilot_->compid = m.source_component;
  }
  autopilot_->autopilot = h.autopilot;
  autopilot_->type = h.type;
  autopilot_->version = m.version == 1 ? 1 : 2;
  autopilot_->last_heartbeat = now;
  autopilot_->lost = false;
  ++autopilot_->heartbeats;
  if (first) {
    spdlog::info("device {}: {} heard (MAVLink {}); asking for the IMU at {} Hz", device_name_,
                 autopilot_name(), static_cast<int>(autopilot_->version), settings_.rate_hz);
    send_heartbeat();  // with the system id it now has
    next_heartbeat_ = now + std::chrono::seconds(1);
    read_parameters(now);
    start_requests(now);
  } else if (back) {
    spdlog::info("device {}: {} is back; asking for the IMU again", device_name_, autopilot_name());
    // after a reboot the parameters may have been changed (by another ground station)
    read_parameters(now);
    start_requests(now);
  }
}

void MavlinkConfigurer::on_command_ack(const protocol::LinkMessage& m, const mav::CommandAck& ack) {
  if (stage_ != Stage::requesting || ack.command != mav::kCmdSetMessageInterval || !autopilot_) return;
  if (m.source_system != autopilot_->sysid || m.source_component != autopilot_->compid) return;
  // the target extension, where sent, must name us
  const std::optional<std::uint8_t> own = own_sysid();
  if (ack.target_system != 0 && own && ack.target_system != *own) return;
  if (ack.target_component != 0 && ack.target_component != settings_.mavlink_compid) return;
  const Clock::time_point now = Clock::now();
  const std::string result(mav::command_result_name(ack.result));
  ++acks_[result];
  last_answer_ = result;
  const std::string asked = mav::message_name(messages_[message_index_]);
  switch (static_cast<mav::CommandResult>(ack.result)) {
    case mav::CommandResult::accepted:
      stage_ = Stage::accepted;
      decoder_.take_only(messages_[message_index_]);
      deadline_ = now + kSettle;
      answer_log_.clear();
      spdlog::info("device {}: {} accepted {} at {} Hz", device_name_, autopilot_name(), asked,
                   settings_.rate_hz);
      return;
    case mav::CommandResult::in_progress:
      deadline_ = now + kFirstAckWait * (1 << attempt_);
      return;
    case mav::CommandResult::temporarily_rejected:
      return;  // asked again when the wait runs out
    case mav::CommandResult::unsupported:
      answer_log_.warn("device " + device_name_ + ": " + autopilot_name() + " answered " + result +
                       " to SET_MESSAGE_INTERVAL; trying REQUEST_DATA_STREAM");
      request_data_stream(now);
      return;
    default:
      next_message(now, result);
      return;
  }
}

void MavlinkConfigurer::on_param_value(const protocol::LinkMessage& m) {
  if (!autopilot_ || m.source_system != autopilot_->sysid || m.source_component != autopilot_->compid) return;
  if (const auto value = mav::parse_param_value(m.payload)) params_.on_param_value(*value, Clock::now());
}

std::optional<autopilot::Autopilot> MavlinkConfigurer::autopilot_kind() const {
  if (!autopilot_) return std::nullopt;
  if (autopilot_->autopilot == mav::kAutopilotPx4) return autopilot::Autopilot::px4;
  if (autopilot_->autopilot == mav::kAutopilotArdupilot) return autopilot::Autopilot::ardupilot;
  return std::nullopt;
}

std::string MavlinkConfigurer::apply(const autopilot::Parameters& values) {
  if (stage_ == Stage::stopped) return "the device is not connected";
  if (!autopilot_ || autopilot_->lost) return "no autopilot is heard on the link";
  if (params_.setting()) return "parameters are being set already";
  spdlog::info("device {}: setting {} calibration parameters on {}", device_name_, values.size(), autopilot_name());
  params_.set(values, Clock::now());
  return {};
}

void MavlinkConfigurer::read_parameters(Clock::time_point now) {
  if (const auto kind = autopilot_kind(); kind && imu_instance_ >= 0 && imu_instance_ <= 2) {
    // PX4 encodes integer parameters bytewise, ArduPilot by value (C cast)
    params_.read(autopilot_->sysid, autopilot_->compid, autopilot::parameters_to_read(*kind, imu_instance_), now,
                 *kind == autopilot::Autopilot::px4);
  }
}

void MavlinkConfigurer::start_requests(Clock::time_point now) {
  ++request_cycles_;
  message_index_ = 0;
  attempt_ = 0;
  round_ = 0;
  decoder_.take_only(0);
  if (messages_.empty()) return request_data_stream(now);
  send_interval_request(now);
}

void MavlinkConfigurer::send_interval_request(Clock::time_point now) {
  ++attempt_;
  const double interval_us = 1e6 / settings_.rate_hz;
  const auto payload = mav::set_message_interval_payload(
      autopilot_->sysid, autopilot_->compid, messages_[message_index_], interval_us,
      static_cast<std::uint8_t>(attempt_ - 1));
  send(mav::kMsgCommandLong, mav::kCrcExtraCommandLong, payload);
  ++commands_sent_;
  stage_ = Stage::requesting;
  deadline_ = now + kFirstAckWait * (1 << (attempt_ - 1));
}

void MavlinkConfigurer::next_message(Clock::time_point now, const std::string& why) {
  const std::string asked = mav::message_name(messages_[message_index_]);
  ++message_index_;
  attempt_ = 0;
  round_ = 0;
  if (message_index_ < messages_.size()) {
    answer_log_.warn("device " + device_name_ + ": " + autopilot_name() + ": " + asked + ": " +
                     why + "; asking for " + mav::message_name(messages_[message_index_]));
    return send_interval_request(now);
  }
  answer_log_.warn("device " + device_name_ + ": " + autopilot_name() + ": " + asked + ": " + why +
                   "; trying REQUEST_DATA_STREAM");
  request_data_stream(now);
}

void MavlinkConfigurer::request_data_stream(Clock::time_point now) {
  const double rate = std::clamp(std::round(settings_.rate_hz), 1.0, 65535.0);
  const auto payload = mav::request_data_stream_payload(autopilot_->sysid, autopilot_->compid,
                                                        mav::kDataStreamRawSensors,
                                                        static_cast<std::uint16_t>(rate), true);
  send(mav::kMsgRequestDataStream, mav::kCrcExtraRequestDataStream, payload);
  ++data_stream_requests_;
  stage_ = Stage::data_stream_requested;
  decoder_.take_only(0);  // the stream group's IMU messages, whichever the autopilot sends
  deadline_ = now + kSettle;
}

void MavlinkConfigurer::watch_rate(Clock::time_point now) {
  if (now < deadline_) return;
  if (rate_reaches(settings_.rate_hz)) {
    round_ = 0;
    rate_log_.clear();
    return;
  }
  ++round_;
  deadline_ = now + kSettle;
  if (round_ < kRequestRounds) {
    if (stage_ == Stage::accepted) {
      attempt_ = 0;
      return send_interval_request(now);
    }
    return request_data_stream(now);
  }
  if (stage_ == Stage::accepted && measured_rate_hz() == 0.0)
    return next_message(now, "accepted, but not one sample came");
  stage_ = Stage::not_streaming;
  not_streaming_why_ = "asked " + std::to_string(kRequestRounds) + " times";
  deadline_ = now + std::chrono::seconds(30);  // then the whole round again
  rate_log_.warn("device " + device_name_ + ": " + autopilot_name() + " sends the IMU at " +
                 rate_text(measured_rate_hz()) + ", asked for " + rate_text(settings_.rate_hz) +
                 "; listening to what comes");
}

void MavlinkConfigurer::send_heartbeat() {
  if (!own_sysid()) return;  // the vehicle's system id is not known yet
  mav::Heartbeat h;
  h.type = mav::kTypeOnboardController;
  h.autopilot = mav::kAutopilotInvalid;
  h.system_status = mav::kStateActive;
  const auto payload = mav::heartbeat_payload(h);
  send(mav::kMsgHeartbeat, mav::kCrcExtraHeartbeat, payload);
  ++heartbeats_sent_;
}

void MavlinkConfigurer::send(std::uint32_t msgid, std::uint8_t crc_extra,
                             std::span<const std::uint8_t> payload) {
  const std::optional<std::uint8_t> own = own_sysid();
  if (!own) return;
  encoder_.options().sysid = *own;
  encoder_.options().version = autopilot_ ? autopilot_->version : 2;
  frame_.clear();
  encoder_.encode_message(msgid, crc_extra, payload, frame_);
  if (write_(frame_)) {
    bytes_written_ += frame_.size();
  } else {
    ++write_failures_;
  }
}

nlohmann::json MavlinkConfigurer::status() const {
  nlohmann::json out = {{"stage", to_string(stage_)},
                        {"rate_hz", settings_.rate_hz},
                        {"measured_rate_hz", measured_rate_hz()}};
  const std::optional<std::uint8_t> own = own_sysid();
  out["own"] = {{"sysid", own ? nlohmann::json(*own) : nlohmann::json(nullptr)},
                {"compid", settings_.mavlink_compid}};
  if (autopilot_) {
    out["autopilot"] = {{"sysid", autopilot_->sysid},
                        {"compid", autopilot_->compid},
                        {"autopilot", autopilot_->autopilot},
                        {"type", autopilot_->type},
                        {"mavlink_version", autopilot_->version},
                        {"heartbeats", autopilot_->heartbeats},
                        {"lost", autopilot_->lost}};
  } else {
    out["autopilot"] = nullptr;
  }
  if (stage_ == Stage::requesting || stage_ == Stage::accepted) {
    out["requested"] = {{"message", mav::message_name(messages_[message_index_])},
                        {"msgid", messages_[message_index_]},
                        {"by", "SET_MESSAGE_INTERVAL"}};
  } else if (stage_ == Stage::data_stream_requested || stage_ == Stage::not_streaming) {
    out["requested"] = {{"stream", "MAV_DATA_STREAM_RAW_SENSORS"}, {"by", "REQUEST_DATA_STREAM"}};
  } else {
    out["requested"] = nullptr;
  }
  out["last_answer"] = last_answer_.empty() ? nlohmann::json(nullptr) : nlohmann::json(last_answer_);
  out["acks"] = acks_;
  out["ack_timeouts"] = ack_timeouts_;
  out["heartbeats_sent"] = heartbeats_sent_;
  out["commands_sent"] = commands_sent_;
  out["data_stream_requests"] = data_stream_requests_;
  out["request_cycles"] = request_cycles_;
  out["bytes_written"] = bytes_written_;
  out["write_failures"] = write_failures_;
  if (autopilot_kind()) {
    out["parameters"] = params_.status();
    out["parameters"]["instance"] = imu_instance_;
  }
  return out;
}

std::optional<InputProblem> MavlinkConfigurer::problem() const {
  if (stage_ == Stage::stopped) return std::nullopt;
  if (rate_reaches(settings_.rate_hz)) return std::nullopt;
  const Clock::time_point now = Clock::now();
  const std::string arrives = "the gyro arrives at " + rate_text(measured_rate_hz()) +
                              ", asked for " + rate_text(settings_.rate_hz);
  switch (stage_) {
    case Stage::waiting_for_autopilot:
      if (now - connected_at_ < kHeartbeatLost) return std::nullopt;
      return InputProblem{"rate_too_low",
                          "no autopilot HEARTBEAT heard on this link, so the IMU stream was not "
                          "asked for; " + arrives + ". Check the link's baud rate and that the "
                          "autopilot runs MAVLink on this port."};
    case Stage::requesting: return std::nullopt;
    case Stage::accepted:
    case Stage::data_stream_requested:
      if (now < deadline_ && round_ == 0) return std::nullopt;
      return InputProblem{"rate_too_low", autopilot_name() + " was asked (" +
                                              (last_answer_.empty() ? "no answer" : last_answer_) +
                                              "); " + arrives + "."};
    case Stage::not_streaming:
      return InputProblem{"rate_too_low", autopilot_name() + " was " + not_streaming_why_ + " (" +
                                              (last_answer_.empty() ? "no answer" : last_answer_) +
                                              "); " + arrives + ". The daemon keeps listening."};
    case Stage::stopped: break;
  }
  return std::nullopt;
}

}  // namespace imucal::transport
