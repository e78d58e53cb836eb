// Reassembles LF-terminated lines from a byte stream read in arbitrary pieces, with a cap on the
// line length. A parser in the Boost.Asio examples' style: each call says line / need more / bad.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace imucal::api {

class LineReassembler {
 public:
  enum class Result { line, need_more, oversize };

  // `max_line_bytes`: the longest accepted line, without its LF (a CR before the LF is not
  // counted either).
  explicit LineReassembler(std::size_t max_line_bytes) : max_line_bytes_(max_line_bytes) {}

  // Appends bytes as they were read.
  void append(std::string_view bytes) { buffer_.append(bytes); }

  // The next complete line, without LF or CRLF, into `line`; need_more when no LF has arrived
  // yet; oversize once the line being assembled is longer than the cap (with or without its LF).
  // After oversize the reassembler holds no useful state.
  Result next(std::string& line);

  // The bytes after the last LF (a final unterminated line at end of stream). Empty if none.
  // Oversize when that remainder is over the cap.
  Result take_remainder(std::string& line);

 private:
  std::size_t max_line_bytes_;
  std::string buffer_;
  std::size_t start_ = 0;  // first byte of the line being assembled
  std::size_t scan_ = 0;   // bytes before this are known to hold no LF (from start_)
};

}  // namespace imucal::api
