#include "core/cli_args.hpp"

#include <charconv>
#include <cstdio>
#include <cmath>
#include <string>
#include <system_error>

#include "imucal/core/error.hpp"

namespace imucal::cli {

namespace {

[[noreturn]] void fail(std::string_view option, const std::string& what) {
  throw ConfigError(std::string(option) + ": " + what);
}

std::string quoted(std::string_view text) { return "'" + std::string(text) + "'"; }

std::string_view strip_plus(std::string_view text) {
  if (text.size() > 1 && text.front() == '+' && text[1] != '-') text.remove_prefix(1);
  return text;
}

template <typename T>
T parse_integer(std::string_view text, std::string_view option, const char* kind) {
  const std::string_view digits = strip_plus(text);
  T value{};
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) {
    fail(option, std::string("expected ") + kind + ", got " + quoted(text));
  }
  return value;
}

}  // namespace

ParsedArgs::ParsedArgs(int argc, char** argv, std::span<const OptionSpec> options, int first) {
  bool options_done = false;
  for (int i = first; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (options_done || arg == "-" || arg.empty() || arg.front() != '-') {
      positionals_.push_back(arg);
      continue;
    }
    if (arg == "--") {
      options_done = true;
      continue;
    }
    std::string_view name = arg;
    std::optional<std::string_view> inline_value;
    if (const auto eq = arg.find('='); arg.starts_with("--") && eq != std::string_view::npos) {
      name = arg.substr(0, eq);
      inline_value = arg.substr(eq + 1);
    }
    const OptionSpec* spec = nullptr;
    for (const OptionSpec& o : options) {
      if (name == o.name || (!o.short_name.empty() && name == o.short_name)) spec = &o;
    }
    if (spec == nullptr) fail(name, "unknown option (see --help)");
    if (has(spec->name)) fail(spec->name, "given more than once");
    Given g{spec->name, {}};
    if (spec->takes_value) {
      if (inline_value) {
        g.value = *inline_value;
      } else if (i + 1 < argc) {
        g.value = argv[++i];
      } else {
        fail(spec->name, "needs a value");
      }
    } else if (inline_value) {
      fail(spec->name, "takes no value");
    }
    given_.push_back(g);
  }
}

bool ParsedArgs::has(std::string_view name) const { return value(name).has_value(); }

std::optional<std::string_view> ParsedArgs::value(std::string_view name) const {
  for (const Given& g : given_) {
    if (g.name == name) return g.value;
  }
  return std::nullopt;
}

std::optional<double> ParsedArgs::get_double(std::string_view name) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  return parse_double(*v, name);
}

std::optional<std::int64_t> ParsedArgs::get_int(std::string_view name) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  return parse_int(*v, name);
}

std::optional<std::uint64_t> ParsedArgs::get_uint(std::string_view name) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  return parse_uint(*v, name);
}

std::optional<std::array<double, 3>> ParsedArgs::get_vec3(std::string_view name) const {
  const auto v = value(name);
  if (!v) return std::nullopt;
  return parse_vec3(*v, name);
}

double parse_double(std::string_view text, std::string_view option) {
  const std::string_view digits = strip_plus(text);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() ||
      !std::isfinite(value)) {
    fail(option, "expected a finite number, got " + quoted(text));
  }
  return value;
}

std::int64_t parse_int(std::string_view text, std::string_view option) {
  return parse_integer<std::int64_t>(text, option, "an integer");
}

std::uint64_t parse_uint(std::string_view text, std::string_view option) {
  return parse_integer<std::uint64_t>(text, option, "a non-negative integer");
}

std::vector<double> parse_doubles(std::string_view text, std::string_view option) {
  std::vector<double> values;
  for (;;) {
    const auto comma = text.find(',');
    values.push_back(parse_double(text.substr(0, comma), option));
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return values;
}

std::array<double, 3> parse_vec3(std::string_view text, std::string_view option) {
  const std::vector<double> v = parse_doubles(text, option);
  if (v.size() != 3) {
    fail(option, "expected three comma-separated numbers x,y,z, got " + quoted(text));
  }
  return {v[0], v[1], v[2]};
}

bool answered_help_or_version(const ParsedArgs& parsed, std::string_view usage,
                              std::string_view version_line) {
  if (parsed.has("--help")) {
    std::fwrite(usage.data(), 1, usage.size(), stdout);
    return true;
  }
  if (parsed.has("--version")) {
    std::printf("%.*s\n", static_cast<int>(version_line.size()), version_line.data());
    return true;
  }
  return false;
}

nlohmann::json decoder_options_from(const ParsedArgs& parsed) {
  nlohmann::json options;
  if (const auto text = parsed.value("--options")) {
    options = nlohmann::json::parse(*text, nullptr, false);
    if (options.is_discarded() || !options.is_object())
      throw ConfigError("--options: expected a JSON object");
  }
  if (const auto layout = parsed.value("--layout")) {
    if (options.is_null()) options = nlohmann::json::object();
    options["layout"] = std::string(*layout);
  }
  return options;
}

}  // namespace imucal::cli
