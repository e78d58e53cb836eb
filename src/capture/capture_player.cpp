#include "capture/capture_player.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "imucal/core/error.hpp"
#include "capture/bag_directory.hpp"
#include "capture/capture_reader.hpp"
#include "io/foreign_file.hpp"
#include "io/mapped_file.hpp"
#include "io/pacing_clock.hpp"
#include "io/pipe_spool.hpp"
#include "io/sample_csv_reader.hpp"
#include "protocol/csv_line_decoder.hpp"
#include "protocol/decoder.hpp"
#include "protocol/mavlink_decoder.hpp"
#include "protocol/protocol_descriptor.hpp"

namespace imucal::capture {
namespace {

using std::chrono::nanoseconds;

// A sample and its pacing time: first the capture clock's raw value, then (once accepted by
// the player) the monotonic due time since the start of play, in capture nanoseconds.
struct Pending {
  ImuSample sample;
  std::int64_t pace_ns;
};

constexpr double kBitsPerByte = 10.0;  // 8N1: start bit, 8 data bits, stop bit
constexpr std::uint32_t kDefaultBaud = 115200;
constexpr std::size_t kRowsPerFill = 256;
// Loop period when a capture has fewer than two distinct times.
constexpr std::int64_t kFallbackPeriodNs = 10'000'000;

// One pass over a capture, producing samples with their raw pacing time.
class Source {
 public:
  virtual ~Source() = default;
  // Appends the samples of the next piece of input. Returns false once the pass is over (the
  // call that reaches the end flushes the decoder and still returns true).
  virtual bool fill(std::vector<Pending>& out) = 0;
  virtual void rewind() = 0;
  virtual const protocol::DecoderCounters& counters() const = 0;
  virtual std::uint64_t position() const = 0;
  virtual std::uint64_t size() const = 0;
  virtual std::uint64_t truncated_records() const { return 0; }
  virtual nlohmann::json sources() const { return nlohmann::json::array(); }
  virtual std::string_view choice_needed() const { return {}; }
};

class SampleCsvSource final : public Source {
 public:
  SampleCsvSource(const std::string& path, bool strict, io::FileAccess access)
      : reader_(path, access), strict_(strict) {
    counters_.bytes = reader_.offset_bytes();
  }

  bool fill(std::vector<Pending>& out) override {
    if (ended_) return false;
    for (std::size_t i = 0; i < kRowsPerFill; ++i) {
      Pending& pending = out.emplace_back();  // parsed in place: no copy of the sample
      const io::SampleCsvReader::Row row = reader_.try_next(pending.sample);
      if (row != io::SampleCsvReader::Row::kSample) out.pop_back();
      if (row == io::SampleCsvReader::Row::kEnd) {
        ended_ = true;
        break;
      }
      ++counters_.frames;
      if (row == io::SampleCsvReader::Row::kMalformed) {
        ++counters_.malformed;
        if (strict_) throw InputError(reader_.last_error());
        continue;
      }
      ++counters_.samples;
      pending.pace_ns = pending.sample.time_ns;
    }
    counters_.bytes += reader_.offset_bytes() - last_offset_;
    last_offset_ = reader_.offset_bytes();
    return true;
  }
  void rewind() override {
    reader_.rewind();
    last_offset_ = reader_.offset_bytes();
    ended_ = false;
  }
  const protocol::DecoderCounters& counters() const override { return counters_; }
  std::uint64_t position() const override { return reader_.offset_bytes(); }
  std::uint64_t size() const override { return reader_.size_bytes(); }

 private:
  io::SampleCsvReader reader_;
  bool strict_;
  bool ended_ = false;
  std::size_t last_offset_ = reader_.offset_bytes();
  protocol::DecoderCounters counters_;
};

// Records through a protocol decoder.
class DecodedSource final : public Source {
 public:
  enum class Timing {
    kRecords,   // arrival = the record's time (the last timed one for an untimed record)
    kBaudRate,  // arrival = each byte's time at the baud rate; pace by sample time
  };

