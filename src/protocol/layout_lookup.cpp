#include "protocol/layout_lookup.hpp"
#include "core/option_reader.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "imucal/core/error.hpp"
#include "core/json_text.hpp"

#ifndef IMUCAL_PROTOCOLS_INSTALL_DIR
#define IMUCAL_PROTOCOLS_INSTALL_DIR "/usr/share/imucal/protocols"
#endif
#ifndef IMUCAL_PROTOCOLS_SOURCE_DIR
#define IMUCAL_PROTOCOLS_SOURCE_DIR ""
#endif

namespace imucal::protocol {

namespace fs = std::filesystem;

// Deeper than any layout needs.
constexpr int kMaxLayoutDepth = 32;

fs::path find_layout_file(std::string_view kind, std::string_view name_or_path) {
  if (name_or_path.empty()) throw ConfigError("layout: empty name");
  const bool is_path = name_or_path.find('/') != std::string_view::npos ||
                       (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".json");
  if (is_path) {
    const fs::path p(name_or_path);
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p;
    throw ConfigError(std::string(name_or_path) + ": layout file not found");
  }
  const std::string file = std::string(kind) + "/" + std::string(name_or_path) + ".json";
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("IMUCAL_PROTOCOLS_DIR"); env != nullptr && *env != '\0') {
    dirs.emplace_back(env);
  }
  dirs.emplace_back(IMUCAL_PROTOCOLS_INSTALL_DIR);
  if (*IMUCAL_PROTOCOLS_SOURCE_DIR != '\0') dirs.emplace_back(IMUCAL_PROTOCOLS_SOURCE_DIR);
  std::string tried;
  for (const auto& dir : dirs) {
    const fs::path p = dir / file;
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p;
    tried += (tried.empty() ? "" : ", ") + p.string();
  }
  throw ConfigError("layout \"" + std::string(name_or_path) + "\" (" + std::string(kind) +
                    "): not found; tried " + tried);
}

nlohmann::json read_json_file(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string() + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return imucal::parse_json_text(text.str(), kMaxLayoutDepth);
  } catch (const imucal::JsonTextError& e) {
    throw ConfigError(path.string() + ": " + e.what());
  }
}

void read_layout_identity(OptionReader& r, std::string& name, std::string& description) {
  name = r.get_string("name", "");
  if (name.empty()) r.fail("name", "required");
  description = r.get_string("description", "");
  (void)r.get_string("source", "");
  (void)r.get_string("body_frame", "");
  (void)r.get_string("notes", "");
}

}  // namespace imucal::protocol
