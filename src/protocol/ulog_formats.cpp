#include "protocol/ulog_formats.hpp"

#include <charconv>
#include <cstring>

#include "protocol/ulog_format.hpp"

namespace imucal::protocol::ulog {
namespace {


constexpr int kMaxNesting = 8;
// Work a size computation may do (fields visited and format entries compared): bounds what a
// hostile file's definitions can cost. A real log's lookups need a few thousand.
constexpr std::size_t kSizingBudget = 200000;

struct ParsedField {
  std::string_view type;  // without the count
  std::size_t count = 1;
  std::string_view name;
};

// "float[3] gyro_rad" -> {float, 3, gyro_rad}; false if malformed.
bool parse_field(std::string_view text, ParsedField& out) noexcept {
  const std::size_t space = text.find(' ');
  if (space == std::string_view::npos || space == 0) return false;
  std::string_view type = text.substr(0, space);
  out.name = text.substr(space + 1);
  while (!out.name.empty() && out.name.front() == ' ') out.name.remove_prefix(1);
  if (out.name.empty()) return false;
  out.count = 1;
  if (const std::size_t open = type.find('['); open != std::string_view::npos) {
    if (type.back() != ']') return false;
    const std::string_view digits = type.substr(open + 1, type.size() - open - 2);
    std::size_t n = 0;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
    // counts and sizes are bounded by what one message holds, so no arithmetic can wrap
    if (ec != std::errc() || ptr != digits.data() + digits.size() || n == 0 ||
        n > kMaxPayloadBytes) {
      return false;
    }
    out.count = n;
    type = type.substr(0, open);
  }
  out.type = type;
  return true;
}

// Calls visit(field) for each "type name" of a definition body, in order, until it returns false.
template <typename Visit>
bool for_each_field(std::string_view body, Visit&& visit) noexcept {
  while (!body.empty()) {
    const std::size_t semi = body.find(';');
    const std::string_view item = body.substr(0, semi);
    body = semi == std::string_view::npos ? std::string_view{} : body.substr(semi + 1);
    if (item.empty()) continue;
    ParsedField f;
    if (!parse_field(item, f)) return false;
    if (!visit(f)) return true;
  }
  return true;
}

}  // namespace

Formats::Formats()
    : text_(std::make_unique<char[]>(kTextBytes)), entries_(std::make_unique<Entry[]>(kMaxFormats)) {}

bool Formats::add(std::string_view definition) noexcept {
  const std::size_t colon = definition.find(':');
  if (colon == std::string_view::npos || colon == 0) return false;
  if (count_ == kMaxFormats || kTextBytes - used_ < definition.size()) return false;
  // A later definition of the same name replaces the earlier one.
  const std::string_view new_name = definition.substr(0, colon);
  std::memcpy(text_.get() + used_, definition.data(), definition.size());
  Entry entry{used_, definition.size(), colon};
  used_ += definition.size();
  for (std::size_t i = 0; i < count_; ++i) {
    if (name(entries_[i]) == new_name) {
      entries_[i] = entry;
      return true;
    }
  }
  entries_[count_++] = entry;
  return true;
}

std::string_view Formats::name(const Entry& e) const noexcept {
  return {text_.get() + e.offset, e.name_size};
}
std::string_view Formats::body(const Entry& e) const noexcept {
  return {text_.get() + e.offset + e.name_size + 1, e.size - e.name_size - 1};
}

const Formats::Entry* Formats::find(std::string_view format) const noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    if (name(entries_[i]) == format) return &entries_[i];
  }
  return nullptr;
}

std::size_t Formats::type_bytes(std::string_view type, int depth,
                               std::size_t& budget) const noexcept {
  if (budget == 0) return 0;
  --budget;
  if (const std::size_t n = basic_type_bytes(type); n != 0) return n;
  if (depth >= kMaxNesting) return 0;
  if (budget < count_) return 0;
  budget -= count_;
  const Entry* nested = find(type);
  return nested == nullptr ? 0 : format_bytes(*nested, depth + 1, budget);
}

std::size_t Formats::format_bytes(const Entry& e, int depth,
                                 std::size_t& budget) const noexcept {
  std::size_t total = 0;
  bool ok = true;
  const bool parsed = for_each_field(body(e), [&](const ParsedField& f) {
    const std::size_t n = type_bytes(f.type, depth, budget);
    if (n == 0) {
      ok = false;
      return false;
    }
    total += n * f.count;
    if (total > kMaxPayloadBytes) {  // no struct in a message can be larger
      ok = false;
      return false;
    }
    return true;
  });
  return parsed && ok ? total : 0;
}

std::optional<FieldSlot> Formats::field(std::string_view format,
                                        std::string_view wanted) const noexcept {
  const Entry* e = find(format);
  if (e == nullptr) return std::nullopt;
  std::size_t offset = 0;
  std::size_t budget = kSizingBudget;
  std::optional<FieldSlot> found;
  bool ok = true;
  const bool parsed = for_each_field(body(*e), [&](const ParsedField& f) {
    const std::size_t n = type_bytes(f.type, 0, budget);
    if (n == 0) {
      ok = false;
      return false;
    }
    if (offset + n * f.count > kMaxPayloadBytes) {  // no struct in a message can be larger
      ok = false;
      return false;
    }
    if (f.name == wanted) {
      if (basic_type_bytes(f.type) != 0) found = FieldSlot{offset, f.type, n, f.count};
      return false;
    }
    offset += n * f.count;
    return true;
  });
  if (!parsed || !ok) return std::nullopt;
  return found;
}

}  // namespace imucal::protocol::ulog