  DecodedSource(std::unique_ptr<CaptureReader> reader, std::unique_ptr<protocol::Decoder> decoder,
                Timing timing, std::uint32_t baud)
      : reader_(std::move(reader)),
        decoder_(std::move(decoder)),
        timing_(timing),
        ns_per_byte_(kBitsPerByte * 1e9 / baud),
        sink_(*this) {}

  bool fill(std::vector<Pending>& out) override {
    if (ended_) return false;
    out_ = &out;
    CaptureRecord record;
    if (reader_->next(record)) {
      protocol::ArrivalSpan arrival(last_time_ns_);
      if (timing_ == Timing::kRecords) {
        if (record.timed) last_time_ns_ = record.time_ns;
        arrival = protocol::ArrivalSpan(last_time_ns_);
      } else {
        // each byte at its own time on the line, not the whole record at its end
        const double start = static_cast<double>(record.offset - reader_->body_offset());
        const double end = start + static_cast<double>(record.bytes.size());
        arrival = protocol::ArrivalSpan(static_cast<std::int64_t>(start * ns_per_byte_),
                                        static_cast<std::int64_t>(end * ns_per_byte_));
      }
      pace_ns_ = arrival.until_ns;
      decoder_->feed(record.bytes, arrival, sink_);
    } else {
      decoder_->finish(sink_);
      ended_ = true;
    }
    out_ = nullptr;
    return true;
  }
  void rewind() override {
    reader_->rewind();
    decoder_->reset();
    ended_ = false;
    last_time_ns_ = 0;
  }
  const protocol::DecoderCounters& counters() const override { return decoder_->counters(); }
  std::uint64_t position() const override { return reader_->position(); }
  std::uint64_t size() const override { return reader_->size_bytes(); }
  std::uint64_t truncated_records() const override { return reader_->truncated_records(); }
  nlohmann::json sources() const override { return decoder_->describe_sources(); }
  std::string_view choice_needed() const override { return decoder_->choice_needed(); }

 private:
  class Collect final : public protocol::SampleSink {
   public:
    explicit Collect(DecodedSource& source) : source_(source) {}
    void on_sample(const ImuSample& sample) override {
      const std::int64_t pace =
          source_.timing_ == Timing::kRecords ? source_.pace_ns_ : sample.time_ns;
      source_.out_->push_back({sample, pace});
    }

   private:
    DecodedSource& source_;
  };

  std::unique_ptr<CaptureReader> reader_;
  std::unique_ptr<protocol::Decoder> decoder_;
  Timing timing_;
  double ns_per_byte_;
  Collect sink_;
  std::vector<Pending>* out_ = nullptr;
  std::int64_t last_time_ns_ = 0;
  std::int64_t pace_ns_ = 0;
  bool ended_ = false;
};

// Capture times are arbitrary 64-bit values (a corrupt frame may carry any time): the loop
// arithmetic saturates instead of overflowing.
std::int64_t saturating_add(std::int64_t a, std::int64_t b) {
  std::int64_t r;
  if (!__builtin_add_overflow(a, b, &r)) return r;
  return b > 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
}
std::int64_t saturating_sub(std::int64_t a, std::int64_t b) {
  std::int64_t r;
  if (!__builtin_sub_overflow(a, b, &r)) return r;
  return b < 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
}

// Mean step of a sequence's distinct values, or the fallback.
std::int64_t mean_step(std::int64_t span, std::uint64_t steps) {
  if (steps == 0 || span <= 0) return kFallbackPeriodNs;
  return std::max<std::int64_t>(1, span / static_cast<std::int64_t>(steps));
}

// The capture's decoder options: the header's, overridden key by key by the caller's.
nlohmann::json merged_options(const nlohmann::json& base, const nlohmann::json& given) {
  if (!given.is_null() && !given.is_object()) {
    throw ConfigError("options: expected an object");
  }
  nlohmann::json merged = base.is_object() ? base : nlohmann::json::object();
  if (given.is_object()) {
    for (const auto& [key, value] : given.items()) merged[key] = value;
  }
  return merged;
}

// A protocol the caller names must find frames in this much of the file's start.
constexpr std::size_t kForcedProbeBytes = 64 * 1024;

// Binary protocols whose probe counts checksummed or self-described frames, and the DataFlash
// text log, which starts with its FMT lines; other text protocols (csv, candump) decide line by
// line and are not probed.
bool is_framed_binary(std::string_view protocol) {
  return protocol == "mavlink" || protocol == "tlog" || protocol == "witmotion" ||
         protocol == "witmotion_record" || protocol == "ulog" || protocol == "dataflash" ||
         protocol == "dataflash_text";
}

std::string known_protocols() {
  std::string known = "auto";
  for (const auto& p : protocol::protocol_table()) known += ", " + std::string(p.name);
  return known + ", hidrec";
}

}  // namespace

struct CapturePlayer::Impl {
  std::unique_ptr<Source> source;
  std::string protocol;
  CaptureKind kind = CaptureKind::kUnknown;
  double speed = 1.0;
  bool loop = false;

