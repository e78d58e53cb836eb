#include "line_reassembler.hpp"

namespace imucal::api {
namespace {

std::string_view without_cr(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

}  // namespace

LineReassembler::Result LineReassembler::next(std::string& line) {
  const std::size_t lf = buffer_.find('\n', scan_ > start_ ? scan_ : start_);
  if (lf == std::string::npos) {
    scan_ = buffer_.size();
    // One byte of slack for a CR whose LF has not arrived yet.
    if (buffer_.size() - start_ > max_line_bytes_ + 1) return Result::oversize;
    // Drop consumed lines so the buffer holds only the partial one.
    if (start_ > 0) {
      buffer_.erase(0, start_);
      scan_ -= start_;
      start_ = 0;
    }
    return Result::need_more;
  }
  const std::string_view found =
      without_cr(std::string_view(buffer_).substr(start_, lf - start_));
  if (found.size() > max_line_bytes_) return Result::oversize;
  line.assign(found);
  start_ = lf + 1;
  scan_ = start_;
  return Result::line;
}

LineReassembler::Result LineReassembler::take_remainder(std::string& line) {
  const std::string_view rest = without_cr(std::string_view(buffer_).substr(start_));
  if (rest.size() > max_line_bytes_) return Result::oversize;
  line.assign(rest);
  buffer_.clear();
  start_ = scan_ = 0;
  return line.empty() ? Result::need_more : Result::line;
}

}  // namespace imucal::api
