#include "transport/reader.hpp"

#include <time.h>

#include <spdlog/spdlog.h>

namespace imucal::transport {

namespace {
constexpr std::chrono::milliseconds kFirstRetry{250};
constexpr std::chrono::milliseconds kLongestRetry{5000};
}  // namespace

std::string_view to_string(ReaderState state) {
  switch (state) {
    case ReaderState::connected: return "connected";
    case ReaderState::waiting: return "waiting";
    case ReaderState::error: return "error";
  }
  return "error";
}

// Decoder output → the device's ring. A full ring counts a drop and never blocks.
class Reader::RingSink final : public protocol::SampleSink {
 public:
  explicit RingSink(SampleRing& ring) : ring_(ring) {}
  void on_sample(const ImuSample& sample) override {
    ring_.try_push(sample);
    if (configurer_ != nullptr) configurer_->on_sample(sample);
  }
  void set_configurer(DeviceConfigurer* configurer) { configurer_ = configurer; }

 private:
  SampleRing& ring_;
  DeviceConfigurer* configurer_ = nullptr;
};

Reader::Reader(asio::io_context& io, const transport::DeviceConfig& device, SampleRing& ring,
               std::unique_ptr<protocol::Decoder> decoder)
    : io_(io),
      device_(device),
      ring_(ring),
      decoder_(std::move(decoder)),
      sink_(std::make_unique<RingSink>(ring)),
      retry_timer_(io) {}

Reader::~Reader() {
  if (decoder_) decoder_->observe_link(nullptr);
}

void Reader::attach_configurer(std::unique_ptr<DeviceConfigurer> configurer) {
  configurer_ = std::move(configurer);
  if (decoder_) decoder_->observe_link(configurer_.get());
  sink_->set_configurer(configurer_.get());
}

nlohmann::json Reader::decoder_sources() const {
  return decoder_ ? decoder_->describe_sources() : nlohmann::json::array();
}

std::int64_t Reader::monotonic_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void Reader::start() {
  stopping_ = false;
  try_open();
}

void Reader::stop() {
  stopping_ = true;
  retry_timer_.cancel();
  if (configurer_) configurer_->disconnected();
  close();
  if (!ended_) state_ = ReaderState::waiting;
}

void Reader::try_open() {
  if (stopping_) return;
  std::string what;
  const std::error_code ec = open(what);
  if (ec) {
    state_ = ReaderState::waiting;
    last_error_ = what.empty() ? ec.message() : what;
    log_.warn("device " + device_.name + ": " + last_error_ + "; retrying");
    schedule_retry();
    return;
  }
  if (ever_connected_) ++reconnects_;
  ever_connected_ = true;
  state_ = ReaderState::connected;
  backoff_ = kFirstRetry;
  log_.clear();
  spdlog::info("device {}: connected{}", device_.name, what.empty() ? "" : " (" + what + ")");
  if (decoder_) decoder_->reset();
  start_reading();
  if (configurer_) configurer_->connected();
}

void Reader::schedule_retry() {
  retry_timer_.expires_after(backoff_);
  backoff_ = std::min(backoff_ * 2, kLongestRetry);
  retry_timer_.async_wait([this](const asio_error_code& ec) {
    if (!ec) try_open();
  });
}

void Reader::deliver(std::span<const std::uint8_t> bytes) {
  deliver(bytes, monotonic_now_ns());
}

void Reader::deliver(std::span<const std::uint8_t> bytes, protocol::ArrivalSpan arrival) {
  decoder_->feed(bytes, arrival, *sink_);
}

void Reader::lost(const std::string& what) {
  if (stopping_) return;
  ++read_errors_;
  if (configurer_) configurer_->disconnected();
  close();
  last_error_ = what;
  if (decoder_) decoder_->reset();
  if (!can_reopen()) {
    state_ = ReaderState::error;
    spdlog::error("device {}: {}; it cannot be reopened", device_.name, what);
    return;
  }
  state_ = ReaderState::waiting;
  log_.warn("device " + device_.name + ": " + what + "; waiting for it to come back");
  backoff_ = kFirstRetry;
  schedule_retry();
}

void Reader::finished(const std::string& what) {
  ended_ = true;
  state_ = ReaderState::waiting;
  last_error_ = what;
  spdlog::info("device {}: {}", device_.name, what);
}

}  // namespace imucal::transport