  std::vector<Pending> buffer;
  std::size_t head = 0;

  io::PacingClock pacing{kMaxPacingGap};
  // sample times of the current pass, before the loop offset
  bool pass_has_sample = false;
  std::int64_t pass_first_time = 0;
  std::int64_t pass_last_time = 0;
  std::uint64_t pass_time_steps = 0;
  std::int64_t sample_offset = 0;

  std::uint64_t samples = 0;
  std::uint64_t loops = 0;
  std::uint64_t bytes_before = 0;  // file bytes of the completed passes

  void accept(std::size_t from) {
    for (std::size_t i = from; i < buffer.size(); ++i) {
      Pending& p = buffer[i];
      p.pace_ns = pacing.due(p.pace_ns);

      const std::int64_t t = p.sample.time_ns;
      if (!pass_has_sample) {
        pass_has_sample = true;
        pass_first_time = t;
      } else if (t > pass_last_time) {
        ++pass_time_steps;
      }
      pass_last_time = t;
      p.sample.time_ns = saturating_add(t, sample_offset);
    }
  }

  // Starts the next loop; false if it would be empty.
  bool restart() {
    if (!pass_has_sample) return false;
    const std::int64_t time_span = saturating_sub(pass_last_time, pass_first_time);
    sample_offset = saturating_add(
        sample_offset, saturating_add(time_span, mean_step(time_span, pass_time_steps)));
    pacing.restart(nanoseconds(kFallbackPeriodNs));
    pass_has_sample = false;
    pass_time_steps = 0;
    bytes_before += source->position();
    source->rewind();
    ++loops;
    return true;
  }

  // More samples into the (empty) buffer; false at the end of play.
  bool refill() {
    for (;;) {
      if (source->fill(buffer)) {
        accept(0);
        if (!buffer.empty()) return true;
        continue;
      }
      if (!loop || !restart()) return false;
    }
  }

