// Exact conversion between integer nanoseconds and decimal seconds text ("12.003500000").
// Going through a double would lose nanoseconds beyond ~2^53 ns (~104 days of clock origin),
// so text timestamps are converted digit by digit. Used by the sample CSV and anything else that
// prints or reads a time in seconds at a record boundary.
//
// Both functions follow the std::to_chars / std::from_chars conventions: no allocation, no
// exceptions, no locale, thread-safe.
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdint>

namespace imucal::io {

// Longest output of seconds_to_chars: "-9223372036.854775808".
inline constexpr std::size_t kMaxSecondsChars = 21;

// Writes time_ns as seconds with exactly nine fraction digits ("-0.000000001", "135.326642000").
// Returns {end, errc{}}, or {last, errc::value_too_large} if [first, last) is too short
// (kMaxSecondsChars always suffices).
std::to_chars_result seconds_to_chars(char* first, char* last, std::int64_t time_ns) noexcept;

// Parses "[+|-]digits[.digits]" seconds into time_ns, exactly: digits past the ninth fraction
// digit round half away from zero. A trailing exponent ("1.5e-3") is accepted too and then
// converted through a double (exact to within 1 ulp of the value in seconds).
// Returns {end of the number, errc{}}; {first, errc::invalid_argument} if no number starts at
// first; {end of the number, errc::result_out_of_range} if it is beyond +-9223372036.854775807 s
// or not finite. time_ns is written only on success.
std::from_chars_result seconds_from_chars(const char* first, const char* last,
                                          std::int64_t& time_ns) noexcept;

}  // namespace imucal::io
