// Configures a WitMotion sensor on a serial link (docs/device_configuration.md): after each
// open it sends, 100 ms apart,
//   the unlock;
//   where `configure.baud` asks for another bit rate: BAUD, then the port switches to it, and
//     after 200 ms the unlock again;
//   RSW = time, acceleration, angular velocity, magnetic field (what calibration needs);
//   RRATE = the slowest return rate of at least `configure.rate_hz`;
//   SAVE, only where `options.persist` is true;
//   a read of the registers RSW, RRATE and BAUD, whose reply shows whether they were taken.
// Then it judges by the rate that arrives, kSettle later, by the samples' own clock: below
// kLowRateFraction of the rate asked, it sends the whole sequence again, kRounds times in all,
// then keeps listening, reports "rate_too_low" and starts over every kRetryAfter. A sensor
// that goes quiet is never recognised by its bytes alone, so where a bit rate change was asked
// and a round saw not one sample, the next round starts at the other bit rate: the sensor may
// still be at the rate an earlier (persisted) configuration left it at.
#pragma once

#include <array>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "core/rate_limited_log.hpp"
#include "protocol/witmotion_commands.hpp"
#include "protocol/witmotion_options.hpp"
#include "transport/device_configurer.hpp"

namespace imucal::transport {

class WitmotionConfigurer final : public DeviceConfigurer {
 public:
  static constexpr std::chrono::milliseconds kStepGap{100};
  static constexpr std::chrono::milliseconds kBaudSettle{200};
  static constexpr int kRounds = 3;
  static constexpr std::chrono::seconds kRetryAfter{30};
  static constexpr std::chrono::milliseconds kTick{50};

  WitmotionConfigurer(asio::io_context& io, const DeviceConfig& device,
                      const protocol::WitmotionOptions& options, Link link);
  ~WitmotionConfigurer() override;

  void connected() override;
  void disconnected() override;
  void on_link_message(const protocol::LinkMessage& message) noexcept override;
  nlohmann::json status() const override;
  std::optional<InputProblem> problem() const override;

 private:
  enum class Stage { stopped, sending, verifying, streaming, not_streaming };
  static const char* to_string(Stage stage);

  struct Step {
    protocol::witmotion::Command command{};  // sent when switch_to_baud is 0
    unsigned switch_to_baud = 0;             // else: the port changes to this bit rate
    std::chrono::milliseconds gap_after{kStepGap};
  };

  void schedule_tick();
  void tick(Clock::time_point now);
  void start_cycle(Clock::time_point now);
  void start_round(Clock::time_point now);
  void run_steps(Clock::time_point now);
  void judge_round(Clock::time_point now);
  void watch_rate(Clock::time_point now);
  bool switch_baud(unsigned baud);
  void send(const protocol::witmotion::Command& command);
  bool rate_ok() const { return rate_reaches(asked_.hz); }
  std::string why_not() const;

  asio::steady_timer timer_;
  std::string device_name_;
  Link link_;
  protocol::witmotion::ReturnRate asked_;
  unsigned configured_baud_;               // devices[].baud: where the port opens
  std::optional<unsigned> target_baud_;    // configure.baud
  bool persist_;

  Stage stage_ = Stage::stopped;
  std::vector<Step> steps_;
  std::size_t next_step_ = 0;
  Clock::time_point next_step_at_{};
  Clock::time_point deadline_{};
  Clock::time_point low_since_{};
  unsigned line_baud_ = 0;
  unsigned start_baud_ = 0;
  int round_ = 0;
  std::uint64_t samples_at_round_start_ = 0;
  std::optional<std::array<std::int16_t, 4>> last_reply_;  // RSW, RRATE, BAUD, AXOFFSET
  bool reply_this_round_ = false;

  std::uint64_t commands_sent_ = 0;
  std::uint64_t bytes_written_ = 0;
  std::uint64_t write_failures_ = 0;
  std::uint64_t rounds_ = 0;
  std::uint64_t request_cycles_ = 0;
  std::uint64_t register_replies_ = 0;

  imucal::RateLimitedLog log_;
};

}  // namespace imucal::transport