  nanoseconds to_elapsed(std::int64_t due) const { return io::PacingClock::scaled(due, speed); }
};

CapturePlayer::CapturePlayer(const std::string& path, const CapturePlayerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  // The probe and the source both open the capture; a pipe is read once, for both of them.
  const io::PipeSpool spool(path);
  m.speed = options.speed;
  m.loop = options.loop;
  if (!std::isfinite(options.speed)) throw ConfigError("speed: must be a finite number");
  const std::string& requested = options.protocol;
  const bool is_auto = requested == "auto";
  if (!is_auto && requested != "hidrec" && protocol::find_protocol(requested) == nullptr) {
    throw ConfigError("protocol: unknown \"" + requested + "\" (known: " + known_protocols() + ")");
  }

  // What the file is.
  CaptureFormat format;
  std::string unrecognised;
  std::string foreign;     // what the file is, if a kind imucal does not read
  int forced_score = 100;  // how well a protocol named by the caller fits the file's start
  {
    // Only the start decides, so only the start is read.
    // (a ROS 2 bag's directory: its first storage file)
    const io::MappedFile probe(bag_storage_files(path).front(), io::FileAccess::copy,
                               std::max(CaptureReader::kDetectBytes, kForcedProbeBytes));
    const auto head = probe.bytes().first(std::min(probe.size(), CaptureReader::kDetectBytes));
    format = detect_capture_format(head);
    if (format.kind == CaptureKind::kUnknown) unrecognised = io::unrecognised_capture_message(path, head);
    foreign = std::string(io::name_foreign_file(head));
    if (const protocol::ProtocolDescriptor* p = protocol::find_protocol(requested);
        p != nullptr && is_framed_binary(requested)) {
      forced_score = p->probe(probe.bytes().first(std::min(probe.size(), kForcedProbeBytes)));
    }
  }
  CaptureKind kind = format.kind;
  std::string proto;  // decoder protocol name
  if (kind == CaptureKind::kRecords) {
    // The header decides; an explicit protocol must agree with it.
    auto reader = std::make_unique<CaptureReader>(path, CaptureKind::kRecords, CaptureReader::kDefaultRawChunkBytes,
                                                  options.access);
    proto = reader->protocol();
    const bool hid_asked = requested == "hid" || requested == "hidrec";
    if (!is_auto && !(hid_asked ? proto == "hid" : proto == requested)) {
      throw InputError(path + ": an imucal capture of protocol \"" + proto + "\", not \"" +
                       requested + "\"");
    }
  } else if (is_auto) {
    if (kind == CaptureKind::kUnknown) {
      throw UnrecognisedCaptureError(unrecognised);
    }
    proto = format.protocol;
  } else {
    proto = requested;
    if (proto == "hid" || proto == "hidrec") {
      throw InputError(path + ": protocol \"" + requested +
                       "\" needs an imucal capture (one HID report per record), got a " +
                       std::string(to_string(kind)));
    }
    if (forced_score == 0) {
      // Decoding it anyway would only find the rare run of noise that passes a checksum.
      std::string what = path + ": no " + requested + " frames in its first " +
                         std::to_string(kForcedProbeBytes / 1024) + " KiB";
      if (format.kind != CaptureKind::kUnknown) {
        what += " (it looks like a " + std::string(to_string(format.kind));
        if (!format.protocol.empty()) what += " of protocol \"" + format.protocol + "\"";
        what += ")";
      } else if (!foreign.empty()) {
        what += " (this is " + foreign + ")";
      }
      throw InputError(what);
    }
    if (proto == "can") proto = "candump";
    if (proto == "mcap" && kind == CaptureKind::kSqliteBag) kind = CaptureKind::kSqliteBag;
    else if (proto == "tlog") kind = CaptureKind::kTlog;
    else if (proto == "candump") kind = CaptureKind::kCandumpLog;
    else if (proto == "csv") kind = kind == CaptureKind::kSampleCsv ? kind : CaptureKind::kRawStream;
    else if (is_flight_log_protocol(proto)) kind = CaptureKind::kFlightLog;
    else kind = CaptureKind::kRawStream;
  }
  if (proto == "hidrec") proto = "hid";
  m.kind = kind;
  m.protocol = proto;

  if (kind == CaptureKind::kSampleCsv) {
    // Options are checked as the CSV-lines decoder's, so that a wrong key is still an error.
    if (!options.decoder_options.is_null()) {
      protocol::CsvLineOptions::from_json(merged_options({}, options.decoder_options));
    }
    m.source = std::make_unique<SampleCsvSource>(path, options.strict, options.access);
    return;
  }

  nlohmann::json base = nlohmann::json::object();
  std::uint32_t baud = kDefaultBaud;
  std::unique_ptr<CaptureReader> reader;
  if (kind == CaptureKind::kRecords) {
    reader = std::make_unique<CaptureReader>(path, CaptureKind::kRecords, CaptureReader::kDefaultRawChunkBytes,
                                             options.access);
    base = reader->header()->options;
    baud = reader->header()->serial.baud;
  } else {
    reader = std::make_unique<CaptureReader>(path, kind, CaptureReader::kDefaultRawChunkBytes, options.access);
  }
  nlohmann::json decoder_options = merged_options(base, options.decoder_options);
  if (const auto it = decoder_options.find("baud"); it != decoder_options.end()) {
    if (!it->is_number_integer() || it->get<std::int64_t>() < 1 ||
        it->get<std::int64_t>() > 100'000'000) {
      throw ConfigError("options.baud: expected an integer in [1, 100000000]");
    }
    baud = static_cast<std::uint32_t>(it->get<std::int64_t>());
    decoder_options.erase(it);
  }
  std::unique_ptr<protocol::Decoder> decoder;
  if (kind == CaptureKind::kTlog) {
    // Packets with the tlog's time as their arrival time, as the tlog decoder has it.
    decoder = std::make_unique<protocol::MavlinkDecoder>(
        protocol::MavlinkOptions::from_json(decoder_options, "tlog"));
  } else {
    decoder = protocol::make_decoder(proto, decoder_options);
  }
  if (kind == CaptureKind::kRecords && reader->header()->datagrams() &&
      decoder->framing() != protocol::Framing::kDatagram) {
    throw InputError(path + ": header: transport \"hidraw\" with the stream protocol \"" + proto +
                     "\"");
  }
  if (kind != CaptureKind::kRecords && decoder->framing() == protocol::Framing::kDatagram) {
    throw InputError(path + ": protocol \"" + proto + "\" needs an imucal capture");
  }
  // Untimed bytes are spread over the time the line takes; samples pace by their own time.
  const bool untimed = kind == CaptureKind::kRawStream || kind == CaptureKind::kFlightLog;
  const auto timing = untimed ? DecodedSource::Timing::kBaudRate : DecodedSource::Timing::kRecords;
  m.source = std::make_unique<DecodedSource>(std::move(reader), std::move(decoder), timing, baud);
}

CapturePlayer::~CapturePlayer() = default;
CapturePlayer::CapturePlayer(CapturePlayer&&) noexcept = default;
CapturePlayer& CapturePlayer::operator=(CapturePlayer&&) noexcept = default;

std::optional<nanoseconds> CapturePlayer::play(nanoseconds elapsed, protocol::SampleSink& sink,
                                               std::size_t max_samples) {
  Impl& m = *impl_;
  const bool paced = m.speed > 0.0;
  std::size_t delivered = 0;
  for (;;) {
    if (m.head == m.buffer.size()) {
      m.buffer.clear();
      m.head = 0;
      if (!m.refill()) return std::nullopt;
    }
    const Pending& p = m.buffer[m.head];
    if (paced) {
      const nanoseconds due = m.to_elapsed(p.pace_ns);
      if (due > elapsed || delivered >= max_samples) return due;
    } else if (delivered >= max_samples) {
      return elapsed;
    }
    sink.on_sample(p.sample);
    ++m.head;
    ++delivered;
    ++m.samples;
  }
}

const protocol::DecoderCounters& CapturePlayer::decoder_counters() const {
  return impl_->source->counters();
}
std::uint64_t CapturePlayer::bytes_read() const {
  return impl_->bytes_before + impl_->source->position();
}
std::uint64_t CapturePlayer::samples() const { return impl_->samples; }
std::uint64_t CapturePlayer::loops() const { return impl_->loops; }
double CapturePlayer::progress() const {
  const std::uint64_t size = impl_->source->size();
  if (size == 0) return 1.0;
  return static_cast<double>(impl_->source->position()) / static_cast<double>(size);
}
std::string_view CapturePlayer::protocol() const { return impl_->protocol; }
std::string_view CapturePlayer::format() const { return to_string(impl_->kind); }
std::uint64_t CapturePlayer::truncated_records() const {
  return impl_->source->truncated_records();
}
nlohmann::json CapturePlayer::sources() const { return impl_->source->sources(); }
std::string_view CapturePlayer::choice_needed() const { return impl_->source->choice_needed(); }

}  // namespace imucal::capture
