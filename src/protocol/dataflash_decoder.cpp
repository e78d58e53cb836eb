#include "protocol/dataflash_decoder.hpp"

#include <cmath>
#include <cstring>
#include <string_view>

#include <nlohmann/json.hpp>

#include "protocol/byte_order.hpp"

namespace imucal::protocol {
namespace {

std::string_view fixed_text(const std::uint8_t* p, std::size_t max) {
  const auto* text = reinterpret_cast<const char*>(p);
  std::size_t n = 0;
  while (n < max && text[n] != '\0') ++n;
  return {text, n};
}

double read_stored(char type, const std::uint8_t* p) {
  switch (type) {
    case 'b': return static_cast<std::int8_t>(p[0]);
    case 'B': case 'M': return p[0];
    case 'h': case 'c': return bytes::load_i16_le(p);
    case 'H': case 'C': return bytes::load_u16_le(p);
    case 'i': case 'e': case 'L': return static_cast<std::int32_t>(bytes::load_u32_le(p));
    case 'I': case 'E': return bytes::load_u32_le(p);
    case 'f': return bytes::load_f32_le(p);
    case 'd': {
      const std::uint64_t u = bytes::load_u64_le(p);
      double d;
      std::memcpy(&d, &u, sizeof d);
      return d;
    }
    case 'q': return static_cast<double>(static_cast<std::int64_t>(bytes::load_u64_le(p)));
    case 'Q': return static_cast<double>(bytes::load_u64_le(p));
    default: return std::nan("");
  }
}

// One binary message, read through its layout.
class BinaryRecord final : public DataflashRecord {
 public:
  BinaryRecord(const DataflashCatalog::Layout& layout, const std::uint8_t* message)
      : layout_(layout), message_(message) {}

  double number(std::size_t column) const noexcept override {
    const char type = layout_.format[column];
    const double stored = read_stored(type, field(column));
    const double scale = dataflash::builtin_scale(type);
    return scale != 0.0 ? stored * scale : stored;
  }
  std::uint64_t unsigned_integer(std::size_t column) const noexcept override {
    return bytes::load_u64_le(field(column));
  }
  std::string_view text(std::size_t column) const noexcept override {
    return fixed_text(field(column), dataflash::field_bytes(layout_.format[column]));
  }
  bool int16_array(std::size_t column, std::array<std::int16_t, 32>& out) const noexcept override {
    if (layout_.format[column] != 'a') return false;
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = static_cast<std::int16_t>(bytes::load_u16_le(field(column) + 2 * k));
    return true;
  }

 private:
  const std::uint8_t* field(std::size_t column) const noexcept { return message_ + layout_.offset[column]; }

  const DataflashCatalog::Layout& layout_;
  const std::uint8_t* message_;
};

}  // namespace

DataflashDecoder::DataflashDecoder(const DataflashOptions& options)
    : StreamDecoder(dataflash::kMaxMessageBytes + 2), catalog_(options) {}

void DataflashDecoder::on_reset() noexcept { catalog_.reset(); }

ParseResult DataflashDecoder::parse(const Window& w, SampleSink& sink) noexcept {
  const std::uint8_t* p = w.data();
  const std::size_t n = w.size();
  if (p[0] != dataflash::kHead1) {
    std::size_t i = 1;
    while (i < n && p[i] != dataflash::kHead1) ++i;
    return ParseResult::bad(i);
  }
  if (n < dataflash::kHeaderBytes) return w.at_end() ? ParseResult::bad(n) : ParseResult::need_more();
  if (p[1] != dataflash::kHead2) return ParseResult::bad(1);
  const std::uint8_t type = p[2];
  const DataflashCatalog::Layout& layout = catalog_.layout(type);
  const std::size_t length = type == dataflash::kFormatType ? dataflash::kFormatMessageBytes
                             : layout.defined                 ? layout.length
                                                              : 0;
  if (length < dataflash::kHeaderBytes) {
    // No FMT for this type: its length is unknown, so the message cannot be skipped.
    ++counters_.unknown_messages;
    return ParseResult::bad(2);
  }
  // The message, and the next one's start marker unless the file ends first.
  if (n < length + 2 && !w.at_end()) return ParseResult::need_more();
  if (n < length) return ParseResult::bad(1);  // cut off by the end; a message may start inside
  const bool marker_follows = n == length ||
                              (p[length] == dataflash::kHead1 &&
                               (n == length + 1 || p[length + 1] == dataflash::kHead2));
  if (!marker_follows) return ParseResult::bad(1);

  if (type == dataflash::kFormatType) {
    on_format(p);
  } else {
    catalog_.on_record(type, BinaryRecord(layout, p), sink, counters_);
  }
  return ParseResult::frame(length);
}

void DataflashDecoder::on_format(const std::uint8_t* message) noexcept {
  const std::uint8_t* f = message + dataflash::kHeaderBytes;
  catalog_.define(f[dataflash::kFmtTypeOffset], f[dataflash::kFmtLengthOffset],
                  fixed_text(f + dataflash::kFmtNameOffset, dataflash::kNameBytes),
                  fixed_text(f + dataflash::kFmtFormatOffset, dataflash::kFormatBytes),
                  fixed_text(f + dataflash::kFmtLabelsOffset, dataflash::kLabelsBytes), counters_);
}

nlohmann::json DataflashDecoder::describe_sources() const { return catalog_.describe_sources(); }

}  // namespace imucal::protocol
