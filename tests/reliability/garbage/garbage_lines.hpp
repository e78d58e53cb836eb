// Text lines (CSV, candump, DataFlash text): garbage lines no line decoder can take for data
// or a header, and the counters they must give.
#pragma once

#include <string>

#include "garbage_support.hpp"

namespace imucal::garbage {

// A line of random bytes that no line decoder can take for data or a header: it starts with
// '~' and holds no '\n', '_' or '('. Its length (without '\n') is `length`.
inline std::string noise_line(Rng& rng, std::size_t length) {
  std::string line(length, '~');
  for (std::size_t i = 1; i < length; ++i) {
    char c = static_cast<char>(rng.byte());
    while (c == '\n' || c == '_' || c == '(') c = static_cast<char>(rng.byte());
    line[i] = c;
  }
  return line + "\n";
}

struct LineCounts {
  std::size_t lines = 0;       // lines the decoder frames (not oversize)
  std::size_t malformed = 0;
  std::size_t unknown = 0;
  std::size_t oversize = 0;
  std::size_t discarded = 0;   // bytes of oversize lines, newline included
  std::size_t runs = 0;        // runs of consecutive oversize lines
  bool in_oversize = false;
  std::size_t garbage = 0;     // bytes of all garbage lines

  void add(const std::string& line, std::size_t max_line_bytes, bool malformed_if_framed,
           bool unknown_if_framed) {
    garbage += line.size();
    if (line.size() - 1 > max_line_bytes) {
      ++oversize;
      discarded += line.size();
      if (!in_oversize) ++runs;
      in_oversize = true;
      return;
    }
    in_oversize = false;
    ++lines;
    malformed += malformed_if_framed ? 1 : 0;
    unknown += unknown_if_framed ? 1 : 0;
  }
  void framed_line() {
    in_oversize = false;
    ++lines;
  }
  // What a line decoder must count for a stream of `bytes` holding these lines and `samples`
  // samples; every other counter stays 0.
  p::DecoderCounters expected_counters(std::size_t bytes, std::size_t samples) const {
    return {.bytes = bytes,
            .frames = lines,
            .samples = samples,
            .resyncs = runs,
            .discarded_bytes = discarded,
            .oversize = oversize,
            .unknown_messages = unknown,
            .malformed = malformed};
  }
};

// The length of a garbage line: mostly short, some around the decoder's bound, a few far over.
inline std::size_t noise_length(Rng& rng, std::size_t max_line_bytes) {
  const std::size_t kind = rng.below(16);
  if (kind == 0) return 0;
  if (kind == 1) return rng.between(max_line_bytes - 2, max_line_bytes + 2);
  if (kind == 2) return rng.between(max_line_bytes, 3 * kMaxChunkBytes);
  return rng.between(1, 400);
}

inline std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t nl = text.find('\n', pos);
    lines.push_back(text.substr(pos, nl + 1 - pos));
    pos = nl + 1;
  }
  return lines;
}

}  // namespace imucal::garbage
