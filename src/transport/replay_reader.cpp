#include "transport/replay_reader.hpp"

#include "imucal/core/error.hpp"
#include "capture/capture_player.hpp"
#include "transport/wake_grid.hpp"

namespace imucal::transport {

namespace {
// While the ring is full, look again after this long (the worker drains it every tick).
constexpr std::chrono::milliseconds kRingFullRetry{2};
}  // namespace

class ReplayReader::PushSink final : public protocol::SampleSink {
 public:
  explicit PushSink(SampleRing& ring) : ring_(ring) {}
  // The player hands over no more than free_space() samples, so this never drops.
  void on_sample(const ImuSample& sample) override { ring_.try_push(sample); }

 private:
  SampleRing& ring_;
};

ReplayReader::ReplayReader(asio::io_context& io, const transport::DeviceConfig& device,
                           SampleRing& ring)
    : Reader(io, device, ring, nullptr), sink_(std::make_unique<PushSink>(ring)), timer_(io) {}

ReplayReader::~ReplayReader() { close(); }

const protocol::DecoderCounters& ReplayReader::decoder_counters() const {
  return player_ ? player_->decoder_counters() : no_counters_;
}

std::string ReplayReader::choice_needed() const {
  return player_ ? std::string(player_->choice_needed()) : std::string();
}

nlohmann::json ReplayReader::decoder_sources() const {
  return player_ ? player_->sources() : nlohmann::json::array();
}

nlohmann::json ReplayReader::details() const {
  if (!player_) return nlohmann::json::object();
  return {{"replay",
           {{"protocol", player_->protocol()},
            {"progress", player_->progress()},
            {"loops", player_->loops()},
            {"finished", ended()}}}};
}

std::error_code ReplayReader::open(std::string& what) {
  if (ended()) return {};
  try {
    capture::CapturePlayerOptions options;
    options.protocol = device().protocol;
    options.decoder_options = device().decoder_options();
    options.speed = device().speed;
    options.loop = device().loop;
    // read into memory: the capture replaced or truncated while it plays must not kill the
    // daemon (a mapping would take SIGBUS)
    options.access = io::FileAccess::copy;
    player_ = std::make_unique<capture::CapturePlayer>(device().path, options);
  } catch (const std::exception& e) {
    what = e.what();
    return std::make_error_code(std::errc::io_error);
  }
  what = device().path + " (" + std::string(player_->protocol()) + ")";
  return {};
}

void ReplayReader::start_reading() {
  started_ = std::chrono::steady_clock::now();
  play_due();
}

void ReplayReader::play_due() {
  if (stopping() || !player_) return;
  const auto elapsed = std::chrono::steady_clock::now() - started_;
  const std::size_t room = ring().free_space();
  std::optional<std::chrono::nanoseconds> next;
  if (room > 0) {
    next = player_->play(std::chrono::duration_cast<std::chrono::nanoseconds>(elapsed), *sink_,
                         room);
    if (!next) {
      finished(device().path + ": end of capture");
      return;
    }
  }
  // Ring full, or more already due: come back shortly; otherwise at the first point of the wake
  // grid when the next sample is due (so replay devices share their wake-ups).
  const bool behind = !next || *next <= elapsed;
  if (behind)
    timer_.expires_after(kRingFullRetry);
  else
    timer_.expires_at(wake_point_at_or_after(
        started_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(*next)));
  timer_.async_wait([this](const asio_error_code& ec) {
    if (!ec) play_due();
  });
}

void ReplayReader::close() { timer_.cancel(); }

}  // namespace imucal::transport
