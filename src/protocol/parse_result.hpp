// The tri-state answer of a frame parser looking at the start of a byte window
// (as in Boost.Asio's HTTP request parser: good / bad / indeterminate).
#pragma once

#include <cstddef>
#include <cstdint>

namespace imucal::protocol {

enum class ParseStatus : std::uint8_t {
  kFrame,     // a frame of `size` bytes starts the window and was handled
  kBad,       // the first `size` bytes cannot start a frame: drop them and look again
  kNeedMore,  // the window is a (possibly) valid prefix of a frame: wait for more bytes
};

struct ParseResult {
  ParseStatus status = ParseStatus::kNeedMore;
  std::size_t size = 0;  // bytes consumed (kFrame) or to drop (kBad); 0 for kNeedMore

  static constexpr ParseResult frame(std::size_t n) { return {ParseStatus::kFrame, n}; }
  static constexpr ParseResult bad(std::size_t n) { return {ParseStatus::kBad, n}; }
  static constexpr ParseResult need_more() { return {ParseStatus::kNeedMore, 0}; }
};

}  // namespace imucal::protocol
