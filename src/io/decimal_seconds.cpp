#include "io/decimal_seconds.hpp"

#include <cmath>
#include <limits>

#include "core/units.hpp"

namespace imucal::io {
namespace {

constexpr std::uint64_t kNsPerS = static_cast<std::uint64_t>(units::kNanosecondsPerSecond);
constexpr std::uint64_t kMaxNs = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
constexpr int kFractionDigits = 9;

constexpr bool is_digit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

std::to_chars_result seconds_to_chars(char* first, char* last, std::int64_t time_ns) noexcept {
  char* p = first;
  // Unsigned negation is defined for INT64_MIN as well.
  std::uint64_t magnitude = static_cast<std::uint64_t>(time_ns);
  if (time_ns < 0) {
    if (p == last) return {last, std::errc::value_too_large};
    *p++ = '-';
    magnitude = 0 - magnitude;
  }
  const auto whole = std::to_chars(p, last, magnitude / kNsPerS);
  if (whole.ec != std::errc{}) return whole;
  p = whole.ptr;
  if (last - p < 1 + kFractionDigits) return {last, std::errc::value_too_large};
  *p++ = '.';
  std::uint64_t fraction = magnitude % kNsPerS;
  for (int i = kFractionDigits - 1; i >= 0; --i) {
    p[i] = static_cast<char>('0' + fraction % 10);
    fraction /= 10;
  }
  return {p + kFractionDigits, std::errc{}};
}

std::from_chars_result seconds_from_chars(const char* first, const char* last,
                                          std::int64_t& time_ns) noexcept {
  const char* p = first;
  bool negative = false;
  if (p != last && (*p == '-' || *p == '+')) {
    negative = *p == '-';
    ++p;
  }
  const char* const unsigned_start = p;

  std::uint64_t whole = 0;
  bool overflow = false;
  for (; p != last && is_digit(*p); ++p) {
    // Keep consuming digits after overflow so that the caller sees where the number ends.
    if (whole <= kMaxNs / kNsPerS) {
      whole = whole * 10 + static_cast<std::uint64_t>(*p - '0');
    } else {
      overflow = true;
    }
  }
  if (whole > kMaxNs / kNsPerS) overflow = true;
  std::size_t digit_count = static_cast<std::size_t>(p - unsigned_start);

  std::uint64_t fraction = 0;
  bool round_up = false;
  if (p != last && *p == '.') {
    ++p;
    int fraction_digits = 0;
    for (; p != last && is_digit(*p); ++p, ++fraction_digits) {
      if (fraction_digits < kFractionDigits) {
        fraction = fraction * 10 + static_cast<std::uint64_t>(*p - '0');
      } else if (fraction_digits == kFractionDigits) {
        round_up = *p >= '5';
      }
      ++digit_count;
    }
    for (int i = fraction_digits; i < kFractionDigits; ++i) fraction *= 10;
  }
  if (digit_count == 0) return {first, std::errc::invalid_argument};

  // An exponent needs the decimal point moved; rare in captures, so go through a double.
  if (p != last && (*p == 'e' || *p == 'E')) {
    const char* q = p + 1;
    if (q != last && (*q == '-' || *q == '+')) ++q;
    if (q != last && is_digit(*q)) {
      double seconds = 0.0;
      // from_chars accepts no '+': parse the unsigned part and apply the sign here.
      const auto parsed = std::from_chars(unsigned_start, last, seconds);
      if (parsed.ec != std::errc{}) return {parsed.ptr, std::errc::result_out_of_range};
      const double ns = std::round(seconds * 1e9);
      // 2^63 is exactly representable; anything at or above it does not fit.
      if (!std::isfinite(ns) || ns >= 9223372036854775808.0) {
        return {parsed.ptr, std::errc::result_out_of_range};
      }
      const auto magnitude = static_cast<std::int64_t>(ns);
      time_ns = negative ? -magnitude : magnitude;
      return {parsed.ptr, std::errc{}};
    }
  }

  if (overflow) return {p, std::errc::result_out_of_range};
  // whole <= kMaxNs / kNsPerS, so this product cannot wrap.
  std::uint64_t total = whole * kNsPerS + fraction + (round_up ? 1 : 0);
  if (total > kMaxNs) return {p, std::errc::result_out_of_range};
  const auto magnitude = static_cast<std::int64_t>(total);
  time_ns = negative ? -magnitude : magnitude;
  return {p, std::errc{}};
}

}  // namespace imucal::io
