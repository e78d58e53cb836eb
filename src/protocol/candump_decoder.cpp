#include "protocol/candump_decoder.hpp"

#include "protocol/candump_record.hpp"

namespace imucal::protocol {

CandumpDecoder::CandumpDecoder(CanLayout layout, std::string interface)
    : LineDecoder(kMaxLineBytes), signals_(std::move(layout)), interface_(std::move(interface)) {}

void CandumpDecoder::on_line(std::string_view line, std::int64_t, SampleSink& sink) noexcept {
  CandumpRecord record;
  switch (parse_candump_line(line, record)) {
    case CandumpLine::kSkip:
      return;
    case CandumpLine::kInvalid:
      ++counters_.malformed;
      return;
    case CandumpLine::kFrame:
      break;
  }
  if (!interface_.empty() && interface_ != record.interface) {
    ++counters_.filtered;
    return;
  }
  signals_.decode(record.frame, record.time_ns, sink, counters_);
}

}  // namespace imucal::protocol
