// A small command-line parser shared by imucal, imucalctl and imucald. Accepts "--name value",
// "--name=value", flags without a value, one-letter aliases ("-o FILE") and positionals; "-" on
// its own is a positional (stdout/stdin) and "--" ends the options. Every failure throws
// imucal::ConfigError whose message names the option, which the subcommand turns into exit 2.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace imucal::cli {

struct OptionSpec {
  std::string_view name;              // long form, with dashes: "--rate-hz"
  bool takes_value = true;            // false: a flag
  std::string_view short_name = {};   // optional alias: "-o"
};

class ParsedArgs {
 public:
  // Parses argv[first .. argc). Throws ConfigError for an unknown option, a missing value, a
  // value given to a flag, or an option given twice.
  ParsedArgs(int argc, char** argv, std::span<const OptionSpec> options, int first = 1);

  bool has(std::string_view name) const;
  // The option's value as given, or empty when the option is absent (flags have "").
  std::optional<std::string_view> value(std::string_view name) const;
  const std::vector<std::string_view>& positionals() const { return positionals_; }

  // Typed values of present options (empty when absent); malformed text throws ConfigError.
  std::optional<double> get_double(std::string_view name) const;
  std::optional<std::int64_t> get_int(std::string_view name) const;
  std::optional<std::uint64_t> get_uint(std::string_view name) const;
  std::optional<std::array<double, 3>> get_vec3(std::string_view name) const;

 private:
  struct Given {
    std::string_view name;
    std::string_view value;
  };
  std::vector<Given> given_;
  std::vector<std::string_view> positionals_;
};

// Number parsing with std::from_chars: the whole text must be one finite number (a leading '+'
// is allowed). `option` names the option in the error message.
double parse_double(std::string_view text, std::string_view option);
std::int64_t parse_int(std::string_view text, std::string_view option);
std::uint64_t parse_uint(std::string_view text, std::string_view option);
// Comma-separated numbers: "0.06,-0.04,0.09".
std::vector<double> parse_doubles(std::string_view text, std::string_view option);
// Exactly three comma-separated numbers.
std::array<double, 3> parse_vec3(std::string_view text, std::string_view option);

// A program's --help (prints `usage` to stdout) and --version (prints `version_line` and a
// newline); true when either was given, and the program then exits 0.
bool answered_help_or_version(const ParsedArgs& parsed, std::string_view usage,
                              std::string_view version_line);

// The decoder options a capture command takes: `--options JSON` (an object) with `--layout NAME`
// as its "layout" key. Null when neither is given; ConfigError for text that is no object.
nlohmann::json decoder_options_from(const ParsedArgs& parsed);

}  // namespace imucal::cli
