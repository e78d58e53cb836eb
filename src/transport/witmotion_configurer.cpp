#include "transport/witmotion_configurer.hpp"

#include <cstdio>

#include <spdlog/spdlog.h>

#include "protocol/byte_order.hpp"

namespace imucal::transport {

namespace wm = protocol::witmotion;

namespace {

std::string hex_text(unsigned value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%02X", value);
  return text;
}

}  // namespace

WitmotionConfigurer::WitmotionConfigurer(asio::io_context& io, const DeviceConfig& device,
                                         const protocol::WitmotionOptions& options, Link link)
    : timer_(io),
      device_name_(device.name),
      link_(std::move(link)),
      asked_(wm::return_rate_for(device.configure.rate_hz).value_or(wm::ReturnRate{0x0B, 200.0})),
      configured_baud_(device.serial.baud),
      target_baud_(device.configure.witmotion_baud),
      persist_(options.persist) {
  if (target_baud_ == configured_baud_) target_baud_.reset();
  start_baud_ = configured_baud_;
}

WitmotionConfigurer::~WitmotionConfigurer() { timer_.cancel(); }

const char* WitmotionConfigurer::to_string(Stage stage) {
  switch (stage) {
    case Stage::stopped: return "stopped";
    case Stage::sending: return "sending";
    case Stage::verifying: return "verifying";
    case Stage::streaming: return "streaming";
    case Stage::not_streaming: return "not_streaming";
  }
  return "stopped";
}

void WitmotionConfigurer::connected() {
  const Clock::time_point now = Clock::now();
  line_baud_ = configured_baud_;  // the reader opened the port at devices[].baud
  restart_rate(now);
  last_reply_.reset();
  log_.clear();
  start_cycle(now);
  schedule_tick();
}

void WitmotionConfigurer::disconnected() {
  stage_ = Stage::stopped;
  timer_.cancel();
}

void WitmotionConfigurer::schedule_tick() {
  timer_.expires_after(kTick);
  timer_.async_wait([this](const asio_error_code& ec) {
    if (ec || stage_ == Stage::stopped) return;
    tick(Clock::now());
    schedule_tick();
  });
}

void WitmotionConfigurer::start_cycle(Clock::time_point now) {
  ++request_cycles_;
  round_ = 0;
  start_round(now);
}

void WitmotionConfigurer::start_round(Clock::time_point now) {
  ++rounds_;
  reply_this_round_ = false;
  samples_at_round_start_ = rate_.total();
  if (line_baud_ != start_baud_ && !switch_baud(start_baud_)) {
    log_.warn("device " + device_name_ + ": the port refused " + std::to_string(start_baud_) + " bit/s");
  }
  steps_.clear();
  steps_.push_back({wm::unlock()});
  if (target_baud_ && *target_baud_ != start_baud_) {
    steps_.push_back({wm::write_register(wm::kRegBaud, *wm::baud_code(*target_baud_))});
    steps_.push_back({{}, *target_baud_, kBaudSettle});
    steps_.push_back({wm::unlock()});
  }
  steps_.push_back({wm::write_register(wm::kRegContent, wm::kCalibrationContent)});
  steps_.push_back({wm::write_register(wm::kRegReturnRate, asked_.code)});
  if (persist_) steps_.push_back({wm::save()});
  steps_.push_back({wm::read_registers(wm::kRegContent)});
  next_step_ = 0;
  next_step_at_ = now;
  stage_ = Stage::sending;
  run_steps(now);
}

void WitmotionConfigurer::run_steps(Clock::time_point now) {
  while (next_step_ < steps_.size() && now >= next_step_at_) {
    const Step& step = steps_[next_step_++];
    if (step.switch_to_baud != 0) {
      // the sensor switched on the BAUD write: from now on it is at the new rate
      start_baud_ = step.switch_to_baud;
      if (!switch_baud(step.switch_to_baud))
        log_.warn("device " + device_name_ + ": the port refused " +
                  std::to_string(step.switch_to_baud) + " bit/s");
    } else {
      send(step.command);
    }
    next_step_at_ = now + step.gap_after;
  }
  if (next_step_ == steps_.size()) {
    stage_ = Stage::verifying;
    deadline_ = now + kSettle;
  }
}

void WitmotionConfigurer::tick(Clock::time_point now) {
  read_rate(now);
  switch (stage_) {
    case Stage::sending: run_steps(now); break;
    case Stage::verifying:
      if (now >= deadline_) judge_round(now);
      break;
    case Stage::streaming: watch_rate(now); break;
    case Stage::not_streaming:
      if (now >= deadline_) start_cycle(now);
      break;
    case Stage::stopped: break;
  }
}

void WitmotionConfigurer::judge_round(Clock::time_point now) {
  if (rate_ok()) {
    stage_ = Stage::streaming;
    low_since_ = {};
    log_.clear();
    spdlog::info("device {}: WitMotion sends time, acceleration, angular velocity and magnetic field at {}",
                 device_name_, rate_text(asked_.hz));
    return;
  }
  // not one sample in the round, with a bit rate change asked for: try the other bit rate
  if (target_baud_ && rate_.total() == samples_at_round_start_)
    start_baud_ = start_baud_ == configured_baud_ ? *target_baud_ : configured_baud_;
  if (++round_ < kRounds) return start_round(now);
  stage_ = Stage::not_streaming;
  deadline_ = now + kRetryAfter;
  log_.warn("device " + device_name_ + ": asked the WitMotion sensor for " + rate_text(asked_.hz) + " " +
            std::to_string(kRounds) + " times; " + why_not() + "; listening to what comes");
}

void WitmotionConfigurer::watch_rate(Clock::time_point now) {
  if (rate_ok()) {
    low_since_ = {};
    return;
  }
  if (low_since_ == Clock::time_point{}) low_since_ = now;
  if (now - low_since_ >= kSettle) start_cycle(now);  // e.g. power-cycled without `persist`
}

bool WitmotionConfigurer::switch_baud(unsigned baud) {
  if (!link_.set_baud || !link_.set_baud(baud)) return false;
  line_baud_ = baud;
  return true;
}

void WitmotionConfigurer::send(const wm::Command& command) {
  ++commands_sent_;
  if (link_.write(command)) {
    bytes_written_ += command.size();
  } else {
    ++write_failures_;
  }
}

void WitmotionConfigurer::on_link_message(const protocol::LinkMessage& message) noexcept {
  if (stage_ == Stage::stopped || message.id != wm::kTypeRegisterReply || message.payload.size() < 8) return;
  std::array<std::int16_t, 4> registers{};
  for (std::size_t i = 0; i < 4; ++i) registers[i] = protocol::bytes::load_i16_le(message.payload.data() + 2 * i);
  last_reply_ = registers;
  reply_this_round_ = true;
  ++register_replies_;
}

std::string WitmotionConfigurer::why_not() const {
  const std::string arrives = "the gyro arrives at " + rate_text(measured_rate_hz());
  if (!last_reply_) return "no register reply came; " + arrives;
  const auto& r = *last_reply_;
  const bool taken = static_cast<std::uint16_t>(r[0]) == wm::kCalibrationContent && r[1] == asked_.code;
  if (!taken) {
    return "it did not take the settings (RSW reads " + hex_text(static_cast<std::uint16_t>(r[0])) +
           ", RRATE " + hex_text(static_cast<std::uint16_t>(r[1])) +
           "): a sensor that ignores the unlock; " + arrives;
  }
  return "it took the settings but " + arrives + " (is the bit rate enough?)";
}

nlohmann::json WitmotionConfigurer::status() const {
  nlohmann::json out = {{"stage", to_string(stage_)},
                        {"rate_hz", asked_.hz},
                        {"measured_rate_hz", measured_rate_hz()},
                        {"content", {"time", "accel", "gyro", "mag"}},
                        {"baud", line_baud_},
                        {"persist", persist_},
                        {"rounds", rounds_},
                        {"request_cycles", request_cycles_},
                        {"commands_sent", commands_sent_},
                        {"bytes_written", bytes_written_},
                        {"write_failures", write_failures_},
                        {"register_replies", register_replies_}};
  out["target_baud"] = target_baud_ ? nlohmann::json(*target_baud_) : nlohmann::json(nullptr);
  if (last_reply_) {
    out["registers"] = {{"RSW", static_cast<std::uint16_t>((*last_reply_)[0])},
                        {"RRATE", static_cast<std::uint16_t>((*last_reply_)[1])},
                        {"BAUD", static_cast<std::uint16_t>((*last_reply_)[2])}};
  } else {
    out["registers"] = nullptr;
  }
  return out;
}

std::optional<InputProblem> WitmotionConfigurer::problem() const {
  if (stage_ == Stage::stopped || rate_ok()) return std::nullopt;
  switch (stage_) {
    case Stage::sending:
    case Stage::verifying:
      if (round_ == 0) return std::nullopt;  // the first round is still under way
      [[fallthrough]];
    case Stage::not_streaming:
    case Stage::streaming:
      return InputProblem{"rate_too_low", "the WitMotion sensor was asked for " + rate_text(asked_.hz) +
                                              "; " + why_not() + ". The daemon keeps listening."};
    case Stage::stopped: break;
  }
  return std::nullopt;
}

}  // namespace imucal::transport
