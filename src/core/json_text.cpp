#include "core/json_text.hpp"

#include <algorithm>
#include <vector>

namespace imucal {
namespace {

using Json = nlohmann::json;

// Where the parser is, as a key path ("devices[2].options"), kept up to date from the parse
// callback's events so that a too-deep value can be named.
class PathTracker {
 public:
  void on_event(Json::parse_event_t event, const Json& parsed) {
    switch (event) {
      case Json::parse_event_t::key:
        if (!frames_.empty()) frames_.back().key = parsed.get<std::string>();
        break;
      case Json::parse_event_t::object_start:
      case Json::parse_event_t::array_start:
        count_element();
        frames_.push_back(Frame{event == Json::parse_event_t::array_start, -1, {}});
        break;
      case Json::parse_event_t::object_end:
      case Json::parse_event_t::array_end:
        if (!frames_.empty()) frames_.pop_back();
        break;
      case Json::parse_event_t::value:
        count_element();
        break;
    }
  }
  std::size_t depth() const { return frames_.size(); }

  // The first `max_parts` steps of the current path; "top level" when it starts in an array.
  std::string path(std::size_t max_parts) const {
    std::string out;
    const std::size_t parts = frames_.empty() ? 0 : frames_.size() - 1;
    if (parts == 0 || frames_.front().array) return "top level";
    for (std::size_t i = 0; i < parts && i < max_parts; ++i) {
      const Frame& f = frames_[i];
      if (f.array)
        out += "[" + std::to_string(f.index) + "]";
      else
        out += (out.empty() ? "" : ".") + f.key;
    }
    if (parts > max_parts) out += "…";
    return out;
  }

 private:
  struct Frame {
    bool array;
    long index;       // arrays: the element being read
    std::string key;  // objects: the member being read
  };
  void count_element() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }
  std::vector<Frame> frames_;
};

// The deepest nesting of arrays and objects in `text`, counting brackets outside strings. For
// text that is valid up to some byte this is at least the depth the parser reaches before it,
// so a text it finds within the limit cannot fail the limit while being parsed.
std::size_t bracket_depth(std::string_view text) {
  std::size_t depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

}  // namespace

nlohmann::json parse_json_text(std::string_view text, int max_depth) {
  if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos)
    throw JsonTextError(JsonTextError::Kind::syntax, nul + 1,
                        "not valid JSON at byte " + std::to_string(nul + 1) + ": a NUL byte");
  // Text within the depth limit (all requests and configuration files in practice) is parsed
  // without the callback that tracks the key path; only deeper text pays for naming it.
  const bool within_limit = bracket_depth(text) <= static_cast<std::size_t>(std::max(max_depth, 0));
  PathTracker tracker;
  std::string too_deep_at;  // non-empty once the value nests deeper than max_depth
  Json value;
  try {
    if (within_limit) return Json::parse(text);
    value = Json::parse(text, [&](int, Json::parse_event_t event, Json& parsed) {
      if (!too_deep_at.empty()) return false;  // the value is refused anyway
      tracker.on_event(event, parsed);
      if (tracker.depth() > static_cast<std::size_t>(max_depth)) {
        too_deep_at = tracker.path(4);
        return false;
      }
      return true;
    });
  } catch (const Json::parse_error& e) {
    throw JsonTextError(JsonTextError::Kind::syntax, e.byte,
                        "not valid JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  } catch (const Json::exception& e) {
    // Valid JSON text the parser cannot represent: a number beyond a double.
    throw JsonTextError(JsonTextError::Kind::syntax, 0,
                        std::string("not valid JSON: a number is out of range: ") + e.what());
  }
  if (!too_deep_at.empty())
    throw JsonTextError(JsonTextError::Kind::too_deep, 0,
                        too_deep_at + ": nested deeper than " + std::to_string(max_depth) +
                            " levels");
  return value;
}

}  // namespace imucal
